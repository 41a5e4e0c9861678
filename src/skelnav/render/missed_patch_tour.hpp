#pragma once
// A tour of the missed patches: after the fly-throughs (one way or both ways), camera poses
// that leave the flight path for each patch of unseen wall, look at it from inside the lumen
// and come back, so that a reader sees what the flights hid behind folds (Pickhardt et al.
// report 97.9% of the colon wall seen once the missed patches are reviewed; coverage.hpp
// measures what is seen).
//
// Patches: the connected components of unseen wall faces (two faces connect when their
// voxels are equal or 26-neighbours, as summarize_coverage's missed patches) of at least
// min_patch_mm2.
//
// A patch's viewpoint: candidates inside the lumen facing the patch are tried, and the one
// that sees the most of the patch's area (coverage.hpp's visibility test on the patch's faces
// alone, with a candidate_depth_size depth map) wins (ties: the shorter detour). Candidates:
// the patch's wall point w (its face nearest the area-weighted centroid) moved into the lumen
// along the patch's mean normal by 1/4, 1/2, 3/4 and 1 of its distance d to the flight path,
// and the points 0.4, 0.7 and 1.0 of the way from w to the path samples at arc a and a +- d,
// a +- 2d (a: the arc of the sample nearest w). A candidate must lie in the region at least
// min_clearance_mm from the wall (its voxel's DFB), and be reached from one of those five path
// samples by a straight segment that stays in the region at that clearance (sampled every half
// smallest spacing): the detour never leaves the region. A patch that no candidate sees any
// of is counted as unreached.
//
// A detour (the frames of one stop): from the path sample to the viewpoint every step_mm, the
// view turning from the path's tangent to the patch; look_frames frames at the viewpoint
// looking at w; back to the path sample every step_mm, looking along the path.
//
// Rounds: the stops of one round are planned for the patches left unseen so far, their frames
// measured with the full coverage options (seen_faces), and the next round plans for what is
// still unseen (the rest of a patch too large for one look), up to `rounds` rounds or until a
// round adds no stop. The stops are then ordered by the arc where they leave the path
// (nearest first along the path from its start E), and `frames` concatenates their detours.
//
// Units: mm, LPS. Cost per round: patches x candidates (up to 19) x (candidate depth map +
// the patch's faces) + the round's frames x (depth map + faces) (coverage.hpp). Memory: the
// surface's flags and labels. Identical output for any ctx.threads. Degenerate cases: an
// empty path or surface gives no stop; seen flags of another size are an InputError.

#include <cstdint>
#include <span>
#include <vector>

#include "skelnav/camera/camera_script.hpp"
#include "skelnav/core/camera_pose.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/render/coverage.hpp"
#include "skelnav/skeleton/flight_path.hpp"

namespace skelnav {

struct PatchTourOptions {
  double min_patch_mm2 = 25;      // visit patches of at least this area (coverage's --min-patch)
  double step_mm = 3;             // spacing of a detour's frames
  int look_frames = 2;            // frames at the viewpoint, looking at the patch
  double fov_deg = 90;            // the tour camera's vertical field of view
  int rounds = 4;                 // plan, measure, plan again for what is still unseen
  CoverageOptions coverage;       // frustum aspect and depth map of the measure (as the flights')
  int candidate_depth_size = 64;  // depth map of a candidate's test
  double min_clearance_mm = 0;    // 0: one voxel diagonal
  Vec3 vertical{0, -1, 0};        // up is kept as near this as the view allows (LPS: anterior)
};

struct PatchTourStop {
  MissedPatch patch;              // area, faces, centroid, wall point, DFS (coverage.hpp)
  double leave_arc_mm = 0;        // arc of the flight path where the detour leaves and returns
  Vec3 viewpoint_mm;              // where the camera looks at the patch from
  Vec3 look_at_mm;                // the patch's wall point
  double seen_area_mm2 = 0;       // of the patch, seen from the viewpoint (the candidate test)
  int64_t first_frame = 0;        // the detour's frames in PatchTourPlan::frames
  int64_t frame_count = 0;
  int round = 0;                  // 0-based round that planned it
};

struct PatchTourPlan {
  std::vector<PatchTourStop> stops;  // by leave_arc_mm ascending (ties: larger patch first)
  std::vector<CameraPose> frames;    // every detour, in stop order
  std::vector<uint8_t> seen;         // wall faces seen by the flights and every detour frame
  double percent_before = 0;         // the flights' (the seen flags given)
  double percent_after = 0;          // with the tour's frames
  int64_t patches_unreached = 0;     // patches >= min_patch that no candidate saw any of
  int rounds_run = 0;
};

/// Plans the tour (see the file comment). `seen_by_flights` are the flights' seen flags
/// (seen_faces of the antegrade and/or retrograde frames, one per face of `surface`).
PatchTourPlan plan_patch_tour(const WallSurface& surface, const Region& region, std::span<const float> dfb_mm,
                              std::span<const uint8_t> seen_by_flights, const FlightPath& path,
                              const PatchTourOptions& options = {}, const RunContext& ctx = {});

/// The tour's frames for a poses file (camera_script.hpp's camera_frames_to_json, the format
/// `skelnav navigate` writes): frame n at t = n * step_mm / params.fly_speed_mm_s, manual mode,
/// with the DFB, DFS and arc of the camera there (camera_state_at). InputError for a pose
/// outside the region (none of plan_patch_tour's is).
std::vector<CameraFrame> patch_tour_camera_frames(const PatchTourPlan& plan, const CameraWorld& world,
                                                  const CameraParams& params, double step_mm);

/// True when the straight segment a-b stays in the region at least clearance_mm from the wall
/// (the DFB of the voxel nearest each sample, every half smallest spacing).
bool segment_in_region(const Region& region, std::span<const float> dfb_mm, const Vec3& a_mm, const Vec3& b_mm,
                       double clearance_mm);

}  // namespace skelnav
