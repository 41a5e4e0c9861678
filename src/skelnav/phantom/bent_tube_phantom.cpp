// The bent-tube phantom: one tube whose axis is a chain of circular arcs joined by
// straight runs, for measuring how well a centerline keeps to the axis through bends,
// radius changes, haustral folds and thick slices. See phantom.hpp for the contract.
//
// Sections: the axis (arcs and runs) · the radius along it · bent_tube_phantom_layout.

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "skelnav/core/error.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/phantom/phantom_detail.hpp"

namespace skelnav {
namespace {

using detail::PhantomRng;

// Rotates v about the unit axis n by angle (Rodrigues).
Vec3 rotate(const Vec3& v, const Vec3& n, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return v * c + cross(n, v) * s + n * (dot(n, v) * (1 - c));
}

Vec3 any_perpendicular(const Vec3& d) {
  const Vec3 a = std::abs(d.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return normalized(cross(d, a));
}

// --- the axis ---------------------------------------------------------------------------
// Starts at the origin heading along an oblique direction (so no part runs along a grid
// axis by construction); each bend turns by turn_deg about an axis perpendicular to the
// heading, alternating in sign (so the tube advances and never comes back on itself) and
// tilted by a seeded angle (so the bends leave their plane). Radius of each bend =
// bend_ratio x the tube's radius there, so the ratio holds however the radius changes.
PhantomCurve draw_axis(const BentTubePhantomOptions& o, PhantomRng& rng, double step_mm,
                       const std::function<double(double)>& base_radius) {
  PhantomCurve c;
  Vec3 p{0, 0, 0};
  Vec3 d = normalized(Vec3{0.31, 0.22, 1.0});
  Vec3 n = any_perpendicular(d);
  double s = 0;
  const auto advance = [&](double length_mm, double curvature_per_mm) {
    const int steps = std::max(1, static_cast<int>(std::ceil(length_mm / step_mm)));
    const double ds = length_mm / steps;
    for (int i = 0; i < steps; ++i) {
      // Midpoint rule: the chord of an arc step points along the half-turned heading.
      const Vec3 half = rotate(d, n, 0.5 * ds * curvature_per_mm);
      p += half * ds;
      d = normalized(rotate(d, n, ds * curvature_per_mm));
      s += ds;
      c.points_mm.push_back(p);
      c.radius_mm.push_back(base_radius(s));
    }
  };
  c.points_mm.push_back(p);
  c.radius_mm.push_back(base_radius(0));
  const double turn = o.turn_deg * std::numbers::pi / 180;
  for (int bend = 0; bend < o.bends; ++bend) {
    advance(o.run_radii * base_radius(s), 0);
    // The bend's axis: perpendicular to the heading, flipped every bend and tilted.
    n = normalized(rotate(n, d, std::numbers::pi + rng.uniform(-0.6, 0.6)));
    n = normalized(n - d * dot(n, d));
    // The radius changes along the bend; its length follows the radius at its start.
    const double bend_radius = o.bend_ratio * base_radius(s);
    advance(turn * bend_radius, 1 / bend_radius);
  }
  advance(o.run_radii * base_radius(s), 0);
  return c;
}

}  // namespace

PhantomLayout bent_tube_phantom_layout(const BentTubePhantomOptions& o, const RunContext&) {
  if (!(o.radius_mm >= 1 && o.radius_mm <= 40) || !(o.radius_ratio >= 0.2 && o.radius_ratio <= 5) ||
      !(o.bend_ratio >= 1.2 && o.bend_ratio <= 20) || !(o.turn_deg >= 0 && o.turn_deg <= 170) ||
      !(o.bends >= 0 && o.bends <= 20) || !(o.run_radii >= 0.5) || !(o.fold_depth >= 0 && o.fold_depth < 0.8) ||
      !(o.fold_period_radii >= 1) || !(o.spacing_mm.x > 0 && o.spacing_mm.y > 0 && o.spacing_mm.z > 0) ||
      !(o.noise_hu >= 0)) {
    throw InputError(
        "bent tube phantom options out of range: need 1 <= radius_mm <= 40, 0.2 <= radius_ratio <= 5, "
        "1.2 <= bend_ratio <= 20, 0 <= turn_deg <= 170, 0 <= bends <= 20, run_radii >= 0.5, 0 <= fold_depth < 0.8, "
        "fold_period_radii >= 1, positive spacing, noise_hu >= 0");
  }
  const double step = std::min(0.1, 0.25 * std::min({o.spacing_mm.x, o.spacing_mm.y, o.spacing_mm.z}));
  PhantomRng rng(uint64_t{o.seed} * 0x100000001B3ull + 0xB3E7ull);

  // --- the radius along the axis: a smooth change by radius_ratio over the first pass,
  // estimated from the bends and runs at the start radius (the length is known only
  // after drawing; a second pass uses the real length) -----------------------------------
  double length_mm = (o.bends + 1) * o.run_radii * o.radius_mm +
                     o.bends * o.turn_deg * std::numbers::pi / 180 * o.bend_ratio * o.radius_mm;
  PhantomCurve axis;
  for (int pass = 0; pass < 3; ++pass) {
    const double total = length_mm;
    const auto base = [&](double s) {
      const double t = std::clamp(s / total, 0.0, 1.0);
      return o.radius_mm * std::pow(o.radius_ratio, 0.5 - 0.5 * std::cos(std::numbers::pi * t));
    };
    PhantomRng pass_rng = rng;
    axis = draw_axis(o, pass_rng, step, base);
    length_mm = axis.length_mm();
  }
  // Haustral folds: narrow constrictions every fold_period_radii local radii, none in the
  // first and last run (the ends stay round).
  if (o.fold_depth > 0) {
    const std::vector<double> s = detail::arc_lengths(axis);
    const double margin = o.run_radii * o.radius_mm;
    double phase = 0;  // in periods, integrated so the period can follow the radius
    for (size_t i = 0; i < s.size(); ++i) {
      const double r = axis.radius_mm[i];
      if (i > 0) phase += (s[i] - s[i - 1]) / (o.fold_period_radii * r);
      if (s[i] < margin || s[i] > s.back() - margin) continue;
      const double c = std::max(0.0, std::cos(2 * std::numbers::pi * phase));
      axis.radius_mm[i] = r * (1 - o.fold_depth * std::pow(c, 8));
    }
  }

  // --- the grid: the axis's box plus the largest radius and a margin; a flat end cuts the
  // tube at the grid's face instead (the axis leaves through it) ---------------------------
  double r_max = 0;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (size_t i = 0; i < axis.points_mm.size(); ++i) {
    const Vec3& q = axis.points_mm[i];
    r_max = std::max(r_max, axis.radius_mm[i]);
    lo = {std::min(lo.x, q.x), std::min(lo.y, q.y), std::min(lo.z, q.z)};
    hi = {std::max(hi.x, q.x), std::max(hi.y, q.y), std::max(hi.z, q.z)};
  }
  const double margin = r_max + 3 * std::max({o.spacing_mm.x, o.spacing_mm.y, o.spacing_mm.z});
  Geometry g;
  g.spacing_mm = o.spacing_mm;
  for (int a = 0; a < 3; ++a) {
    const double sp = a == 0 ? o.spacing_mm.x : a == 1 ? o.spacing_mm.y : o.spacing_mm.z;
    const double l = (a == 0 ? lo.x : a == 1 ? lo.y : lo.z) - margin;
    const double h = (a == 0 ? hi.x : a == 1 ? hi.y : hi.z) + margin;
    g.dims[a] = static_cast<int64_t>(std::ceil((h - l) / sp)) + 1;
    (a == 0 ? g.origin_mm.x : a == 1 ? g.origin_mm.y : g.origin_mm.z) = l;
  }

  const float h = detail::partial_volume_half_width_mm(g);
  detail::PhantomPainter painter;
  painter.grid = g;
  painter.tubes = std::make_shared<const detail::TubeRaster>(std::vector<PhantomCurve>{axis}, 2.0 * h, g);
  if (o.flat_ends) {
    // Cut both ends flat: the half-spaces beyond the end points, across the axis there, near
    // the ends only (elsewhere the tube may pass through those half-spaces).
    const Vec3 a0 = axis.points_mm.front(), a1 = axis.points_mm.back();
    const double near0 = 1.5 * axis.radius_mm.front() + margin, near1 = 1.5 * axis.radius_mm.back() + margin;
    const Vec3 t0 = normalized(axis.points_mm[0] - axis.points_mm[10]);
    const Vec3 t1 = normalized(axis.points_mm.back() - axis.points_mm[axis.points_mm.size() - 11]);
    painter.cut = [g, a0, a1, near0, near1, t0, t1](int64_t k, float* slice_sd) {
      for (int64_t j = 0; j < g.dims[1]; ++j)
        for (int64_t i = 0; i < g.dims[0]; ++i) {
          const Vec3 q = g.index_to_mm({double(i), double(j), double(k)});
          double beyond = -1;
          if (distance(q, a0) < near0) beyond = std::max(beyond, dot(q - a0, t0));
          if (distance(q, a1) < near1) beyond = std::max(beyond, dot(q - a1, t1));
          if (beyond <= 0) continue;
          float& v = slice_sd[i + g.dims[0] * j];
          v = std::max(v, static_cast<float>(beyond));
        }
    };
  }
  PhantomTruth truth;
  truth.curves.push_back(std::move(axis));
  detail::fill_truth_ends(truth);
  constexpr float kAir = -1000.f, kWall = 40.f;
  painter.hu = detail::hu_by_voxel([h](int64_t, int64_t, int64_t, float sd) {
    return std::isinf(sd) ? kWall : kAir + (kWall - kAir) * detail::smooth_step(sd, h);
  });
  painter.noise_hu = o.noise_hu;
  painter.noise_seed = o.seed;
  return detail::painted_layout("bent-tube", o.seed, 1.0, std::move(truth), std::move(painter));
}

Phantom make_bent_tube_phantom(const BentTubePhantomOptions& o, const RunContext& ctx) {
  return paint_phantom(bent_tube_phantom_layout(o, ctx), ctx);
}

}  // namespace skelnav
