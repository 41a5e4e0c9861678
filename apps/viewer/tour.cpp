#include "tour.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "skelnav/render/flythrough.hpp"

namespace skelnav::viewer {

PatchTour make_patch_tour(const Scene& scene, const CameraParams& params, int width, int height,
                          const RunContext& ctx) {
  PatchTour tour;
  ctx.report("tour: flights", 0.0);
  const std::vector<CameraFrame> frames =
      fly_through_frames(scene.region, scene.dfb_mm, scene.path, FlyDirection::both, 10.0, params);
  std::vector<CameraPose> poses;
  poses.reserve(frames.size());
  for (const CameraFrame& f : frames) poses.push_back(f.pose);
  tour.surface = extract_wall_surface(scene.region, scene.dfb_mm);
  PatchTourOptions o;
  o.fov_deg = params.fov_deg;
  o.coverage.width = std::max(1, width);
  o.coverage.height = std::max(1, height);
  o.vertical = params.vertical;
  ctx.report("tour: coverage of the flights", 0.0);
  tour.seen_by_flights = seen_faces(tour.surface, scene.region, scene.dfb_mm, poses, o.coverage, ctx);
  tour.plan = plan_patch_tour(tour.surface, scene.region, scene.dfb_mm, tour.seen_by_flights, scene.path, o, ctx);
  // Which faces each stop shows first (in stop order), for the overview and the progress.
  tour.first_stop_seeing.assign(tour.seen_by_flights.size(), -1);
  CoverageOptions co = o.coverage;
  co.depth_width = co.depth_height = 128;
  RunContext inner = ctx;
  inner.progress = nullptr;
  for (size_t s = 0; s < tour.plan.stops.size(); ++s) {
    ctx.report("tour: what each stop shows", static_cast<double>(s) / tour.plan.stops.size());
    const PatchTourStop& stop = tour.plan.stops[s];
    const std::span<const CameraPose> stop_frames(tour.plan.frames.data() + stop.first_frame,
                                                  static_cast<size_t>(stop.frame_count));
    const std::vector<uint8_t> seen = seen_faces(tour.surface, scene.region, scene.dfb_mm, stop_frames, co, inner);
    for (size_t f = 0; f < seen.size(); ++f)
      if (seen[f] && !tour.seen_by_flights[f] && tour.first_stop_seeing[f] < 0)
        tour.first_stop_seeing[f] = static_cast<int32_t>(s);
  }
  tour.visited.assign(tour.plan.stops.size(), 0);
  tour.frame_interval_s = o.step_mm / std::max(1e-6, params.fly_speed_mm_s);
  ctx.report("tour: what each stop shows", 1.0);
  return tour;
}

int next_tour_stop(const PatchTour& tour, double camera_arc_mm) {
  int best = -1;
  double best_d = 0;
  for (size_t s = 0; s < tour.plan.stops.size(); ++s) {
    if (tour.visited[s]) continue;
    const double d = std::abs(tour.plan.stops[s].leave_arc_mm - camera_arc_mm);
    if (best < 0 || d < best_d) {
      best = static_cast<int>(s);
      best_d = d;
    }
  }
  return best;
}

double tour_percent_seen(const PatchTour& tour) {
  double seen = 0;
  for (size_t f = 0; f < tour.seen_by_flights.size(); ++f) {
    const int32_t s = tour.first_stop_seeing[f];
    if (tour.seen_by_flights[f] || (s >= 0 && tour.visited[static_cast<size_t>(s)]))
      seen += tour.surface.area_mm2[f];
  }
  return tour.surface.total_area_mm2 > 0 ? 100.0 * seen / tour.surface.total_area_mm2 : 0.0;
}

int tour_visited_count(const PatchTour& tour) {
  return static_cast<int>(std::count(tour.visited.begin(), tour.visited.end(), uint8_t{1}));
}

void draw_tour_on_overview(Image& image, const OverviewPanel& panel, const PatchTour& tour) {
  const Rgba8 unseen{255, 0, 200, 255}, shown{0, 220, 255, 255};
  for (size_t f = 0; f < tour.seen_by_flights.size(); ++f) {
    if (tour.seen_by_flights[f]) continue;
    const int32_t s = tour.first_stop_seeing[f];
    const bool now_seen = s >= 0 && tour.visited[static_cast<size_t>(s)];
    const auto p = project_point(panel.eye, image.width, image.height, tour.surface.centre_mm[f]);
    if (!p) continue;
    const int x = static_cast<int>(p->x_px), y = static_cast<int>(p->y_px);
    if (x < 0 || y < 0 || x >= image.width || y >= image.height) continue;
    image.set(x, y, now_seen ? shown : unseen);
  }
}

std::string tour_progress_text(const PatchTour& tour) {
  char text[200];
  std::snprintf(text, sizeof text, "tour: %d of %zu patches flown; wall seen %.1f%% (both flights) -> %.1f%% now, %.1f%% after all",
                tour_visited_count(tour), tour.plan.stops.size(), tour.plan.percent_before, tour_percent_seen(tour),
                tour.plan.percent_after);
  return text;
}

}  // namespace skelnav::viewer
