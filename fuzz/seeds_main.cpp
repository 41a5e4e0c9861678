// skelnav-fuzz-seeds OUTDIR [SHARED_DATA_DIR]: the seed corpus of every fuzz target, written by
// our own phantom and writer code (nothing binary is committed): OUTDIR/<target>/seed-*.
// DICOM seeds are two slices of the shared chest CT when SHARED_DATA_DIR holds it (we write
// no DICOM).

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_target.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/render/transfer_function.hpp"
#include "skelnav/render/transfer_function_json.hpp"
#include "skelnav/skeleton/skeletonize.hpp"
#include "viewer/findings.hpp"

namespace fs = std::filesystem;
using namespace skelnav;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put(const fs::path& out, const std::string& target, const std::string& name, const std::string& bytes) {
  fs::create_directories(out / target);
  std::ofstream(out / target / ("seed-" + name), std::ios::binary) << bytes;
}

// A small volume with every voxel different, on an oblique and flipped grid.
ScalarVolume small_scan() {
  Geometry g;
  g.dims = {9, 7, 5};
  g.spacing_mm = {0.7, 0.8, 2.5};
  g.origin_mm = {-20, 35.5, 100};
  g.direction = {0, -1, 0, 0.8, 0, 0.6, -0.6, 0, 0.8};
  ScalarVolume v(g);
  for (size_t i = 0; i < v.voxels.size(); ++i) v.voxels[i] = static_cast<float>(static_cast<int>(i * 37 % 2000) - 1000);
  return v;
}

MaskVolume small_mask(const ScalarVolume& scan) {
  MaskVolume m(scan.geometry);
  for (size_t i = 0; i < m.voxels.size(); ++i) m.voxels[i] = scan.voxels[i] < 0;
  return m;
}

// Writes the volume in one format into a fresh folder; the seed is its file, or header +
// kDataSeparator + data for a detached header.
template <class V>
void scan_seeds(const fs::path& out, const V& volume, const std::string& kind) {
  struct Format {
    const char* target;
    const char* file;
    bool compress;
    const char* data_key;
    char separator;
  };
  const Format formats[] = {{"nrrd", "input.nrrd", false, nullptr, 0},      {"nrrd", "input.nrrd", true, nullptr, 0},
                            {"nhdr", "input.nhdr", false, "data file", ':'}, {"nhdr", "input.nhdr", true, "data file", ':'},
                            {"nifti", "input.nii", false, nullptr, 0},       {"nifti_gz", "input.nii.gz", true, nullptr, 0},
                            {"mha", "input.mha", false, nullptr, 0},         {"mha", "input.mha", true, nullptr, 0},
                            {"mhd", "input.mhd", false, "ElementDataFile", '='}, {"mhd", "input.mhd", true, "ElementDataFile", '='}};
  int n = 0;
  for (const Format& f : formats) {
    const fs::path dir = fuzz::fresh_scratch_dir();
    write_volume(volume, dir / f.file, WriteOptions{.compress = f.compress});
    std::string bytes = slurp(dir / f.file);
    if (f.data_key) {
      const std::string data_name = fuzz::data_file_named_in(bytes, f.data_key, f.separator);
      if (data_name.empty()) throw std::runtime_error(std::string("no data file named in ") + f.file);
      bytes += std::string(fuzz::kDataSeparator) + slurp(dir / data_name);
    }
    put(out, f.target, kind + "-" + std::to_string(n++), bytes);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: skelnav-fuzz-seeds OUTDIR [SHARED_DATA_DIR]\n");
    return 2;
  }
  const fs::path out = argv[1];
  try {
    const ScalarVolume scan = small_scan();
    scan_seeds(out, scan, "float");
    scan_seeds(out, small_mask(scan), "mask");

    // A real skeleton of a small tree phantom, and its parts as other documents.
    const Phantom phantom = make_tree_phantom({.scale = 0.25, .levels = 2});
    const Region region = Region::from_mask(phantom.lumen);
    const std::vector<float> dfb = distance_from_boundary_mm(region);
    const Skeleton sk = skeletonize(region, dfb);
    const fs::path dir = fuzz::fresh_scratch_dir();
    write_skeleton_json(sk, dir / "tree.skel.json");
    put(out, "skeleton_json", "tree", slurp(dir / "tree.skel.json"));

    write_transfer_function_json(preset_transfer_function(TransferPreset::endoluminal), dir / "e.tf.json");
    put(out, "transfer_function", "endoluminal", slurp(dir / "e.tf.json"));

    put(out, "pose", "single", R"({"position_mm": [1.5, -2, 30], "view": [0, 0.6, 0.8], "up": [1, 0, 0], "fov_deg": 70})");
    put(out, "pose", "frames",
        R"({"fov_deg": 90, "frames": [{"position_mm": [0, 0, 0], "view": [1, 0, 0], "up": [0, 0, 1]},)"
        R"( {"position_mm": [1, 0, 0], "view": [1, 0, 0]}, {"position_mm": [2, 0, 0], "view": [0, 1, 0], "fov_deg": 45}]})");
    const std::string params = R"({"fly_speed_mm_s": 20, "look_mode": "ahead", "vertical": [0, 0, 1], "fov_deg": 80})";
    put(out, "camera_params", "some", params);
    put(out, "camera_script", "events",
        R"({"format": "skelnav-camera-script", "version": 1, "duration_s": 4, "params": )" + params +
            R"(, "start": {"position_mm": [0, 0, 0], "view": [1, 0, 0]}, "events": [{"t_s": 0.5, "event": "forward_down"},)"
            R"( {"t_s": 1, "event": "cursor", "x": 0.3, "y": -0.2}, {"t_s": 2, "event": "forward_up"}, {"t_s": 2.5, "event": "toggle_automatic"}]})");

    viewer::Findings marks;
    marks.scan = "colon.nrrd";
    marks.marks = {{"polyp 1", {12.5, -40, 101}, 35.25}, {"finding 2", {0, 0, 0}, 0}};
    viewer::write_findings_json(marks, dir / "findings.json");
    put(out, "findings", "two", slurp(dir / "findings.json"));
    put(out, "viewer_script", "events",
        R"({"format": "skelnav-viewer-script", "version": 1, "fps": 30, "events": [)"
        R"({"frame": 0, "type": "mouse_down", "button": "left", "x": 0.2, "y": 0}, {"frame": 5, "type": "key_down", "key": "space"},)"
        R"( {"frame": 9, "type": "window_level", "window": 400, "level": 40}, {"frame": 12, "type": "slice_click", "plane": "axial", "x": 0.1, "y": -0.3},)"
        R"( {"frame": 14, "type": "slice_scroll", "plane": "coronal", "steps": -2}, {"frame": 20, "type": "mark", "name": "polyp"},)"
        R"( {"frame": 30, "type": "mouse_up", "button": "left"}]})");
    put(out, "viewer_script", "array", R"([{"frame": 1, "type": "preset", "name": "endoluminal"}, {"frame": 2, "type": "jump", "index": 0}])");

    if (argc > 2) {
      const fs::path series = fs::path(argv[2]) / "lidc-idri-0314-chest-ct";
      std::vector<fs::path> slices;
      if (fs::is_directory(series))
        for (const auto& e : fs::recursive_directory_iterator(series))
          if (e.is_regular_file() && e.path().extension() == ".dcm") slices.push_back(e.path());
      std::sort(slices.begin(), slices.end());
      for (size_t i = 0; i < slices.size() && i < 2; ++i) put(out, "dicom", "chest-" + std::to_string(i), slurp(slices[i]));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skelnav-fuzz-seeds: %s\n", e.what());
    return 1;
  }
  std::printf("skelnav-fuzz-seeds: wrote %s\n", out.c_str());
  return 0;
}
