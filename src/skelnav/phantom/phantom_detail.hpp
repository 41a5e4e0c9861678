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
///
/// With a wall_factor f, the tube of curve c is {x : |x - axis(s*)| < r(s*) (1 + f(c, s*, x - axis(s*)))}
/// (s* the arc length of the nearest axis point, mm; the offset in mm): a radial wall
/// perturbation. f must be pure (called from several threads) and outer_mm must cover the
/// widest perturbation. Without it the result is exactly the unperturbed one.
using WallFactor = std::function<double(int curve, double s_mm, const Vec3& offset_mm)>;
void rasterize_tubes(const std::vector<PhantomCurve>& curves, double outer_mm, const Geometry& grid, float* sd,
                     const RunContext& ctx, const WallFactor& wall_factor = {});

/// Lowers sd to the signed distance to each ball (|x - centre| - radius) within radius +
/// outer_mm of its centre: blind pockets unioned with the tubes. Serial, O(ball volumes).
void rasterize_balls(const std::vector<Vec3>& centres_mm, const std::vector<double>& radii_mm, double outer_mm,
                     const Geometry& grid, float* sd);

// --- wall variants (wall_variants.cpp): noise, bulges, pockets ---------------------------
/// Parallel-transport frames along a curve: arc length, unit tangent and two normals at each point.
struct CurveFrames {
  std::vector<double> s_mm;
  std::vector<Vec3> tangent, n1, n2;
  /// Index of the point nearest arc length s (binary search).
  size_t index_at(double s) const;
};
CurveFrames parallel_transport_frames(const PhantomCurve& curve);

/// A smooth random radial perturbation of the walls of a set of curves, in [-amplitude,
/// amplitude] (relative to the local radius): per curve, a sum of 6 harmonics
/// cos(m theta + 2 pi u / lambda + phase) with m in 0..3 around the axis (theta in the
/// curve's parallel-transport frame), lambda in 1..3 local radii along it (u = the arc
/// length in local radii), seeded weights and phases. The angular terms fade towards the
/// axis's extension beyond a free end (weight = the offset's share perpendicular to the
/// tangent), so a cap stays continuous. Pure: safe from several threads.
class WallNoise {
 public:
  WallNoise(const std::vector<PhantomCurve>& curves, double amplitude, uint64_t seed);
  /// The relative perturbation at arc length s of curve c, at the given offset from the axis (mm).
  double operator()(int curve, double s_mm, const Vec3& offset_mm) const;
  /// The same at an angle in the curve's frame, perpendicular to the axis.
  double at_angle(int curve, double s_mm, double theta) const;
  double amplitude() const { return amplitude_; }
  const CurveFrames& frames(int curve) const { return frames_[static_cast<size_t>(curve)]; }

 private:
  struct Harmonic {
    int m;
    double inv_lambda, phase, weight;
  };
  double sum(int curve, double s_mm, double theta, double angular_weight) const;
  double amplitude_;
  std::vector<CurveFrames> frames_;
  std::vector<std::vector<double>> u_;  // arc length in local radii at each point
  std::vector<std::vector<Harmonic>> harmonics_;
};

/// Multiplies the radius of a curve by 1 + a cos^2(pi/2 (s - s_b) / L) within L of each of
/// `count` bulge centres s_b: a = amplitude * U(0.6, 1), L = U(0.5, 1) * r(s_b) (so a bulge
/// is 1-2 radii long), s_b at least L + r from both ends (a short curve gets fewer). With
/// `allowed`, a bulge is dropped when allowed(point index, widened radius) fails anywhere
/// along it (the draws stay the same).
void add_bulges(PhantomCurve& curve, int count, double amplitude, PhantomRng& rng,
                const std::function<bool(size_t index, double radius_mm)>& allowed = {});

/// A blind pocket: a ball unioned with the lumen.
struct Pocket {
  Vec3 centre_mm;
  double radius_mm = 0;
  int curve = 0;
  double s_mm = 0;
};

/// Places up to `per_curve` pockets on every curve: at arc length s (at least 2 local radii
/// from both ends) and angle theta (uniform), depth D = depth_radii * r(s): the ball's
/// radius rho = U(0.6, 1) D, its centre at r(s) (1 + noise) + D - rho from the axis, so it
/// reaches D beyond the wall and its mouth is 0.9-2 D wide. A candidate is kept only if its
/// ball plus clearance_mm stays clear of every other tube of clearance_curves (the same
/// curves, with the widest radii: radius x (1 + noise amplitude)) and of its own curve
/// farther than 3 (r + D) along it, and `allowed(centre, rho)`; 20 tries per pocket, then
/// it is skipped. Deterministic.
std::vector<Pocket> place_pockets(const std::vector<PhantomCurve>& curves, const std::vector<PhantomCurve>& clearance_curves,
                                  int per_curve, double depth_radii, const WallNoise* noise, double clearance_mm,
                                  PhantomRng& rng,
                                  const std::function<bool(const Vec3& centre_mm, double radius_mm)>& allowed);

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
