#include "scene.hpp"

#include <chrono>
#include <sstream>

#include "skelnav/core/error.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "skelnav/skeleton/path_length.hpp"

namespace skelnav::viewer {

Scene load_scene(const SceneOptions& options, const RunContext& ctx) {
  Scene scene;
  scene.input = options.input;
  ctx.report("read+region", 0.0);
  cli::require_one_component(options.region, "skelnav-view");
  cli::LoadedScan loaded = cli::load_scan_and_region(options.input, options.region, ctx);
  scene.scan = std::move(loaded.scan);
  scene.region = std::move(loaded.region);
  ctx.report("read+region", 1.0);
  scene.description = loaded.description;
  complete_scene(scene, options, ctx);
  return scene;
}

void complete_scene(Scene& scene, const SceneOptions& options, const RunContext& ctx) {
  ctx.report("dfb", 0.0);
  scene.dfb_mm = distance_from_boundary_mm(scene.region, ctx);
  ctx.report("dfb", 1.0);

  ctx.report("skeleton", 0.0);
  if (!options.skeleton_path.empty()) {
#ifdef SKELNAV_VIEWER_HAS_SKELETON_JSON
    scene.skeleton = read_skeleton_json(options.skeleton_path);
#else
    throw InputError("this build cannot read *.skel.json files yet; drop --skeleton to compute the skeleton here");
#endif
    if (!same_grid(scene.skeleton.volume, scene.scan.geometry))
      throw InputError("skeleton " + options.skeleton_path + " was computed on another grid than " + options.input +
                       " (dims, spacing, origin or direction differ); pass the scan it was made from, or drop "
                       "--skeleton to compute it here");
  } else {
    SkeletonOptions so;
    so.source_side = options.source_side;
    so.levels = options.levels;
    scene.skeleton = skeletonize(scene.region, scene.dfb_mm, so, ctx);
  }
  if (scene.skeleton.paths.empty() || scene.skeleton.paths[0].xyz_mm.empty())
    throw InputError("the skeleton has no centerline (paths[0] is missing or empty); recompute it with "
                     "`skelnav skeleton` or check the region options");
  ctx.report("skeleton", 1.0);

  ctx.report("flight path", 0.0);
  scene.path = make_flight_path(scene.skeleton.centerline(), scene.region, scene.dfb_mm);
  ctx.report("flight path", 1.0);

  std::ostringstream d;
  const std::string& region_text = scene.description;
  d << region_text << (region_text.empty() || region_text.back() == '\n' ? "" : "\n");
  d << "skeleton: " << scene.skeleton.paths.size() << " paths, centerline "
    << static_cast<int>(smoothed_length_mm(scene.skeleton.centerline()) + 0.5) << " mm long";
  scene.description = d.str();
}

}  // namespace skelnav::viewer
