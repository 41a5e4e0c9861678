#pragma once
// The airway tree from one seed voxel in the trachea, with the upper threshold of the
// window chosen automatically (issue 25, item 4).
//
// Why: a hand-picked window either stripes the lumen (its air is noisy: on the shared chest
// CT half the trachea's air around the seed is clipped at -1000 HU and the rest scatters up
// to about -900, so -1024:-950 leaves noise holes and stripes) or leaks into the lung
// parenchyma through the thin, partial-volume bronchial walls (docs/segmentation.md).
//
// How: a flood ordered by intensity (a "water level" rising from the seed): voxels are popped
// in increasing HU (ties: lower scan index) from a priority queue holding the region's
// frontier. The voxels popped before the first one above a level t are exactly the
// connected component of [lower_hu, t] holding the seed, so one flood gives the region's
// size V(t) for every upper threshold t at once. The flood starts at the darkest voxel of
// the seed's 3x3x3 neighbourhood (a seed on a noise voxel would start the curve high), and
// V is sampled every step_hu from that voxel's value (rounded up to a multiple of step_hu)
// up to max_upper_hu. While the level rises through the airway's air and partial volume, V
// grows smoothly (on the chest CT 1-4% per 4 HU); when it crosses the lowest saddle of a
// wall, the flood pours into the parenchyma and V jumps (10x there). The leak test is
// relative (scale-free) and looks at that curve only (find_airway_leak): a step whose V is
// at least leak_factor times that of the step before, or of the step leak_window_steps
// before (a leak spread over a few steps), once the curve has settled, i.e. after a
// step at or above the seed neighbourhood's median (the lumen's own air) that grew by less
// than settled_growth. (Before that the level is still filling the lumen's own noisy air,
// where V can multiply from a few voxels to the whole trachea.) The window chosen is
// [lower_hu, the last sampled level before the leak's onset]: the steps just before the
// jump that grew faster than onset_factor x the flattest growth since settling belong to
// the leak (in a phantom tube whose air touches parenchyma directly, the parenchyma's air
// percolates towards the lumen over five steps before it jumps). The flood stops as soon as
// the leaking step holds leak_factor times the voxels it is compared with, so it never pops
// more than about leak_factor x the airway, wherever the lungs are.
//
// Connectivity: 6 by default. A 26-connected flood crosses a one-voxel wall through its
// edges and corners, so it leaks at a lower level (on the chest CT at -916 HU, 6-connected
// at -892) and the chosen window is lower (-924 against -896 HU) and the lumen noisier.
//
// After the window, unless fill_holes is false: (1) the holes of the region's slices, in
// axial, then coronal, then sagittal slices of its box: background pixels that the region
// encloses within the slice (4-connected background, 8-connected region), when the hole is
// small beside the cross-section around it (max_slice_hole_fraction, 1/8). Noise above the
// level leaves dents and streaks that reach the wall through a neighbouring slice: not
// enclosed in 3-D, yet they cap the DFB like a hole. The size limit keeps wall tissue that a
// curved bronchus happens to ring in one slice. (2) The enclosed cavities (fill_holes.hpp).
// No morphological closing: a closing would bridge neighbouring segmental bronchi (often one
// voxel of wall apart), which is worse for a skeleton than a dent in a wall.
//
// Units: HU (the scan's units); seed in voxel indices (ijk).
// Cost: O(F log F) time, F = voxels popped + frontier: at most about leak_factor x the
// chosen region plus its boundary (never the lungs; on the chest CT 99,000 voxels popped).
// Memory: one bit per scan voxel (zeroed, not walked), 16 bytes per popped or frontier
// voxel, and for the holes one byte per box voxel and O(box voxels) time. Serial;
// deterministic (ties by index). The scan is not modified. `voxels_tested` of the result's
// segmentation counts the voxels whose value was looked at (the work counter).
//
// Errors (InputError, with what to do): seed outside the volume; seed value above
// max_upper_hu (not air) or below lower_hu; bad options (step <= 0, connectivity). No leak
// up to max_upper_hu is not an error: the window stops there, or at the level where nothing
// more joins the region (leak.found false, said in the description).

#include <cstdint>
#include <string>
#include <vector>

#include "skelnav/core/volume.hpp"
#include "skelnav/segment/navigable_region.hpp"

namespace skelnav {

struct AirwayOptions {
  Index3 seed_ijk{0, 0, 0};  // a voxel in the trachea's air (or any airway)
  int connectivity = 6;      // 6 or 26; 6 resists leaks through thin walls (see above)
  float lower_hu = -1024;    // the window's lower end: the floor of the HU scale (air is -1000)
  float step_hu = 4;         // the curve's sampling step of the upper threshold
  float max_upper_hu = -500; // the highest upper threshold tried: well above air and lung
                             // parenchyma (-850), below soft tissue; a seed above it is not air
  /// A step that multiplies the region's voxels by at least this is a leak. Airway growth
  /// per 4 HU step is a few percent once settled; a leak into a lung multiplies it tens of times.
  double leak_factor = 2.0;
  /// ... or multiplies it by leak_factor over at most this many settled steps (a leak that
  /// pours in over a few steps: 26-connected, a phantom's parenchyma percolates so).
  int leak_window_steps = 4;
  /// The curve has settled (the level has filled the lumen's own air) at the first step that
  /// grew the region by less than this fraction; leaks are looked for after it.
  double settled_growth = 0.25;
  /// A leak can start slowly (the parenchyma's air percolating towards the lumen): the steps
  /// just before the jump that grew by more than this many times the flattest growth seen
  /// since settling are taken as its onset, and the window ends before them.
  double onset_factor = 2.0;
  bool fill_holes = true;    // add the region's enclosed cavities (fill_holes.hpp) and its slice holes
  /// A hole of a slice (axial, coronal, sagittal) is filled when its area is at most this
  /// fraction of the region's cross-section around it plus the hole; 0: no slice holes.
  double max_slice_hole_fraction = 0.125;
};

/// One sample of the curve: the component of [lower_hu, upper_hu] holding the seed has
/// `voxels` voxels (before hole filling).
struct AirwayStep {
  float upper_hu = 0;
  int64_t voxels = 0;
  bool lower_bound = false;  // the flood stopped early in this step: it holds at least `voxels`
};

struct AirwayLeak {
  bool found = false;
  int64_t settled_step = -1;  // index of the first settled step, -1: never settled
  int64_t leak_step = -1;     // index of the leak step (found), else -1
  int64_t base_step = -1;     // the step the leak step is leak_factor x of
  int64_t chosen_step = -1;   // the step whose level is the window's upper end
  double flattest_growth = 0; // the smallest relative growth of a step from settling to the leak
};

/// The leak test on a curve (sizes ascending with upper_hu, as sampled): the first settled
/// step is the first one at or above fill_level_hu that grew by less than settled_growth;
/// the leak is the first later step with at least leak_factor x the voxels of the one
/// before, or of the one leak_window_steps before (not before the settled step); the step chosen is the last one before it that grew by at most onset_factor x
/// the flattest growth since settling (the leak's onset). Without a leak the last step is
/// chosen. Pure; O(steps).
/// Empty curve: chosen_step -1.
AirwayLeak find_airway_leak(const std::vector<AirwayStep>& curve, float fill_level_hu, const AirwayOptions& options);

struct AirwayResult {
  Segmentation segmentation;      // one region, the airway (holes filled), as region_from_seed's
  float lower_hu = 0, upper_hu = 0;  // the chosen window (HU)
  std::vector<AirwayStep> curve;  // every step sampled, the leak step last when found
  AirwayLeak leak;
  float fill_level_hu = 0;        // the median of the seed's 3x3x3 neighbourhood (settling starts there)
  int64_t window_voxels = 0;      // the component of the chosen window, before hole filling
  int64_t slice_holes_filled = 0; // voxels added as holes of a slice
  int64_t holes_filled = 0;       // voxels added by fill_region_holes after that
  std::string reason;             // why that window, e.g. "chosen: the region grew 1.1% per 4 HU up to there, then 10x at -892 HU, a leak (...)"
  std::string description;        // one line: "airway window -1024:-896 HU (" + reason + ")"
};

/// The airway component holding the seed, its window's upper end chosen below the first
/// leak (see the file comment).
AirwayResult airway_from_seed(const ScalarVolume& scan, const AirwayOptions& options);

}  // namespace skelnav
