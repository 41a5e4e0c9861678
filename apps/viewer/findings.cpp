#include "findings.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "skelnav/core/error.hpp"
#include "skelnav/core/json_document.hpp"
#include "skelnav/io/atomic_file.hpp"

namespace skelnav::viewer {

std::string next_finding_name(const Findings& findings) {
  for (size_t n = findings.marks.size() + 1;; ++n) {
    const std::string name = "finding " + std::to_string(n);
    bool used = false;
    for (const Finding& f : findings.marks) used = used || f.name == name;
    if (!used) return name;
  }
}

std::string findings_json(const Findings& findings) {
  nlohmann::json j;
  j["format"] = "skelnav-findings";
  j["version"] = 1;
  j["coordinate_system"] = "LPS";
  j["units"] = "mm";
  j["scan"] = findings.scan;
  j["findings"] = nlohmann::json::array();
  for (const Finding& f : findings.marks)
    j["findings"].push_back({{"name", f.name}, {"xyz_mm", {f.xyz_mm.x, f.xyz_mm.y, f.xyz_mm.z}}, {"dfs_mm", f.dfs_mm}});
  return j.dump(2) + "\n";
}

void write_findings_json(const Findings& findings, const std::filesystem::path& path) {
  const std::string text = findings_json(findings);
  write_file_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.flush();
    if (!out) throw InputError("cannot write " + path.string() + "; check the folder and free space");
  });
}

Findings read_findings_json(const std::filesystem::path& path) {
  const nlohmann::json j = read_json_file(path, "findings file");
  if (!j.is_object() || !j.contains("format") || j["format"] != "skelnav-findings")
    throw InputError(path.string() + " is not a skelnav findings file (expected \"format\": \"skelnav-findings\")");
  if (!j.contains("version") || j["version"] != 1)
    throw InputError(path.string() + ": unsupported findings version (this viewer reads version 1)");
  // Coordinates in other units or axes would put every mark elsewhere.
  if (j.contains("units") && j["units"] != "mm")
    throw InputError(path.string() + ": \"units\" is " + j["units"].dump() + "; skelnav findings are in mm");
  if (j.contains("coordinate_system") && j["coordinate_system"] != "LPS")
    throw InputError(path.string() + ": \"coordinate_system\" is " + j["coordinate_system"].dump() +
                     "; skelnav findings are in LPS (DICOM patient coordinates)");
  Findings out;
  if (j.contains("scan") && !j["scan"].is_string()) throw InputError(path.string() + ": \"scan\" must be a string");
  out.scan = j.value("scan", "");
  if (!j.contains("findings") || !j["findings"].is_array())
    throw InputError(path.string() + ": \"findings\" must be an array");
  size_t n = 0;
  for (const auto& e : j["findings"]) {
    const std::string where = path.string() + ": finding " + std::to_string(n++);
    if (!e.is_object() || !e.contains("xyz_mm") || !e["xyz_mm"].is_array() || e["xyz_mm"].size() != 3)
      throw InputError(where + " needs \"xyz_mm\": [x, y, z]");
    Finding f;
    try {
      f.name = e.value("name", next_finding_name(out));
      f.xyz_mm = {e["xyz_mm"][0].get<double>(), e["xyz_mm"][1].get<double>(), e["xyz_mm"][2].get<double>()};
      f.dfs_mm = e.value("dfs_mm", 0.0);
    } catch (const nlohmann::json::exception& ex) {
      throw InputError(where + " has a value of the wrong type: " + ex.what());
    }
    if (!is_finite(f.xyz_mm)) throw InputError(where + " has a coordinate that is not a finite number");
    out.marks.push_back(f);
  }
  return out;
}

}  // namespace skelnav::viewer
