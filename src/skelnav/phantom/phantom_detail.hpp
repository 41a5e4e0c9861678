#pragma once
// Internals shared by the phantom generators (not part of the public API).
//
// Sections: deterministic random numbers · curves (Catmull-Rom, arc-length resampling,
// helical wiggle, curvature) · self-clearance check · grid of a scaled phantom ·
// tube rasterisation into a signed-distance buffer · final HU + mask pass with noise.

#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "skelnav/core/geometry.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/phantom/phantom.hpp"

namespace skelnav::detail {

// --- deterministic random numbers (mt19937 is specified by the standard; the
// distributions of <random> are not, so we draw uniforms ourselves) -------------
class PhantomRng {
 public:
  explicit PhantomRng(uint64_t seed) : engine_(static_cast<uint32_t>(seed ^ (seed >> 32))) {}
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) {
    const uint64_t a = engine_() >> 5, b = engine_() >> 6;  // 27 + 26 bits, as in genrand_res53
    const double u = (static_cast<double>(a) * 67108864.0 + static_cast<double>(b)) / 9007199254740992.0;
    return lo + (hi - lo) * u;
  }
  Vec3 uniform_vec(double half_width) {
    const double x = uniform(-half_width, half_width);
    const double y = uniform(-half_width, half_width);
    const double z = uniform(-half_width, half_width);
    return {x, y, z};
  }

 private:
  std::mt19937 engine_;
};

// --- curves --------------------------------------------------------------------
/// A control point of a tube: centre (mm) and radius (mm).
struct TubeKnot {
  Vec3 p_mm;
  double r_mm = 0;
};

/// Centripetal Catmull-Rom spline through the knots (positions and radii), ends
/// extrapolated so the curve starts at the first knot and stops at the last; then
/// resampled at a uniform arc-length step (mm). Needs >= 2 knots.
PhantomCurve spline_curve(const std::vector<TubeKnot>& knots, double step_mm);

/// Resamples a dense polyline at a uniform arc-length step (keeps both ends).
PhantomCurve resample_curve(const PhantomCurve& curve, double step_mm);

/// Adds a helical displacement of amplitude amplitude_mm(s) and wavelength (mm) around
/// the curve (parallel-transport frame), then resamples at step_mm.
PhantomCurve add_helical_wiggle(const PhantomCurve& curve, const std::function<double(double s_mm)>& amplitude_mm,
                                double wavelength_mm, double phase_rad, double step_mm);

/// The smallest ratio, along the curve, of the radius of curvature (from the turning
/// angle of consecutive chords of about `window_mm`) to (tube radius + outer_mm). Below 1
/// the inner side of a bend folds over itself. +inf for a straight curve.
double min_bend_ratio(const PhantomCurve& curve, double window_mm, double outer_mm);

/// Rounds off the bends of a curve that are too tight for its tube: resampled at
/// about 2 mm, points whose bend ratio (see min_bend_ratio) is below `target`, and their
/// neighbours within 20 mm, are moved towards the mean of their neighbours, pass after
/// pass (at most max_passes), until every bend ratio is >= target; then a spline through
/// the result, resampled at step_mm. The ends stay fixed. Deterministic.
PhantomCurve relax_bends(const PhantomCurve& curve, double outer_mm, double target, double step_mm,
                         int max_passes = 600);

/// Arc length (mm) at each point.
std::vector<double> arc_lengths(const PhantomCurve& curve);

// --- self-clearance ---------------------------------------------------------------
/// Checks that the tubes of a tree of curves (curves[c].parent; a branch starts on its
/// parent) keep apart: every pair of points whose distance along the tree exceeds
/// adjacency * (ra + rb + margin) is farther apart than ra + rb + margin in space, where
/// ra, rb are the radii (plus `outer_mm`). Samples every `sample_mm`. adjacency 1.6 lets
/// a single curve make U-turns of diameter >= ra + rb + margin; branches splitting at
/// an angle theta need adjacency >= 1 / sin(theta / 2).
/// Returns the worst clearance deficit (mm; <= 0 means fine). Cost O(samples^2).
double clearance_deficit_mm(const std::vector<PhantomCurve>& curves, double outer_mm, double margin_mm,
                            double sample_mm, double adjacency = 1.6);

// --- grid --------------------------------------------------------------------------
/// The grid of a phantom whose scale-1 grid is dims1 x spacing1: dims = round(dims1 *
/// scale) (at least 8), spacing such that the physical extent stays the same, centred
/// on the origin of physical space, identity direction. Throws InputError for a bad scale.
Geometry scaled_grid(const Index3& dims1, const Vec3& spacing1_mm, double scale);

// --- rasterisation ---------------------------------------------------------------------
/// For every voxel within (tube radius + outer_mm) of a curve, lowers sd[voxel] to the
/// signed distance to that curve's tube surface, negative inside: (distance to the
/// nearest point of the curve's axis) - (radius there). So a tube of radius r(s) is
/// {x : |x - axis(s*)| < r(s*)}, s* the nearest axis point (narrow folds stay as deep
/// as r says, which a union of cones would not). Different curves combine by min
/// (union), so branches join their parents without a notch. Voxels farther away keep
/// their value (initialise sd to +inf). Each segment is drawn only in the slab of
/// voxels that project onto it (plus a margin covering the outer side of bends), row by
/// row, so the cost follows the tube volume, not the scan. Needs a radius of curvature
/// larger than r + outer_mm (see min_bend_ratio). Threaded over slices; the result does
/// not depend on the thread count.
void rasterize_tubes(const std::vector<PhantomCurve>& curves, double outer_mm, const Geometry& grid, float* sd,
                     const RunContext& ctx);

// --- final pass ------------------------------------------------------------------------
/// 65536 samples of a unit Gaussian (Box-Muller on a fixed stream); voxel v of a phantom
/// with seed s gets table[hash(v, s) >> 48].
std::vector<float> gaussian_table();
inline uint64_t voxel_hash(uint64_t index, uint32_t seed) {  // splitmix64 finaliser
  uint64_t z = index * 0x9E3779B97F4A7C15ull + (uint64_t{seed} << 32 | seed) + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// Replaces the signed distances held in phantom.ct by HU: hu(i, j, k, sd) (sd = +inf
/// far from every tube) plus noise_hu * voxel_noise; sets phantom.lumen to sd < 0.
/// Threaded over slices, deterministic.
void finish_volume(Phantom& phantom, double noise_hu, uint32_t seed,
                   const std::function<float(int64_t i, int64_t j, int64_t k, float sd)>& hu, const RunContext& ctx);

/// Fills truth tips/source/end from curves: tips = last point of each curve.
void fill_truth_ends(PhantomTruth& truth);

/// Half-width (mm) of the partial-volume blend at every phantom surface: one mean voxel
/// spacing, so the HU changes from one tissue to the next over two voxels (10-90% over about
/// 1.1 voxels), as across an edge of a reconstructed clinical CT. (A one-voxel blend is sharper
/// than a scanner delivers: its trilinear iso-surfaces are terraced, which draws rings on a
/// volume-rendered wall.)
inline float partial_volume_half_width_mm(const Geometry& g) {
  return static_cast<float>((g.spacing_mm.x + g.spacing_mm.y + g.spacing_mm.z) / 3);
}

/// The partial-volume blend across a surface: 0 well inside (sd <= -h), 1 well outside.
inline float smooth_step(float sd, float h) {
  const float t = (sd + h) / (2 * h);
  return t <= 0 ? 0.f : t >= 1 ? 1.f : t * t * (3 - 2 * t);
}

}  // namespace skelnav::detail
