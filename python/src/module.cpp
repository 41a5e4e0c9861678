// skelnav._skelnav: the compiled half of the Python package (python/skelnav/__init__.py is the
// public half: it checks and converts arrays, then calls these). Every call goes to the
// library functions the CLI calls; the compute runs with the GIL released.
//
// Sections: errors; arrays and geometry; types (Geometry, Path, Link, Skeleton); array calls
// (dfb, skeletonize, skeletonize_labels); file calls (read_scan, skeletonize_file,
// load_skeleton).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <unistd.h>  // getpid (temporary names)

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "labels_parallel.hpp"
#include "python_context.hpp"
#include "region_options.hpp"  // (apps/skelnav: the CLI's region options and load_scan_and_region)
#include "skeleton_call.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/png_io.hpp"
#include "skelnav/io/skeleton_exports.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "skelnav/render/skeleton_preview.hpp"
#include "skelnav/segment/label_regions.hpp"
#include "skelnav/skeleton/path_length.hpp"

namespace py = pybind11;
using namespace skelnav;
using namespace skelnav::python;

namespace {

// ---------------------------------------------------------------- errors
// Runs fn with the GIL released and a Ctrl-C-aware context; a cancel becomes KeyboardInterrupt.
template <class Fn>
auto released(int threads, Fn&& fn) {
  auto flag = std::make_shared<CancelFlag>();
  const RunContext ctx = python_run_context(threads, flag);
  try {
    py::gil_scoped_release release;
    return fn(ctx, flag);
  } catch (const Cancelled&) {
    raise_cancelled();
  }
}

// ---------------------------------------------------------------- arrays and geometry
std::string triple_text(const std::array<double, 3>& v) {
  return "(" + py::str(py::float_(v[0])).cast<std::string>() + ", " + py::str(py::float_(v[1])).cast<std::string>() +
         ", " + py::str(py::float_(v[2])).cast<std::string>() + ")";
}

Geometry array_geometry(const py::array& a, const std::array<double, 3>& spacing, const std::array<double, 3>& origin,
                        const std::array<double, 9>& direction) {
  Geometry g;
  for (int d = 0; d < 3; ++d) g.dims[d] = static_cast<int64_t>(a.shape(d));
  for (int d = 0; d < 3; ++d)
    if (!std::isfinite(spacing[d]) || !(spacing[d] > 0))
      throw InputError("spacing " + triple_text(spacing) +
                       " is not valid: give three finite numbers > 0, the voxel size in mm along i, j and k");
  for (int d = 0; d < 3; ++d)
    if (!std::isfinite(origin[d])) throw InputError("origin " + triple_text(origin) + " is not valid: give three finite numbers (mm, LPS)");
  for (double x : direction)
    if (!std::isfinite(x)) throw InputError("direction is not valid: give nine finite numbers (a 3x3 rotation, row-major)");
  g.spacing_mm = {spacing[0], spacing[1], spacing[2]};
  g.origin_mm = {origin[0], origin[1], origin[2]};
  g.direction = direction;
  return g;
}

// The array as the library's view, in place (any strides): __init__.py hands over a 3-D,
// native-endian integer array (bool viewed as uint8) whose strides are whole elements.
LabelVolumeView label_view(const py::array& a, const Geometry& g) {
  if (a.ndim() != 3) throw std::invalid_argument("internal: expected a 3-D array");
  const char kind = a.dtype().kind();
  const auto size = a.dtype().itemsize();
  LabelVolumeView v;
  v.voxels = a.data();
  v.geometry = g;
  for (int d = 0; d < 3; ++d) {
    if (a.strides(d) % size != 0) throw std::invalid_argument("internal: strides must be whole elements");
    v.strides[d] = a.strides(d) / size;
  }
  if (kind == 'u' || kind == 'b') {
    v.type = size == 1 ? LabelType::kUint8 : size == 2 ? LabelType::kUint16 : size == 4 ? LabelType::kUint32 : LabelType::kUint64;
  } else if (kind == 'i') {
    v.type = size == 1 ? LabelType::kInt8 : size == 2 ? LabelType::kInt16 : size == 4 ? LabelType::kInt32 : LabelType::kInt64;
  } else {
    throw std::invalid_argument("internal: expected an integer array");
  }
  return v;
}

// A per-region-voxel field as a volume-sized float32 array indexed [i, j, k], `outside` elsewhere.
py::array_t<float> scan_field(const Region& region, const std::vector<float>& values, float outside) {
  const Geometry& g = region.scan_geometry();
  py::array_t<float, py::array::f_style> out({g.dims[0], g.dims[1], g.dims[2]});
  float* p = out.mutable_data();
  std::fill(p, p + g.voxel_count(), outside);
  for (int64_t r = 0; r < region.size(); ++r) {
    const Index3 ijk = region.scan_ijk_of(r);
    if (g.contains(ijk)) p[g.linear_index(ijk)] = values[static_cast<size_t>(r)];
  }
  return out;
}

template <class T>
py::array rows(const std::vector<T>& points) {  // (N, 3) from Index3 / Vec3
  using E = std::conditional_t<std::is_same_v<T, Index3>, int64_t, double>;
  py::array_t<E> out({static_cast<py::ssize_t>(points.size()), py::ssize_t{3}});
  auto m = out.template mutable_unchecked<2>();
  for (size_t i = 0; i < points.size(); ++i)
    for (int d = 0; d < 3; ++d) m(static_cast<py::ssize_t>(i), d) = points[i][d];
  return out;
}

py::array values(const std::vector<double>& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

py::array direction_matrix(const Geometry& g) {
  py::array_t<double> out({3, 3});
  std::memcpy(out.mutable_data(), g.direction.data(), sizeof(double) * 9);
  return out;
}

// ---------------------------------------------------------------- saving
void save_skeleton(const Skeleton& s, const std::string& path) {
  const std::string ext = full_extension(path);
  if (ext == ".skel.json" || ext == ".json") return write_skeleton_json(s, path);
  if (ext == ".mrk.json") return write_skeleton_markups(s, path);
  if (ext == ".swc") return write_skeleton_swc(s, path);
  if (ext == ".vtk") return write_skeleton_vtk(s, path);
  if (ext == ".csv") return write_skeleton_csv(s, path);
  throw InputError("Skeleton.save(\"" + path + "\"): the format follows the extension; give a name ending in "
                   ".skel.json (the skeleton file), .swc, .vtk, .mrk.json (3D Slicer markups) or .csv");
}

// A skeleton as the bytes of its *.skel.json file and back (pickling, e.g. for Dask): through a
// temporary file, the library's writer and reader being file-based. The region and DFB do not
// travel (no preview after unpickling).
std::filesystem::path temporary_skeleton_path() {
  static std::atomic<uint64_t> counter{0};
  return std::filesystem::temp_directory_path() /
         ("skelnav-pickle-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".skel.json");
}

std::string skeleton_bytes(const Skeleton& s) {
  const std::filesystem::path path = temporary_skeleton_path();
  write_skeleton_json(s, path);
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  return text;
}

Skeleton skeleton_from_bytes(const std::string& text) {
  const std::filesystem::path path = temporary_skeleton_path();
  {
    std::ofstream out(path, std::ios::binary);
    out << text;
  }
  try {
    Skeleton s = read_skeleton_json(path);
    std::filesystem::remove(path);
    return s;
  } catch (...) {
    std::filesystem::remove(path);
    throw;
  }
}

const SkeletonResult& with_region(const SkeletonResult& r) {
  if (!r.region)
    throw InputError("this skeleton has no region and DFB with it (read from a file, unpickled, or from "
                     "skeletonize_labels without keep_regions=True), so it has no preview: compute it with "
                     "skelnav.skeletonize, skelnav.skeletonize_file, or skeletonize_labels(..., keep_regions=True)");
  return r;
}

}  // namespace

PYBIND11_MODULE(_skelnav, m) {
  m.doc() = "skelnav's compiled core (use the skelnav package, not this module)";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  // ---------------------------------------------------------------- types
  py::class_<Geometry>(m, "Geometry", "dims, spacing (mm), origin (mm, LPS) and direction (3x3) of a scan's grid")
      .def(py::init([](std::array<int64_t, 3> dims, std::array<double, 3> spacing, std::array<double, 3> origin,
                       std::array<double, 9> direction) {
             Geometry g;
             g.dims = dims;
             g.spacing_mm = {spacing[0], spacing[1], spacing[2]};
             g.origin_mm = {origin[0], origin[1], origin[2]};
             g.direction = direction;
             return g;
           }),
           py::arg("dims"), py::arg("spacing"), py::arg("origin"), py::arg("direction"))
      .def_property_readonly("dims", [](const Geometry& g) { return g.dims; })
      .def_property_readonly("spacing", [](const Geometry& g) { return py::make_tuple(g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z); })
      .def_property_readonly("origin", [](const Geometry& g) { return py::make_tuple(g.origin_mm.x, g.origin_mm.y, g.origin_mm.z); })
      .def_property_readonly("direction", &direction_matrix)
      .def("index_to_mm", [](const Geometry& g, std::array<double, 3> ijk) {
             const Vec3 p = g.index_to_mm({ijk[0], ijk[1], ijk[2]});
             return py::make_tuple(p.x, p.y, p.z);
           }, "Physical point (mm, LPS) of a (continuous) voxel index (i, j, k)")
      .def("__repr__", [](const Geometry& g) {
        return "Geometry(dims=(" + std::to_string(g.dims[0]) + ", " + std::to_string(g.dims[1]) + ", " +
               std::to_string(g.dims[2]) + "), spacing=" +
               triple_text({g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z}) + ", origin=" +
               triple_text({g.origin_mm.x, g.origin_mm.y, g.origin_mm.z}) + ")";
      });

  py::class_<SkeletonPath>(m, "Path", "One path of a skeleton: path 0 the centerline from E to S, a branch from its tip to its attachment")
      .def_readonly("id", &SkeletonPath::id)
      .def_readonly("level", &SkeletonPath::level)
      .def_readonly("parent", &SkeletonPath::parent)
      .def_readonly("parent_index", &SkeletonPath::parent_index)
      .def_property_readonly("ijk", [](const SkeletonPath& p) { return rows(p.ijk); }, "(N, 3) int64 voxel indices [i, j, k]")
      .def_property_readonly("xyz_mm", [](const SkeletonPath& p) { return rows(p.xyz_mm); }, "(N, 3) physical points (mm, LPS)")
      .def_property_readonly("radius_mm", [](const SkeletonPath& p) { return values(p.radius_mm); }, "(N,) DFB at each point (mm)")
      .def_property_readonly("dfs_mm", [](const SkeletonPath& p) { return values(p.dfs_mm); }, "(N,) distance from the source along the tree (mm)")
      .def_property_readonly("length_mm", &SkeletonPath::length_mm, "length of the polyline through the voxel centres (mm)")
      .def("__len__", [](const SkeletonPath& p) { return p.ijk.size(); })
      .def("__repr__", [](const SkeletonPath& p) {
        return "Path(id=" + std::to_string(p.id) + ", level=" + std::to_string(p.level) + ", points=" + std::to_string(p.ijk.size()) + ")";
      });

  py::class_<SkeletonLink>(m, "Link", "A loop the spanning tree cut: from point index_a of path_a to point index_b of path_b through the lumen")
      .def_readonly("path_a", &SkeletonLink::path_a)
      .def_readonly("index_a", &SkeletonLink::index_a)
      .def_readonly("path_b", &SkeletonLink::path_b)
      .def_readonly("index_b", &SkeletonLink::index_b)
      .def_property_readonly("ijk", [](const SkeletonLink& l) { return rows(l.ijk); })
      .def_property_readonly("xyz_mm", [](const SkeletonLink& l) { return rows(l.xyz_mm); })
      .def_property_readonly("radius_mm", [](const SkeletonLink& l) { return values(l.radius_mm); });

  py::class_<SkeletonResult>(m, "Skeleton", "A skeleton: paths (centerline + branches), links, and the grid they refer to")
      .def_property_readonly("paths", [](const SkeletonResult& r) { return r.skeleton.paths; })
      .def_property_readonly("links", [](const SkeletonResult& r) { return r.skeleton.links; })
      .def_property_readonly("geometry", [](const SkeletonResult& r) { return r.skeleton.volume; })
      .def_property_readonly("source_ijk", [](const SkeletonResult& r) { return r.skeleton.source_ijk; })
      .def_property_readonly("end_ijk", [](const SkeletonResult& r) { return r.skeleton.end_ijk; })
      .def_property_readonly("region_voxels", [](const SkeletonResult& r) { return r.skeleton.region_voxels; })
      .def_property_readonly("options", [](const SkeletonResult& r) { return r.skeleton.options; },
                             "what shaped the result, as in the skeleton file (JSON values as text)")
      .def_property_readonly("timings_s", [](const SkeletonResult& r) { return r.skeleton.timings_s; })
      .def_property_readonly("max_level", [](const SkeletonResult& r) { return r.skeleton.max_level(); })
      .def("branch_count", [](const SkeletonResult& r, int level) { return r.skeleton.branch_count(level); }, py::arg("level"))
      .def_property_readonly("centerline_length_mm", [](const SkeletonResult& r) {
             return r.skeleton.paths.empty() ? 0.0 : smoothed_length_mm(r.skeleton.centerline());
           }, "length of the curve the centerline's voxels follow (mm), as `skelnav skeleton` prints it")
      .def("end_is_linked", [](const SkeletonResult& r, size_t p) { return r.skeleton.end_is_linked(p); }, py::arg("path"))
      .def("save", [](const SkeletonResult& r, const std::string& path) { save_skeleton(r.skeleton, path); }, py::arg("path"),
           py::call_guard<py::gil_scoped_release>(), "Write by extension: .skel.json, .swc, .vtk, .mrk.json or .csv (atomically)")
      .def("preview", [](const SkeletonResult& r) {
             const SkeletonResult& w = with_region(r);
             const Image image = render_skeleton_preview(*w.region, *w.dfb_mm, w.skeleton);
             py::array_t<uint8_t> out({image.height, image.width, 4});
             std::memcpy(out.mutable_data(), image.rgba.data(), image.rgba.size());
             return out;
           }, "The CLI's --preview image: (height, width, 4) uint8 RGBA")
      .def("save_preview", [](const SkeletonResult& r, const std::string& path) {
             const SkeletonResult& w = with_region(r);
             const Image image = render_skeleton_preview(*w.region, *w.dfb_mm, w.skeleton);
             write_png_rgba8(path, image.width, image.height, image.rgba);
           }, py::arg("path"), py::call_guard<py::gil_scoped_release>(), "Write the CLI's --preview PNG (atomically)")
      .def_property_readonly("has_region", [](const SkeletonResult& r) { return bool(r.region); })
      .def(py::pickle([](const SkeletonResult& r) { return py::bytes(skeleton_bytes(r.skeleton)); },
                      [](const py::bytes& b) {
                        SkeletonResult r;
                        r.skeleton = skeleton_from_bytes(std::string(b));
                        return r;
                      }))
      .def("__repr__", [](const SkeletonResult& r) {
        const Skeleton& s = r.skeleton;
        return "Skeleton(paths=" + std::to_string(s.paths.size()) + ", links=" + std::to_string(s.links.size()) +
               ", region_voxels=" + std::to_string(s.region_voxels) + ")";
      });

  py::class_<SkeletonCall>(m, "_SkeletonCall")
      .def(py::init<>())
      .def_readwrite("source_ijk", &SkeletonCall::source_ijk)
      .def_readwrite("end_ijk", &SkeletonCall::end_ijk)
      .def_readwrite("source_side", &SkeletonCall::source_side)
      .def_readwrite("levels", &SkeletonCall::levels)
      .def_readwrite("edge_cost", &SkeletonCall::edge_cost)
      .def_readwrite("min_branch_length_mm", &SkeletonCall::min_branch_length_mm)
      .def_readwrite("min_branch_salience", &SkeletonCall::min_branch_salience)
      .def_readwrite("tip_clearance_ratio", &SkeletonCall::tip_clearance_ratio);

  // ---------------------------------------------------------------- array calls
  m.def("_dfb", [](const py::array& a, std::array<double, 3> spacing, int threads) {
    const Geometry g = array_geometry(a, spacing, {0, 0, 0}, {1, 0, 0, 0, 1, 0, 0, 0, 1});
    const LabelVolumeView v = label_view(a, g);
    std::shared_ptr<const Region> region;
    std::vector<float> dfb;
    released(threads, [&](const RunContext& ctx, auto) {
      region = std::make_shared<const Region>(nonzero_region(v));
      dfb = distance_from_boundary_mm(*region, ctx);
      return 0;
    });
    return scan_field(*region, dfb, 0.0f);
  });

  m.def("_skeletonize", [](const py::array& a, std::array<double, 3> spacing, std::array<double, 3> origin,
                           std::array<double, 9> direction, int connectivity, const SkeletonCall& call, int threads) {
    const Geometry g = array_geometry(a, spacing, origin, direction);
    const LabelVolumeView v = label_view(a, g);
    if (connectivity != 6 && connectivity != 26)
      throw InputError("connectivity=" + std::to_string(connectivity) + " is not valid: give 6 or 26");
    return released(threads, [&](const RunContext& ctx, auto) {
      MaskOptions mo;
      mo.choice.connectivity = connectivity;
      mo.name = "the mask";
      Segmentation s = label_region(v, nonzero_extent(v), mo);
      SkeletonResult r = skeletonize_region(std::move(s.regions.front()), call, ctx);
      r.skeleton.options["region"] = "{\"array\":\"mask\",\"connectivity\":" + std::to_string(connectivity) + "}";
      return r;
    });
  });

  m.def("_skeletonize_labels", [](const py::array& a, std::array<double, 3> spacing, std::array<double, 3> origin,
                                  std::array<double, 9> direction, const LabelsCall& lc_in, const SkeletonCall& call) {
    const Geometry g = array_geometry(a, spacing, origin, direction);
    const LabelVolumeView v = label_view(a, g);
    LabelSkeletons result = released(lc_in.threads, [&](const RunContext&, std::shared_ptr<CancelFlag> flag) {
      return skeletonize_labels(v, lc_in, call, [flag] {
        py::gil_scoped_acquire gil;
        return !check_python_signals(*flag);
      });
    });
    py::dict skeletons;
    for (auto& [label, list] : result.skeletons) {
      if (lc_in.all_components) {
        py::list l;
        for (auto& r : list) l.append(py::cast(std::move(r)));
        skeletons[py::int_(label)] = l;
      } else {
        skeletons[py::int_(label)] = py::cast(std::move(list.front()));
      }
    }
    return py::make_tuple(skeletons, result.skipped_voxels);
  });

  py::class_<LabelsCall>(m, "_LabelsCall")
      .def(py::init<>())
      .def_readwrite("connectivity", &LabelsCall::connectivity)
      .def_readwrite("all_components", &LabelsCall::all_components)
      .def_readwrite("min_voxels", &LabelsCall::min_voxels)
      .def_readwrite("labels", &LabelsCall::labels)
      .def_readwrite("threads", &LabelsCall::threads)
      .def_readwrite("keep_regions", &LabelsCall::keep_regions);

  // ---------------------------------------------------------------- file calls
  m.def("read_scan", [](const std::string& path, const std::string& series, int64_t volume) {
    ScalarVolume scan = released(0, [&](const RunContext& ctx, auto) {
      return skelnav::read_scan(path, {.series_uid = series, .volume = volume}, ctx);
    });
    auto* owned = new std::vector<float>(std::move(scan.voxels));
    py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<float>*>(p); });
    const Index3& d = scan.geometry.dims;
    const py::ssize_t s = sizeof(float);
    py::array_t<float> array({d[0], d[1], d[2]}, {s, s * d[0], s * d[0] * d[1]}, owned->data(), free_when_done);
    return py::make_tuple(array, scan.geometry);
  }, py::arg("path"), py::arg("series") = "", py::arg("volume") = -1,
     "Read a scan (DICOM folder, .nii/.nii.gz, .nrrd/.nhdr, .mha/.mhd) -> (float32 array [i, j, k], Geometry)");

  m.def("load_skeleton", [](const std::string& path) {
    SkeletonResult r;
    r.skeleton = read_skeleton_json(path);
    return r;
  }, py::arg("path"), py::call_guard<py::gil_scoped_release>(), "Read a *.skel.json file");

  m.def("_skeletonize_file", [](const std::string& input, const cli::RegionOptions& region, const SkeletonCall& call,
                                int threads) {
    cli::require_one_component(region, "skelnav.skeletonize_file");
    auto [result, description] = released(threads, [&](const RunContext& ctx, auto) {
      cli::LoadedScan loaded = cli::load_scan_and_region(input, region, ctx, cli::ScanNeed::grid_only);
      SkeletonResult r = skeletonize_region(std::move(loaded.region), call, ctx);
      r.skeleton.options["input"] = nlohmann::json(input).dump();
      r.skeleton.options["region"] = cli::region_options_json(region, loaded.airway_window);
      return std::pair{std::move(r), loaded.description};
    });
    return py::make_tuple(std::move(result), description);
  });

  py::class_<cli::RegionOptions>(m, "_RegionOptions")
      .def(py::init<>())
      .def_readwrite("mask_path", &cli::RegionOptions::mask_path)
      .def_readwrite("label", &cli::RegionOptions::label)
      .def_readwrite("threshold", &cli::RegionOptions::threshold)
      .def_readwrite("seed_ijk", &cli::RegionOptions::seed_ijk)
      .def_readwrite("seed_mm", &cli::RegionOptions::seed_mm)
      .def_readwrite("connectivity", &cli::RegionOptions::connectivity)
      .def_readwrite("airway", &cli::RegionOptions::airway)
      .def_readwrite("auto_lumen", &cli::RegionOptions::auto_lumen)
      .def_readwrite("air_max_hu", &cli::RegionOptions::air_max_hu)
      .def_readwrite("keep_holes", &cli::RegionOptions::keep_holes)
      .def_readwrite("fill_holes", &cli::RegionOptions::fill_holes)
      .def_readwrite("series_uid", &cli::RegionOptions::series_uid)
      .def_readwrite("volume", &cli::RegionOptions::volume);
}
