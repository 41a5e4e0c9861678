#pragma once
// Findings: points marked on the wall during navigation, with a name, their position
// (mm, LPS) and the distance from source (DFS, mm) along the flight path at the nearest
// path sample; saved and loaded as JSON (docs/viewer.md, "Findings file"):
//   {"format": "skelnav-findings", "version": 1, "coordinate_system": "LPS", "units": "mm",
//    "scan": "...", "findings": [{"name": "polyp 1", "xyz_mm": [x, y, z], "dfs_mm": d}, ...]}

#include <filesystem>
#include <string>
#include <vector>

#include "skelnav/core/vec3.hpp"

namespace skelnav::viewer {

struct Finding {
  std::string name;
  Vec3 xyz_mm;
  double dfs_mm = 0;
};

struct Findings {
  std::string scan;               // the scan they were marked on (informative)
  std::vector<Finding> marks;
};

/// Straight-line distance (mm) between two marks.
inline double finding_distance_mm(const Finding& a, const Finding& b) { return distance(a.xyz_mm, b.xyz_mm); }

/// The next free default name: "finding 1", "finding 2", ...
std::string next_finding_name(const Findings& findings);

std::string findings_json(const Findings& findings);
/// Writes atomically (no partial file on failure).
void write_findings_json(const Findings& findings, const std::filesystem::path& path);
/// Throws InputError naming the problem (missing file, not JSON, wrong format, bad entry).
Findings read_findings_json(const std::filesystem::path& path);

}  // namespace skelnav::viewer
