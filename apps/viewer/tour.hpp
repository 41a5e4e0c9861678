#pragma once
// The navigator's tour of the missed patches (render/missed_patch_tour.hpp): planned once for
// the scene (both-way automatic flights sampled at 10 frames/s, their coverage, then the
// detours), then flown stop by stop: "next missed patch" takes the unvisited stop whose
// detour leaves the flight path nearest the camera, and the camera follows its frames (out to
// the viewpoint, a look at the patch, back), one frame every step / fly speed seconds.
// The overview marks the wall unseen by the flights and the stops flown so far (magenta) and
// what the stops flown showed (cyan).
// Cost: planning as missed_patch_tour.hpp plus one coverage pass per stop (which faces each
// stop shows, depth map 128); flying a stop costs nothing but the camera.

#include <cstdint>
#include <string>
#include <vector>

#include "overview.hpp"
#include "scene.hpp"
#include "skelnav/camera/camera_model.hpp"
#include "skelnav/render/coverage.hpp"
#include "skelnav/render/missed_patch_tour.hpp"

namespace skelnav::viewer {

struct PatchTour {
  PatchTourPlan plan;
  WallSurface surface;
  std::vector<uint8_t> seen_by_flights;
  std::vector<int32_t> first_stop_seeing;  // per face: the first stop whose frames show it, -1 none
  std::vector<uint8_t> visited;            // per stop
  int current = -1;                        // the stop being flown, -1: none
  int64_t frame = 0;                       // its next frame
  double clock_s = 0;                      // time since its last frame
  double frame_interval_s = 0.15;          // step_mm / fly speed
};

/// Plans the tour of `scene` for a camera of `params` (fov, fly speed) whose coverage frustum has
/// the aspect width x height (the navigator passes 1 x 1, as `skelnav coverage` measures).
PatchTour make_patch_tour(const Scene& scene, const CameraParams& params, int width, int height,
                          const RunContext& ctx = {});

/// The unvisited stop nearest the camera's arc along the flight path; -1 when all are visited.
int next_tour_stop(const PatchTour& tour, double camera_arc_mm);

/// Percentage of the wall seen by the flights and the stops visited so far.
double tour_percent_seen(const PatchTour& tour);
int tour_visited_count(const PatchTour& tour);

/// Marks the unseen wall (magenta) and what visited stops showed (cyan) on the overview.
void draw_tour_on_overview(Image& overview, const OverviewPanel& panel, const PatchTour& tour);

/// "tour: 3 of 17 patches flown; wall seen 96.1% (flights) -> 97.0% now, 99.3% after all".
std::string tour_progress_text(const PatchTour& tour);

}  // namespace skelnav::viewer
