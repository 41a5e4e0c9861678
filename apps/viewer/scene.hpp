#pragma once
// What the navigator shows, loaded once: the scan, the navigable region, its DFB, the
// skeleton (read from a *.skel.json or computed here, paper §2) and the flight path the
// automatic mode follows. No SDL, no GL: testable headless.

#include <string>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/core/volume.hpp"
#include "skelnav/skeleton/flight_path.hpp"
#include "skelnav/skeleton/skeleton.hpp"
#include "skelnav/skeleton/skeletonize.hpp"
#include "skelnav/region_options.hpp"  // apps/skelnav: the CLI's region options and loader

namespace skelnav::viewer {

struct SceneOptions {
  std::string input;               // DICOM folder or volume file
  std::string skeleton_path;       // *.skel.json; empty: compute the skeleton
  cli::RegionOptions region;       // how the navigable region is chosen
  SourceSide source_side = SourceSide::kFarthest;  // when computing the skeleton
  int levels = SkeletonOptions{}.levels;  // branch levels when computing the skeleton (default: all)
};

struct Scene {
  std::string input;
  ScalarVolume scan;               // HU
  Region region;
  std::vector<float> dfb_mm;       // per region voxel
  Skeleton skeleton;               // paths[0]: centerline from the end E to the source S
  FlightPath path;                 // smoothed centerline (E -> S), what automatic mode flies
  std::string description;         // region and skeleton summary, for the status/log
};

/// Reads the scan, builds the region (apps/skelnav/region_options.hpp), its DFB, reads or
/// computes the skeleton and the flight path, reporting stages through ctx.progress
/// ("read+region", "dfb", "skeleton", "flight path").
/// InputError: the scan or region options are wrong (message from the loader), the skeleton
/// file is unreadable, was made on another grid than the scan (its "volume" geometry
/// differs), or has no centerline.
/// Cost: dominated by the DFB and the MCS tree, O(region voxels log region voxels).
Scene load_scene(const SceneOptions& options, const RunContext& ctx = {});

/// The second half of load_scene, for a scene whose input, scan, region and description are
/// set already (the navigator's seed click, region_choice.hpp): the DFB, the skeleton (read
/// when options.skeleton_path is given, else computed with options.source_side and levels)
/// and the flight path, stages "dfb", "skeleton", "flight path". On an exception `scene`
/// keeps its scan (the caller can go on showing it).
void complete_scene(Scene& scene, const SceneOptions& options, const RunContext& ctx = {});

}  // namespace skelnav::viewer
