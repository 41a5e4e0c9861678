#pragma once
// The outside (overview) view: the whole navigable region seen from outside as a shaded
// surface (the region's 0/1 membership, trilinearly interpolated, iso-level 0.5), with the
// skeleton drawn on top (centerline and branches, always visible: the region is drawn
// semi-transparent around them when `see_through` is set) and the camera marked (a red disk
// at its position and a line along its view direction). For the viewer's map window and for
// `skelnav render --overview`.
//
// Cost: O(pixels * box diagonal / step); independent of the scan size (only the region's
// box is traversed). Identical output for any ctx.threads (rows in parallel).

#include <optional>

#include "skelnav/core/camera_pose.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/render/image.hpp"
#include "skelnav/render/render_frame.hpp"

namespace skelnav {

struct OverviewOptions {
  int width = 512;
  int height = 512;
  /// Direction (mm, LPS) from which the region is seen, pointing from the eye toward the region;
  /// default: from the patient's front (anterior, -y in LPS) looking posterior.
  Vec3 view{0, 1, 0};
  /// Screen up direction (LPS): superior by default.
  Vec3 up{0, 0, 1};
  double fov_deg = 30;
  /// The region surface at this opacity (1: opaque; < 1 shows the skeleton inside).
  double surface_opacity = 0.35;
  Rgba8 surface_colour{225, 170, 150, 255};
  Rgba8 background{20, 20, 28, 255};
  /// Where the camera is (marked), if any.
  std::optional<CameraPose> camera;
  Rgba8 camera_colour{255, 50, 50, 255};
  bool draw_skeleton = true;
  OverlayOptions overlays;
};

/// The eye pose the overview uses: looking along options.view at the region box's centre from
/// far enough that the whole box fits the field of view.
CameraPose overview_pose(const Region& region, const OverviewOptions& options);

/// Renders the overview. Uses scene.region and scene.skeleton (scene.scan and dfb_mm unused).
/// Throws InputError for an empty region or bad sizes.
Image render_overview(const RenderScene& scene, const OverviewOptions& options, const RunContext& ctx = {});

}  // namespace skelnav
