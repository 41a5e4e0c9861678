// The colon phantom: a tortuous closed tube laid out like a human colon (rectum,
// sigmoid loop, descending colon on the patient's left, a sagging transverse colon in
// front, ascending colon on the right, cecum), in LPS: +x = patient's left,
// +y = posterior, +z = superior. See phantom.hpp for the contract.
//
// Sections: template · layout checks · drawing the axis (seeded, retried until the
// checks pass) · HU model · colon_phantom_layout.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/phantom/phantom_detail.hpp"

namespace skelnav {

namespace {

using detail::PhantomRng;
using detail::TubeKnot;

// --- template: the axis at every scale (mm) with the base radius (mm) ----------------
constexpr double kTemplate[][4] = {
    {0, 35, -150, 16},    {0, 40, -115, 22},    {-5, 35, -80, 18},                        // rectum
    {-25, 25, -55, 14},   {-55, -5, -50, 13},   {-65, -45, -65, 13},  {-40, -82, -95, 13},  // sigmoid
    {10, -88, -125, 13},  {55, -65, -125, 13},  {75, -25, -95, 13},   {88, 5, -60, 14},     //
    {100, 25, -20, 15},   {100, 35, 30, 16},    {100, 30, 85, 17},                          // descending
    {95, 10, 120, 18},    {88, -25, 132, 19},                                               // splenic flexure
    {70, -58, 112, 20},   {50, -70, 20, 20},    {0, -75, -32, 20},    {-50, -70, 15, 20},   // transverse
    {-70, -58, 100, 20},                                                                    //
    {-86, -30, 126, 19},  {-95, 2, 128, 19},    {-100, 28, 104, 20},                         // hepatic flexure
    {-100, 32, 60, 22},   {-100, 25, 10, 23},   {-102, 10, -40, 25},  {-100, 5, -75, 26},   // ascending, cecum
};
constexpr Index3 kDims1{512, 512, 361};
constexpr Vec3 kSpacing1{0.7, 0.7, 1.0};
constexpr double kRectumMm = 130;  // no haustral folds in the first 130 mm (rectum)

// Body outline (elliptic cylinder) and spine, shared by the layout check and the HU model.
constexpr double kBodyA = 176, kBodyB = 148, kSkin = 12;  // mm
constexpr double kSpineY = 110, kSpineR = 18;            // mm

// --- layout checks -----------------------------------------------------------------------
// How far a tube of outer radius e around p leaves the safe interior (> 0: bad): inside
// the body's fat (not in the skin), clear of the spine, two slices from the top/bottom.
double layout_violation(const Vec3& p, double e, const Geometry& g) {
  const double ax = kBodyA - kSkin - 2, by = kBodyB - kSkin - 2;
  const double qx = (std::abs(p.x) + e) / ax, qy = (std::abs(p.y) + e) / by;
  double bad = (qx * qx + qy * qy - 1) * 100;
  bad = std::max(bad, (kSpineR + e + 2) - std::hypot(p.x, p.y - kSpineY));
  // 8 mm inside the physical extent (the same at every scale, so the anatomy is too).
  const double zlo = g.origin_mm.z - 0.5 * g.spacing_mm.z + 8;
  const double zhi = g.origin_mm.z + (static_cast<double>(g.dims[2]) - 0.5) * g.spacing_mm.z - 8;
  bad = std::max(bad, std::max(zlo - (p.z - e), (p.z + e) - zhi));
  return bad;
}

// --- drawing the axis --------------------------------------------------------------------
struct Attempt {
  PhantomCurve curve;
  std::vector<detail::Pocket> pockets;
  std::string failure;  // empty: passed every check
};

// rng draws the layout; variant_rng the bulges and pockets (so the defaults draw what they
// drew before the variants existed).
Attempt draw_colon(const ColonPhantomOptions& o, const Geometry& g, PhantomRng& rng, PhantomRng& variant_rng,
                   double step) {
  std::vector<TubeKnot> knots;
  for (const auto& t : kTemplate) {
    const Vec3 jitter = rng.uniform_vec(6.0);
    const double rf = rng.uniform(0.9, 1.1) * o.radius_factor;
    knots.push_back({Vec3{t[0], t[1], t[2]} + jitter, t[3] * rf});
  }
  knots.front().p_mm = Vec3{kTemplate[0][0], kTemplate[0][1], kTemplate[0][2]};  // the rectum's end stays put
  const PhantomCurve base = detail::spline_curve(knots, step);
  const double amplitude = rng.uniform(5.0, 9.0), wavelength = rng.uniform(120.0, 150.0);
  const double phase = rng.uniform(0.0, 2 * std::numbers::pi);
  const double total = base.length_mm();
  // The wiggle fades in/out over the first/last 40 mm so the ends stay where they are.
  const auto amp = [&](double s) { return amplitude * std::clamp(std::min(s, total - s) / 40.0, 0.0, 1.0); };
  Attempt a;
  a.curve = detail::relax_bends(detail::add_helical_wiggle(base, amp, wavelength, phase, step), o.wall_mm, 1.3, step);
  // Haustral folds: narrow periodic constrictions of the radius after the rectum.
  const double period = o.fold_period_mm * rng.uniform(0.85, 1.15);
  const double fold_phase = rng.uniform(0.0, period);
  const std::vector<double> s = detail::arc_lengths(a.curve);
  std::vector<double> base_radius = a.curve.radius_mm;
  for (size_t i = 0; i < s.size(); ++i) {
    const double ramp = std::clamp((s[i] - kRectumMm) / 30.0, 0.0, 1.0);
    const double c = std::max(0.0, std::cos(2 * std::numbers::pi * (s[i] - fold_phase) / period));
    a.curve.radius_mm[i] = base_radius[i] * (1 - o.fold_depth * ramp * c * c * c * c);
  }
  // Checks on the unfolded radius (folds only shrink the tube).
  PhantomCurve unfolded = a.curve;
  unfolded.radius_mm = base_radius;
  if (o.bulges > 0) {  // bulges widen the unfolded tube; the folded one by the same factor
    // A bulge that would leave the body or fold the inner side of a bend (the test of
    // min_bend_ratio below, per point) is dropped: the big ascending colon leaves little room.
    const size_t n = s.size(), w = std::max<size_t>(1, static_cast<size_t>(std::round(6.0 / (s.back() / (n - 1)))));
    std::vector<double> bend_radius(n, std::numeric_limits<double>::infinity());
    for (size_t i = w; i + w < n; ++i) {
      const Vec3 u = unfolded.points_mm[i] - unfolded.points_mm[i - w], v = unfolded.points_mm[i + w] - unfolded.points_mm[i];
      const double angle = std::acos(std::clamp(dot(normalized(u), normalized(v)), -1.0, 1.0));
      if (angle > 1e-9) bend_radius[i] = 0.5 * (norm(u) + norm(v)) / angle;
    }
    detail::add_bulges(unfolded, o.bulges, o.bulge_amplitude, variant_rng, [&](size_t i, double r) {
      const size_t lo = i >= w ? i - w : 0, hi = std::min(n - 1, i + w);
      for (size_t q = lo; q <= hi; ++q)
        if (bend_radius[q] < 1.2 * (r + o.wall_mm)) return false;
      return layout_violation(unfolded.points_mm[i], r + o.wall_mm, g) <= 0;
    });
    for (size_t i = 0; i < s.size(); ++i) {
      const double factor = unfolded.radius_mm[i] / base_radius[i];
      a.curve.radius_mm[i] *= factor;
      base_radius[i] = unfolded.radius_mm[i];
    }
  }
  const double length = a.curve.length_mm();
  if (length < 1350 || length > 2100) {
    a.failure = "length " + std::to_string(length) + " mm";
    return a;
  }
  for (size_t i = 0; i < s.size(); i += 8) {
    if (layout_violation(a.curve.points_mm[i], base_radius[i] + o.wall_mm, g) > 0) {
      const Vec3& q = a.curve.points_mm[i];
      a.failure = "leaves the body at s=" + std::to_string(s[i]) + " p=(" + std::to_string(q.x) + "," +
                  std::to_string(q.y) + "," + std::to_string(q.z) + ") r=" + std::to_string(base_radius[i]);
      return a;
    }
  }
  if (detail::min_bend_ratio(unfolded, 6.0, o.wall_mm) < 1.15) {
    a.failure = "bend too tight";
    return a;
  }
  if (detail::clearance_deficit_mm({unfolded}, o.wall_mm, 4.0, 2.0) > 0) {
    a.failure = "touches itself";
    return a;
  }
  a.pockets = detail::place_pockets({a.curve}, {unfolded}, o.pockets, o.pocket_depth, nullptr, 2 * o.wall_mm + 4,
                                    variant_rng, [&](const Vec3& c, double rho) {
                                      return layout_violation(c, rho + o.wall_mm, g) <= 0;
                                    });
  return a;
}

}  // namespace

PhantomLayout colon_phantom_layout(const ColonPhantomOptions& o, const RunContext& ctx) {
  const Geometry g = detail::scaled_grid(kDims1, kSpacing1, o.scale);
  if (!(o.wall_mm > 0 && o.wall_mm <= 10) || !(o.fold_depth >= 0 && o.fold_depth < 0.8) ||
      !(o.fold_period_mm >= 10) || !(o.radius_factor >= 0.5 && o.radius_factor <= 1.2) || !(o.noise_hu >= 0)) {
    throw InputError(
        "colon phantom options out of range: need 0 < wall_mm <= 10, 0 <= fold_depth < 0.8, fold_period_mm >= 10, "
        "0.5 <= radius_factor <= 1.2, noise_hu >= 0");
  }
  if (o.pockets < 0 || o.pockets > 60 || !(o.pocket_depth > 0 && o.pocket_depth <= 1) || o.bulges < 0 ||
      o.bulges > 60 || !(o.bulge_amplitude > 0 && o.bulge_amplitude <= 0.6)) {
    throw InputError(
        "colon phantom variants out of range: need 0 <= pockets <= 60, 0 < pocket_depth <= 1, 0 <= bulges <= 60, "
        "0 < bulge_amplitude <= 0.6");
  }
  const double step = std::min(0.25, 0.5 * g.min_spacing_mm());
  Attempt a;
  std::string failures;
  for (uint32_t attempt = 0; attempt < 64; ++attempt) {
    PhantomRng rng(uint64_t{o.seed} * 0x100000001B3ull + attempt * 0x9E3779B97F4A7C15ull + 0xC0100ull);
    PhantomRng variant_rng(uint64_t{o.seed} * 0x100000001B3ull + attempt * 0x9E3779B97F4A7C15ull + 0xB0B5ull);
    a = draw_colon(o, g, rng, variant_rng, step);
    if (a.failure.empty()) break;
    failures = a.failure;
    if (std::getenv("SKELNAV_PHANTOM_DEBUG")) std::fprintf(stderr, "colon attempt %u: %s\n", attempt, failures.c_str());
  }
  if (!a.failure.empty()) {
    throw InputError("could not lay out a colon for seed " + std::to_string(o.seed) + " (last attempt: " + failures +
                     "); try another seed or a smaller radius_factor");
  }
  if (ctx.progress) ctx.report("phantom axis", 1.0);

  PhantomTruth truth;
  truth.curves.push_back(std::move(a.curve));
  detail::fill_truth_ends(truth);
  for (const detail::Pocket& pocket : a.pockets) {
    truth.pockets_mm.push_back(pocket.centre_mm);
    truth.pocket_radius_mm.push_back(pocket.radius_mm);
  }

  const float h = detail::partial_volume_half_width_mm(g);
  const float wall = static_cast<float>(o.wall_mm);
  detail::PhantomPainter painter;
  painter.grid = g;
  painter.tubes = std::make_shared<const detail::TubeRaster>(truth.curves, o.wall_mm + 2.0 * h, g);
  painter.balls = std::make_shared<const detail::BallRaster>(truth.pockets_mm, truth.pocket_radius_mm,
                                                             o.wall_mm + 2.0 * h, g);

  // --- HU model: background per (i, j), the same on every slice ---------------------------
  const int64_t nx = g.dims[0], ny = g.dims[1];
  std::vector<float> background(static_cast<size_t>(nx * ny));
  for (int64_t j = 0; j < ny; ++j) {
    for (int64_t i = 0; i < nx; ++i) {
      const Vec3 p = g.index_to_mm({static_cast<double>(i), static_cast<double>(j), 0});
      const double rho = std::hypot(p.x / kBodyA, p.y / kBodyB);
      const double spine = std::hypot(p.x, p.y - kSpineY);
      float v = -1000.f;                                       // air outside the body
      if (rho <= 1) v = rho > 1 - kSkin / kBodyB ? 40.f : -100.f;  // muscle and skin ring; fat
      if (spine < kSpineR) v = spine > kSpineR - 2.5 ? 900.f : 450.f;  // cortical / cancellous bone
      background[static_cast<size_t>(i + nx * j)] = v;
    }
  }
  constexpr float kAir = -1000.f, kWall = 40.f;
  auto voxel_hu = [background = std::move(background), nx, wall, h](int64_t i, int64_t j, int64_t, float sd) {
    const float bg = background[static_cast<size_t>(i + nx * j)];
    if (!(sd < wall + h)) return bg;
    float v = kAir + (kWall - kAir) * detail::smooth_step(sd, h);
    return v + (bg - v) * detail::smooth_step(sd - wall, h);
  };
  painter.hu = detail::hu_by_voxel(std::move(voxel_hu));
  painter.noise_hu = o.noise_hu;
  painter.noise_seed = o.seed;
  return detail::painted_layout("colon", o.seed, o.scale, std::move(truth), std::move(painter));
}

Phantom make_colon_phantom(const ColonPhantomOptions& o, const RunContext& ctx) {
  return paint_phantom(colon_phantom_layout(o, ctx), ctx);
}

}  // namespace skelnav
