#pragma once
// The overview panel: the whole navigable region seen from outside with the skeleton
// (the renderer's render_overview, computed once), and on top of it, every frame, the
// findings (orange) and the camera (red disk, line along its view); clicking near a
// skeleton point picks it (the viewer then moves the camera there).
// Points are placed with the overview's own eye pose (render/overview.hpp overview_pose),
// so marks, picks and the rendered picture agree.
// Cost: the base costs one overview rendering; each frame copies it and draws the marks,
// O(pixels + findings); a pick projects every skeleton point, O(skeleton points).

#include <optional>
#include <vector>

#include "skelnav/core/camera_pose.hpp"
#include "skelnav/render/overview.hpp"
#include "skelnav/render/render_frame.hpp"
#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav::viewer {

struct OverviewPanel {
  Image base;        // region + skeleton, no camera
  CameraPose eye;    // the pose base was rendered from
};

/// Renders the base (no camera marked). Throws InputError for an empty region.
OverviewPanel make_overview_panel(const RenderScene& scene, int width, int height, const RunContext& ctx = {});

/// The patient directions ("R", "L", "A", "P", "S", "I") at the edges of a picture seen from `eye`:
/// the patient axis nearest the screen's right, and the one nearest its up among the others.
struct OverviewLabels {
  const char* left = "";
  const char* right = "";
  const char* top = "";
  const char* bottom = "";
};
OverviewLabels overview_labels(const CameraPose& eye);

/// The base with the orientation labels, the marks and the camera drawn.
Image draw_overview(const OverviewPanel& panel, const std::vector<Vec3>& marks_mm, const CameraPose& camera);

struct SkeletonPoint {
  int path = 0;       // index in skeleton.paths
  int64_t index = 0;  // point of that path
};

/// The skeleton point whose projection lies nearest pixel (x_px, y_px) of the panel, if
/// within max_distance_px; among points at (nearly) the same pixel the one nearest the eye
/// wins; then the lower path and index (deterministic).
std::optional<SkeletonPoint> pick_skeleton_point(const OverviewPanel& panel, const Skeleton& skeleton, double x_px,
                                                 double y_px, double max_distance_px);

}  // namespace skelnav::viewer
