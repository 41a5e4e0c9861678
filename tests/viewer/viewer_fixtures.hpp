#pragma once
// Fixtures the viewer's tests share: a small colon phantom written to disk (CT + lumen
// mask), the scene options that load it, the chest CT's airway options, and replaying
// a control timeline directly through the camera model (the truth the viewer must match).

#include <filesystem>
#include <functional>
#include <string>

#include <unistd.h>

#include "navigator.hpp"
#include "scene.hpp"
#include "skelnav/camera/camera_model.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/segment/navigable_region.hpp"
#include "skelnav/phantom/phantom.hpp"

namespace skelnav::viewer::testing {

struct PhantomFiles {
  std::filesystem::path ct;
  std::filesystem::path lumen;
};

// colon_phantom_files(): the colon phantom at scale 0.3 (about 154x154x108 voxels), written
//   once per process under the temp folder; later calls return the same files.
// colon_scene_options(): loads the phantom with its lumen mask as the region.
// chest_airway_scene_options(dir): the chest CT's airway (docs/segmentation.md): window
//   -1024:-950 HU from a seed in the trachea.
// replay_camera(scene, frames, dt, input_of_frame): the camera model from
//   initial_camera_state for `frames` frames of dt seconds; returns the final state.

inline const PhantomFiles& colon_phantom_files() {
  static const PhantomFiles files = [] {
    const auto dir = std::filesystem::temp_directory_path() / "skelnav-tests" /
                     ("viewer-colon-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    ColonPhantomOptions o;
    o.scale = 0.3;
    const Phantom p = make_colon_phantom(o);
    PhantomFiles f{dir / "colon_ct.nrrd", dir / "colon_lumen.nrrd"};
    write_volume(p.ct, f.ct);
    write_volume(p.lumen, f.lumen);
    return f;
  }();
  return files;
}

inline SceneOptions colon_scene_options() {
  SceneOptions o;
  o.input = colon_phantom_files().ct.string();
  o.region.mask_path = colon_phantom_files().lumen.string();
  o.source_side = SourceSide::kLowestSlice;
  return o;
}

inline SceneOptions chest_airway_scene_options(const std::filesystem::path& dicom_dir) {
  SceneOptions o;
  o.input = dicom_dir.string();
  o.region.threshold = "-1024:-950";
  o.region.seed_ijk = "240,236,260";
  o.source_side = SourceSide::kHighestSlice;
  return o;
}

/// A lumen voxel of the phantom deep in its air: the lumen mask's voxel of largest DFB in the
/// lowest quarter of slices (near the rectum).
inline Index3 colon_seed() {
  const ScalarVolume lumen = read_scan(colon_phantom_files().lumen);
  const Region r = region_from_mask(lumen).regions.front();
  const std::vector<float> dfb = distance_from_boundary_mm(r);
  int64_t best = -1;
  for (int64_t v = 0; v < r.size(); ++v)
    if (r.scan_ijk_of(v)[2] < lumen.geometry.dims[2] / 4 &&
        (best < 0 || dfb[static_cast<size_t>(v)] > dfb[static_cast<size_t>(best)]))
      best = v;
  return r.scan_ijk_of(best);
}

inline CameraState replay_camera(const Scene& scene, int frames, double dt_s,
                          const std::function<CameraInput(int frame)>& input_of_frame) {
  const CameraWorld world = camera_world(scene);
  CameraParams params;
  CameraState state = initial_camera_state(world, params);
  for (int f = 0; f < frames; ++f) advance_camera(state, input_of_frame(f), dt_s, world, params);
  return state;
}

}  // namespace skelnav::viewer::testing
