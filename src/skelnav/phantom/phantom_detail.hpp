#pragma once
// Internals shared by the phantom generators (not part of the public API).
//
// Sections: deterministic random numbers · curves (Catmull-Rom, arc-length resampling,
// helical wiggle, curvature) · self-clearance check · grid of a scaled phantom · wall
// variants · painting the voxels (HU + mask with noise, slice by slice). The tubes are drawn
// by tube_raster.hpp.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <random>
#include <vector>

#include "skelnav/core/geometry.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/phantom/tube_raster.hpp"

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

// --- painting --------------------------------------------------------------------------
/// 65536 samples of a unit Gaussian (Box-Muller on a fixed stream, made once); voxel v of a
/// phantom with seed s gets table[hash(v, s) >> 48].
const std::vector<float>& gaussian_table();
inline uint64_t voxel_hash(uint64_t index, uint32_t seed) {  // splitmix64 finaliser
  uint64_t z = index * 0x9E3779B97F4A7C15ull + (uint64_t{seed} << 32 | seed) + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// What paints a phantom's voxels, slice by slice, so any slab comes out as the whole volume
/// has it: the signed distance to the lumen's surface (+inf, lowered by the tubes, then the
/// balls, then changed by `cut`), then HU = hu(i, j, k, sd) + noise_hu x the voxel's noise (the
/// Gaussian table at voxel_hash(linear index, noise_seed)), and lumen = sd < 0. hu and cut must
/// be pure (called from several threads).
/// hu takes a row at a time, (j, k, nx, values): each value, a signed distance, becomes the HU
/// of its voxel (i, j, k); hu_by_voxel makes one from a function of one voxel (a call a row,
/// not a voxel: the voxel's function inlines in the row's loop).
using HuRow = std::function<void(int64_t j, int64_t k, int64_t nx, float* sd_to_hu)>;
template <class VoxelHu>
HuRow hu_by_voxel(VoxelHu hu) {
  return [hu = std::move(hu)](int64_t j, int64_t k, int64_t nx, float* values) {
    for (int64_t i = 0; i < nx; ++i) values[i] = hu(i, j, k, values[i]);
  };
}

struct PhantomPainter {
  Geometry grid;
  std::shared_ptr<const TubeRaster> tubes;
  std::shared_ptr<const BallRaster> balls;              // or none
  std::function<void(int64_t k, float* slice_sd)> cut;  // or none
  HuRow hu;
  double noise_hu = 0;
  uint32_t noise_seed = 0;
  /// Slices [k0, k0 + slices) into ct_hu and lumen (each slices x ny x nx, x fastest; either may
  /// be null), threaded over the slices.
  void paint(int64_t k0, int64_t slices, float* ct_hu, uint8_t* lumen, const RunContext& ctx) const;
};

/// A layout of `kind` whose voxels the painter paints (the painter shared by its copies).
PhantomLayout painted_layout(const std::string& kind, uint32_t seed, double scale, PhantomTruth truth,
                             PhantomPainter painter);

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
