// Skeleton as 3D Slicer markups: one open curve per path, in LPS millimetres.

#include <fstream>
#include <nlohmann/json.hpp>

#include "skelnav/core/error.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/skeleton_exports.hpp"

namespace skelnav {

void write_skeleton_markups(const Skeleton& skeleton, const std::filesystem::path& path) {
  using nlohmann::json;
  json markups = json::array();
  const auto curve = [&](const std::string& name, const std::vector<Vec3>& xyz_mm, const json& colour) {
    json points = json::array();
    for (size_t i = 0; i < xyz_mm.size(); ++i) {
      const Vec3& v = xyz_mm[i];
      points.push_back({{"id", std::to_string(i + 1)},
                        {"label", name + "-" + std::to_string(i + 1)},
                        {"position", {v.x, v.y, v.z}},
                        {"positionStatus", "defined"}});
    }
    markups.push_back({{"type", "Curve"},
                       {"name", name},
                       {"coordinateSystem", "LPS"},
                       {"coordinateUnits", "mm"},
                       {"controlPoints", points},
                       {"display", {{"color", colour}, {"selectedColor", colour}, {"pointLabelsVisibility", false}}}});
  };
  // Slicer's colours: the main centerline green as in the paper's Fig. 6, branches yellow,
  // the links that close the loops the spanning tree cut magenta.
  for (const SkeletonPath& p : skeleton.paths)
    curve(p.level == 0 ? "Centerline" : "Branch-" + std::to_string(p.id) + "-L" + std::to_string(p.level), p.xyz_mm,
          p.level == 0 ? json::array({0.1, 0.9, 0.2}) : json::array({1.0, 0.85, 0.1}));
  for (size_t i = 0; i < skeleton.links.size(); ++i)
    curve("Link-" + std::to_string(i + 1), skeleton.links[i].xyz_mm, json::array({0.9, 0.2, 0.9}));
  const json doc = {
      {"@schema",
       "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/"
       "markups-schema-v1.0.3.json#"},
      {"markups", markups}};
  write_file_atomically(path, [&](const std::filesystem::path& temporary) {
    std::ofstream out(temporary);
    out << doc.dump(1) << '\n';
    if (!out) throw InputError("cannot write " + path.string() + " (disk full or no permission?)");
  });
}

}  // namespace skelnav
