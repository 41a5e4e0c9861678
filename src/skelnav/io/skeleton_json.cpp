// *.skel.json reading and writing (docs/formats.md).

#include "skelnav/io/skeleton_json.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

#include "skelnav/core/error.hpp"
#include "skelnav/core/json_document.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/skeleton_checks.hpp"

namespace skelnav {
namespace {

using nlohmann::json;

json vec(const Vec3& v) { return json::array({v.x, v.y, v.z}); }
json idx(const Index3& v) { return json::array({v[0], v[1], v[2]}); }

Vec3 to_vec(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }
Index3 to_idx(const json& j) {
  if (!j.is_array() || j.size() != 3) throw InputError("a voxel index must be 3 whole numbers, not " + json_excerpt(j));
  return {json_integer(j[0], "a voxel index"), json_integer(j[1], "a voxel index"), json_integer(j[2], "a voxel index")};
}
int to_int(const json& j, const std::string& field) {
  const int64_t v = json_integer(j, field);
  if (v < -(int64_t{1} << 31) || v >= (int64_t{1} << 31)) throw InputError(field + " is out of range: " + json_excerpt(j));
  return static_cast<int>(v);
}

json geometry_json(const Geometry& g) {
  return {{"dims", idx(g.dims)}, {"spacing", vec(g.spacing_mm)}, {"origin", vec(g.origin_mm)}, {"direction", g.direction}};
}

Geometry geometry_from(const json& j) {
  Geometry g;
  g.dims = to_idx(j.at("dims"));
  g.spacing_mm = to_vec(j.at("spacing"));
  g.origin_mm = to_vec(j.at("origin"));
  const auto d = j.at("direction").get<std::vector<double>>();
  if (d.size() != 9) throw InputError("\"direction\" must hold 9 numbers");
  std::copy(d.begin(), d.end(), g.direction.begin());
  return g;
}

json path_json(const SkeletonPath& p) {
  json ijk = json::array(), xyz = json::array();
  for (const Index3& v : p.ijk) ijk.push_back(idx(v));
  for (const Vec3& v : p.xyz_mm) xyz.push_back(vec(v));
  return {{"id", p.id},
          {"level", p.level},
          {"parent", p.parent ? json(*p.parent) : json(nullptr)},
          {"parent_index", p.parent_index ? json(*p.parent_index) : json(nullptr)},
          {"ijk", ijk},
          {"xyz_mm", xyz},
          {"radius_mm", p.radius_mm},
          {"dfs_mm", p.dfs_mm}};
}

SkeletonPath path_from(const json& j) {
  SkeletonPath p;
  p.id = to_int(j.at("id"), "a path's \"id\"");
  p.level = to_int(j.at("level"), "path " + std::to_string(p.id) + "'s \"level\"");
  if (!j.at("parent").is_null()) p.parent = to_int(j.at("parent"), "path " + std::to_string(p.id) + "'s \"parent\"");
  if (!j.at("parent_index").is_null())
    p.parent_index = json_integer(j.at("parent_index"), "path " + std::to_string(p.id) + "'s \"parent_index\"");
  for (const json& v : j.at("ijk")) p.ijk.push_back(to_idx(v));
  for (const json& v : j.at("xyz_mm")) p.xyz_mm.push_back(to_vec(v));
  p.radius_mm = j.at("radius_mm").get<std::vector<double>>();
  p.dfs_mm = j.at("dfs_mm").get<std::vector<double>>();
  const size_t n = p.ijk.size();
  if (n == 0 || p.xyz_mm.size() != n || p.radius_mm.size() != n || p.dfs_mm.size() != n)
    throw InputError("path " + std::to_string(p.id) + " has empty or mismatched ijk/xyz_mm/radius_mm/dfs_mm arrays");
  return p;
}

json link_json(const SkeletonLink& l) {
  json ijk = json::array(), xyz = json::array();
  for (const Index3& v : l.ijk) ijk.push_back(idx(v));
  for (const Vec3& v : l.xyz_mm) xyz.push_back(vec(v));
  return {{"path_a", l.path_a}, {"index_a", l.index_a}, {"path_b", l.path_b}, {"index_b", l.index_b},
          {"ijk", ijk},         {"xyz_mm", xyz},        {"radius_mm", l.radius_mm}};
}

SkeletonLink link_from(const json& j, const std::vector<SkeletonPath>& paths) {
  SkeletonLink l;
  l.path_a = to_int(j.at("path_a"), "a link's \"path_a\"");
  l.index_a = json_integer(j.at("index_a"), "a link's \"index_a\"");
  l.path_b = to_int(j.at("path_b"), "a link's \"path_b\"");
  l.index_b = json_integer(j.at("index_b"), "a link's \"index_b\"");
  for (const json& v : j.at("ijk")) l.ijk.push_back(to_idx(v));
  for (const json& v : j.at("xyz_mm")) l.xyz_mm.push_back(to_vec(v));
  l.radius_mm = j.at("radius_mm").get<std::vector<double>>();
  const auto valid = [&](int path, int64_t index) {
    return path >= 0 && static_cast<size_t>(path) < paths.size() && index >= 0 &&
           static_cast<size_t>(index) < paths[static_cast<size_t>(path)].ijk.size();
  };
  if (!valid(l.path_a, l.index_a) || !valid(l.path_b, l.index_b))
    throw InputError("a link names a path point that does not exist");
  if (l.ijk.empty() || l.xyz_mm.size() != l.ijk.size() || l.radius_mm.size() != l.ijk.size())
    throw InputError("a link has empty or mismatched ijk/xyz_mm/radius_mm arrays");
  return l;
}

// Each point's xyz_mm is the centre of its voxel ijk on the file's grid (tools use one or the
// other: an edited or mismatched file would draw the path in one place and fly it in another).
void require_points_at_their_voxels(const Skeleton& s) {
  const double tolerance_mm = 1e-3 * s.volume.min_spacing_mm() + 1e-6;
  for (const SkeletonPath& p : s.paths)
    for (size_t i = 0; i < p.ijk.size(); ++i) {
      const Index3& v = p.ijk[i];
      const Vec3 centre = s.volume.index_to_mm({double(v[0]), double(v[1]), double(v[2])});
      if (!(distance(centre, p.xyz_mm[i]) <= tolerance_mm))
        throw InputError("point " + std::to_string(i) + " of path " + std::to_string(p.id) + " has xyz_mm " +
                         vec_text(p.xyz_mm[i]) + ", but its voxel ijk (" + std::to_string(v[0]) + "," +
                         std::to_string(v[1]) + "," + std::to_string(v[2]) + ") has its centre at " + vec_text(centre) +
                         " on the file's grid: the file was edited or mixes two grids; write it again with "
                         "`skelnav skeleton`");
    }
}

}  // namespace

void write_skeleton_json(const Skeleton& skeleton, const std::filesystem::path& path) {
  json options = json::object();
  for (const auto& [key, value] : skeleton.options) {
    options[key] = json::parse(value, nullptr, /*allow_exceptions=*/false);
    if (options[key].is_discarded()) options[key] = value;  // plain text
  }
  json paths = json::array();
  for (const SkeletonPath& p : skeleton.paths) paths.push_back(path_json(p));
  json links = json::array();
  for (const SkeletonLink& l : skeleton.links) links.push_back(link_json(l));
  const json doc = {{"format", "skelnav-skeleton"},
                    {"version", 1},
                    {"volume", geometry_json(skeleton.volume)},
                    {"source_ijk", idx(skeleton.source_ijk)},
                    {"end_ijk", idx(skeleton.end_ijk)},
                    {"options", options},
                    {"paths", paths},
                    {"links", links},
                    // (No timings: the same input and options give the same file, byte for byte.)
                    {"stats", {{"region_voxels", skeleton.region_voxels}}}};
  write_file_atomically(path, [&](const std::filesystem::path& temporary) {
    std::ofstream out(temporary);
    out << doc.dump(1) << '\n';
    if (!out) throw InputError("cannot write " + path.string() + " (disk full or no permission?)");
  });
}

Skeleton read_skeleton_json(const std::filesystem::path& path) {
  const std::string hint = "expected a *.skel.json from `skelnav skeleton`";
  const json doc = read_json_file(path, "skeleton file", hint);
  if (!doc.is_object() || !doc.contains("format") || doc["format"] != "skelnav-skeleton")
    throw InputError(path.string() + " is not a skelnav skeleton (\"format\" is not \"skelnav-skeleton\"); " + hint);
  if (!doc.contains("version") || doc["version"] != 1)
    throw InputError(path.string() + " has skeleton format version " +
                     (doc.contains("version") ? json_excerpt(doc["version"]) : std::string("(none)")) +
                     "; this skelnav reads version 1");
  try {
    Skeleton s;
    s.volume = geometry_from(doc.at("volume"));
    s.source_ijk = to_idx(doc.at("source_ijk"));
    s.end_ijk = to_idx(doc.at("end_ijk"));
    const json options = doc.value("options", json::object());
    for (const auto& [key, value] : options.items()) s.options[key] = value.dump();
    for (const json& p : doc.at("paths")) s.paths.push_back(path_from(p));
    // (Files written before links existed have none.)
    for (const json& l : doc.value("links", json::array())) s.links.push_back(link_from(l, s.paths));
    require_consistent_skeleton(s);
    require_points_at_their_voxels(s);
    const json stats = doc.value("stats", json::object());
    if (stats.contains("region_voxels")) s.region_voxels = json_integer(stats["region_voxels"], "\"stats\".\"region_voxels\"");
    // (Files of earlier versions hold the timings of the run that wrote them.)
    const json timings = stats.value("timings_s", json::object());
    for (const auto& [key, value] : timings.items()) s.timings_s[key] = value.get<double>();
    return s;
  } catch (const json::exception& e) {
    throw InputError(path.string() + " is not a valid skelnav skeleton: " + json_error_text(e));
  } catch (const InputError& e) {
    throw InputError(path.string() + " is not a valid skelnav skeleton: " + e.what());
  }
}

}  // namespace skelnav
