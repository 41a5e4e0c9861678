#pragma once
// Tubes and balls drawn into a signed-distance buffer, slice by slice (phantom internals), so a
// phantom can be painted a slab at a time: a slice's values never depend on the others.

#include <cstdint>
#include <functional>
#include <vector>

#include "skelnav/core/geometry.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/phantom/phantom.hpp"

namespace skelnav::detail {

/// With a wall factor f, the tube of curve c is {x : |x - axis(s*)| < r(s*) (1 + f(c, s*, x - axis(s*)))}
/// (s* the arc length of the nearest axis point, mm; the offset in mm): a radial wall
/// perturbation. f must be pure (called from several threads) and outer_mm must cover the
/// widest perturbation. Without it the result is exactly the unperturbed one.
using WallFactor = std::function<double(int curve, double s_mm, const Vec3& offset_mm)>;

/// The tubes of a set of curves, ready to draw any slice: for every voxel within (tube radius +
/// outer_mm) of a curve, lower_slice lowers sd[voxel] to the signed distance to that curve's
/// tube surface, negative inside: (distance to the nearest point of the curve's axis) - (radius
/// there). So a tube of radius r(s) is {x : |x - axis(s*)| < r(s*)}, s* the nearest axis point
/// (narrow folds stay as deep as r says, which a union of cones would not). Different curves
/// combine by min (union), so branches join their parents without a notch. Voxels farther away
/// keep their value (initialise sd to +inf). Each segment is drawn only in the slab of voxels
/// that project onto it (plus a margin covering the outer side of bends), row by row, so the
/// cost follows the tube volume, not the scan. Needs a radius of curvature larger than r +
/// outer_mm (see min_bend_ratio). Built once (O(segments)); lower_slice is const and safe from
/// several threads at once.
class TubeRaster {
 public:
  TubeRaster(const std::vector<PhantomCurve>& curves, double outer_mm, const Geometry& grid,
             WallFactor wall_factor = {});
  /// Lowers slice k (nx x ny values, x fastest) as described above.
  void lower_slice(int64_t k, float* slice_sd) const;

 private:
  struct Segment {
    int curve = 0;
    Vec3 a, u;                            // start, unit direction
    double length = 0;                    // mm
    double ra = 0, rb = 0;                // radii at the ends
    double s0 = 0;                        // arc length (mm) of the curve at a
    double margin_lo = 0, margin_hi = 0;  // slab extension before a / after b (mm)
    Index3 lo{0, 0, 0}, hi{-1, -1, -1};   // voxel box (inclusive)
  };
  Geometry grid_;
  WallFactor wall_factor_;
  std::vector<Segment> segments_;
  std::vector<std::vector<int32_t>> segments_of_slice_;  // per slice k, in segment order
};

/// Every slice of the whole volume sd (the grid's voxels) drawn by a TubeRaster, threaded over
/// slices; the result does not depend on the thread count.
void rasterize_tubes(const std::vector<PhantomCurve>& curves, double outer_mm, const Geometry& grid, float* sd,
                     const RunContext& ctx, const WallFactor& wall_factor = {});

/// Balls (blind pockets) unioned with the tubes: lower_slice lowers sd to the signed distance to
/// each ball (|x - centre| - radius) within radius + outer_mm of its centre. O(ball volumes).
class BallRaster {
 public:
  BallRaster(std::vector<Vec3> centres_mm, std::vector<double> radii_mm, double outer_mm, const Geometry& grid);
  void lower_slice(int64_t k, float* slice_sd) const;

 private:
  std::vector<Vec3> centres_mm_;
  std::vector<double> radii_mm_;
  double outer_mm_;
  Geometry grid_;
  std::vector<Index3> lo_, hi_;  // each ball's voxel box (inclusive)
};

/// Every slice of the whole volume sd drawn by a BallRaster.
void rasterize_balls(const std::vector<Vec3>& centres_mm, const std::vector<double>& radii_mm, double outer_mm,
                     const Geometry& grid, float* sd);

}  // namespace skelnav::detail
