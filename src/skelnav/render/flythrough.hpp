#pragma once
// Camera poses for fly-through movies and coverage: the camera model's automatic mode
// (camera/camera_script.hpp, paper §3.2) along the skeleton's main centerline, in the
// directions an endoscopist names:
//   antegrade  = away from the skeleton's source S (DFS increasing; for a colon whose source
//                is the rectum, rectum -> cecum),
//   retrograde = toward the source S (DFS decreasing).
// Also a single pose at a given DFS for `skelnav render --at-dfs`.

#include <span>
#include <string_view>
#include <vector>

#include "skelnav/camera/camera_model.hpp"
#include "skelnav/camera/camera_script.hpp"
#include "skelnav/core/camera_pose.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/skeleton/flight_path.hpp"
#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav {

enum class FlyDirection { antegrade, retrograde, both };

/// "antegrade" | "retrograde" | "both"; InputError otherwise.
FlyDirection parse_fly_direction(std::string_view name);
std::string_view fly_direction_name(FlyDirection direction);
/// The camera model's direction for one of antegrade / retrograde.
PathDirection path_direction_of(FlyDirection direction);

/// The flight path of the skeleton's main centerline (paths[0]) in the region.
/// InputError when the skeleton has no paths, was made on another grid, or its centerline
/// leaves the region (with what to do).
FlightPath centerline_flight_path(const Skeleton& skeleton, const Region& region, std::span<const float> dfb_mm);

/// Frames of a pure automatic fly-through at `fps` (replay_fly_through), one direction;
/// for `both`, the antegrade flight followed by the retrograde one (times continue).
/// Cost: duration / params.time_step_s camera steps. Deterministic. InputError for a speed
/// that is not a positive number, or one that would take more than 1,000,000 frames.
/// notes (when given) gets a line per direction whose flight stopped short of the path's end
/// (unfinished_flight_note).
std::vector<CameraFrame> fly_through_frames(const Region& region, std::span<const float> dfb_mm,
                                            const FlightPath& path, FlyDirection direction, double fps,
                                            const CameraParams& params = {},
                                            std::vector<std::string>* notes = nullptr);

/// InputError unless dfs_mm is finite and within [lo_mm - 1, hi_mm + 1] (a centerline's DFS
/// range; the message gives it). pose_at_dfs's check, for a command to make before the scan is read.
void check_dfs_in_range(double dfs_mm, double lo_mm, double hi_mm);

/// The pose on the flight path at the sample whose DFS is nearest to dfs_mm, looking
/// look_ahead_mm along the path (antegrade: toward increasing DFS; retrograde: decreasing),
/// up as level as possible with params.vertical. InputError for an empty path or a DFS
/// outside the path's range by more than 1 mm (the message gives the range).
CameraPose pose_at_dfs(const FlightPath& path, double dfs_mm, FlyDirection direction, double fov_deg,
                       double look_ahead_mm = 15.0, const Vec3& vertical = {0, -1, 0});

}  // namespace skelnav
