// The default edge cost keeps the voxel centerline on the analytic axis of bent tubes (bends
// of 1.5-5 radii, thick slices, haustral folds, a radius changing 3x) within 1.15 x the
// voxel-grid floor, where the paper's cost does not; the flight path does better than the
// floor, and the ends chosen by the library lie where the axis ends, rounded or cut flat.

#include <gtest/gtest.h>

#include <algorithm>

#include "skelnav/core/region.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/phantom/axis_offsets.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/skeleton/flight_path.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

namespace skelnav {
namespace {

struct Case {
  const char* name;
  BentTubePhantomOptions options;
};

// Small versions of docs/accuracy.md's cases (a few bends, radius 5-8 mm): 30-90k voxels each.
std::vector<Case> cases() {
  std::vector<Case> out;
  BentTubePhantomOptions o;
  o.bends = 3;
  o.radius_mm = 5;
  o.radius_ratio = 1.6;
  o.spacing_mm = {0.7, 0.7, 1.6};
  for (double ratio : {1.5, 2.5, 5.0}) {
    o.bend_ratio = ratio;
    out.push_back({"bends", o});
  }
  BentTubePhantomOptions folds = o;
  folds.bend_ratio = 2;
  folds.radius_ratio = 1;
  folds.radius_mm = 7;
  folds.fold_depth = 0.35;
  folds.spacing_mm = {0.7, 0.7, 1.0};
  out.push_back({"haustral folds", folds});
  BentTubePhantomOptions widening = o;
  widening.radius_mm = 3;
  widening.radius_ratio = 3;
  widening.bend_ratio = 2.5;
  widening.spacing_mm = {0.7, 0.7, 2.0};
  out.push_back({"radius 3x, 2 mm slices", widening});
  BentTubePhantomOptions flat = o;
  flat.bend_ratio = 2;
  flat.flat_ends = true;
  flat.seed = 5;
  out.push_back({"flat ends", flat});
  return out;
}

struct Measured {
  AxisScores voxel, flight;
  double end_error_mm = 0;  // the larger of S's and E's distances to the axis's ends
  double max_spacing_mm = 0;
};

Measured measure(const Phantom& ph, EdgeCost cost) {
  const Geometry& g = ph.ct.geometry;
  const PhantomCurve& truth = ph.truth.curves[0];
  Measured m;
  m.max_spacing_mm = std::max({g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z});
  const double trim = std::max(truth.radius_mm.front(), truth.radius_mm.back()) + m.max_spacing_mm;
  const Region region = Region::from_mask(ph.lumen);
  const std::vector<float> dfb = distance_from_boundary_mm(region);
  SkeletonOptions options;
  options.levels = 0;
  options.edge_cost = cost;
  const Skeleton s = skeletonize(region, dfb, options);
  m.voxel = score_against_axis(s.centerline().xyz_mm, truth, g, trim, 2 * m.max_spacing_mm);
  m.flight = score_against_axis(make_flight_path(s.centerline(), region, dfb).points_mm, truth, g, trim,
                                2 * m.max_spacing_mm);
  const Vec3 a = g.index_to_mm(to_vec3(s.source_ijk)), b = g.index_to_mm(to_vec3(s.end_ijk));
  const Vec3 front = truth.points_mm.front(), back = truth.points_mm.back();
  m.end_error_mm = std::min(std::max(distance(a, front), distance(b, back)), std::max(distance(a, back), distance(b, front)));
  return m;
}

TEST(CenterlineAccuracy, TheDefaultCostKeepsToTheAxisAndEndsWhereItEnds) {
  for (const Case& c : cases()) {
    const Phantom ph = make_bent_tube_phantom(c.options);
    const Measured m = measure(ph, SkeletonOptions{}.edge_cost);
    SCOPED_TRACE(std::string(c.name) + " bend ratio " + std::to_string(c.options.bend_ratio));
    EXPECT_LE(m.voxel.mean_over_floor(), 1.15);
    EXPECT_GE(m.voxel.axis_near, 0.98);
    EXPECT_LT(m.flight.mean_mm, m.voxel.floor_mm);
    EXPECT_LE(m.flight.p95_mm, 2 * m.max_spacing_mm);  // ends included
    EXPECT_LE(m.end_error_mm, 2 * m.max_spacing_mm);
  }
}

TEST(CenterlineAccuracy, ThePapersCostCutsTheCornersOfTightBends) {
  // The paper's 1/dfb, on the tightest bends: measurably off the axis (the test above can fail).
  const Case c = cases().front();
  const Phantom ph = make_bent_tube_phantom(c.options);
  const Measured paper = measure(ph, EdgeCost::kInverseDfb);
  const Measured ours = measure(ph, EdgeCost::kInverseDfbSquared);
  EXPECT_GT(paper.voxel.mean_over_floor(), 1.2);
  EXPECT_LT(ours.voxel.mean_over_floor(), paper.voxel.mean_over_floor() - 0.1);
}

TEST(CenterlineAccuracy, GivenEndsStayAsGiven) {
  const Phantom ph = make_bent_tube_phantom(cases().front().options);
  const Region region = Region::from_mask(ph.lumen);
  const std::vector<float> dfb = distance_from_boundary_mm(region);
  // Two wall voxels: the first and the last region voxels.
  SkeletonOptions options;
  options.levels = 0;
  options.source = 0;
  options.end = region.size() - 1;
  const Skeleton s = skeletonize(region, dfb, options);
  EXPECT_EQ(s.source_ijk, region.scan_ijk_of(0));
  EXPECT_EQ(s.end_ijk, region.scan_ijk_of(region.size() - 1));
  EXPECT_EQ(s.centerline().ijk.front(), s.end_ijk);
  EXPECT_EQ(s.centerline().ijk.back(), s.source_ijk);
}

}  // namespace
}  // namespace skelnav
