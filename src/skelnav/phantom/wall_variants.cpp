// Wall variants of the phantoms (issue 25): a smooth random radial wall noise, local
// bulges of the radius, and blind side pockets. See phantom_detail.hpp for the contracts.
//
// Sections: frames · wall noise · bulges · pockets.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "skelnav/phantom/phantom_detail.hpp"

namespace skelnav::detail {

// --- frames ------------------------------------------------------------------------------
size_t CurveFrames::index_at(double s) const {
  const auto it = std::lower_bound(s_mm.begin(), s_mm.end(), s);
  if (it == s_mm.begin()) return 0;
  if (it == s_mm.end()) return s_mm.size() - 1;
  const auto i = static_cast<size_t>(it - s_mm.begin());
  return s - s_mm[i - 1] < s_mm[i] - s ? i - 1 : i;
}

CurveFrames parallel_transport_frames(const PhantomCurve& curve) {
  const size_t n = curve.points_mm.size();
  CurveFrames f;
  f.s_mm = arc_lengths(curve);
  f.tangent.resize(n), f.n1.resize(n), f.n2.resize(n);
  if (n < 2) return f;
  const auto tangent = [&](size_t i) {
    const size_t a = i == 0 ? 0 : i - 1, b = std::min(n - 1, i + 1);
    return normalized(curve.points_mm[b] - curve.points_mm[a]);
  };
  Vec3 t = tangent(0);
  Vec3 normal = normalized(cross(t, std::abs(t.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0}));
  for (size_t i = 0; i < n; ++i) {
    t = tangent(i);
    normal = normalized(normal - t * dot(normal, t));  // parallel transport
    f.tangent[i] = t;
    f.n1[i] = normal;
    f.n2[i] = cross(t, normal);
  }
  return f;
}

// --- wall noise ----------------------------------------------------------------------------
WallNoise::WallNoise(const std::vector<PhantomCurve>& curves, double amplitude, uint64_t seed) : amplitude_(amplitude) {
  PhantomRng rng(seed);
  for (const PhantomCurve& c : curves) {
    frames_.push_back(parallel_transport_frames(c));
    const std::vector<double>& s = frames_.back().s_mm;
    std::vector<double> u(s.size(), 0.0);
    for (size_t i = 1; i < s.size(); ++i)
      u[i] = u[i - 1] + (s[i] - s[i - 1]) / std::max(1e-3, 0.5 * (c.radius_mm[i - 1] + c.radius_mm[i]));
    u_.push_back(std::move(u));
    std::vector<Harmonic> h(6);
    double total = 0;
    for (Harmonic& k : h) {
      k.m = std::min(3, static_cast<int>(rng.uniform(0, 4)));
      k.inv_lambda = 1 / rng.uniform(1, 3);
      k.phase = rng.uniform(0, 2 * std::numbers::pi);
      k.weight = rng.uniform(0.5, 1);
      total += k.weight;
    }
    for (Harmonic& k : h) k.weight /= total;  // sum of |terms| <= 1
    harmonics_.push_back(std::move(h));
  }
}

double WallNoise::sum(int curve, double s_mm, double theta, double angular_weight) const {
  const CurveFrames& f = frames_[static_cast<size_t>(curve)];
  const std::vector<double>& u = u_[static_cast<size_t>(curve)];
  if (u.empty()) return 0;
  // u at s, linear between the points.
  double us;
  const auto it = std::lower_bound(f.s_mm.begin(), f.s_mm.end(), s_mm);
  if (it == f.s_mm.begin()) us = u.front();
  else if (it == f.s_mm.end()) us = u.back();
  else {
    const auto i = static_cast<size_t>(it - f.s_mm.begin());
    const double len = f.s_mm[i] - f.s_mm[i - 1];
    const double w = len > 0 ? (s_mm - f.s_mm[i - 1]) / len : 0;
    us = u[i - 1] * (1 - w) + u[i] * w;
  }
  double v = 0;
  for (const Harmonic& k : harmonics_[static_cast<size_t>(curve)]) {
    const double term = k.weight * std::cos(k.m * theta + 2 * std::numbers::pi * us * k.inv_lambda + k.phase);
    v += k.m == 0 ? term : term * angular_weight;
  }
  return amplitude_ * v;
}

double WallNoise::operator()(int curve, double s_mm, const Vec3& offset_mm) const {
  const CurveFrames& f = frames_[static_cast<size_t>(curve)];
  if (f.s_mm.empty()) return 0;
  const size_t i = f.index_at(s_mm);
  const double len = norm(offset_mm);
  if (len <= 0) return sum(curve, s_mm, 0, 0);
  const Vec3 perp = offset_mm - f.tangent[i] * dot(offset_mm, f.tangent[i]);
  const double theta = std::atan2(dot(perp, f.n2[i]), dot(perp, f.n1[i]));
  return sum(curve, s_mm, theta, std::min(1.0, norm(perp) / len));
}

double WallNoise::at_angle(int curve, double s_mm, double theta) const { return sum(curve, s_mm, theta, 1); }

// --- bulges --------------------------------------------------------------------------------
void add_bulges(PhantomCurve& curve, int count, double amplitude, PhantomRng& rng,
                const std::function<bool(size_t, double)>& allowed) {
  if (count <= 0 || curve.points_mm.size() < 2) return;
  const std::vector<double> s = arc_lengths(curve);
  const std::vector<double> base = curve.radius_mm;
  const double total = s.back();
  std::vector<double> factor(s.size(), 1.0);
  for (int b = 0; b < count; ++b) {
    const double a = amplitude * rng.uniform(0.6, 1);
    const double fraction = rng.uniform(0, 1);
    const double half = rng.uniform(0.5, 1);
    // The centre's radius sets the length; the centre is drawn over the span that keeps
    // the widest bulge one radius off both ends.
    const double r_max = *std::max_element(base.begin(), base.end());
    const double margin = half * r_max + r_max;
    if (total <= 2 * margin) continue;
    const double sb = margin + fraction * (total - 2 * margin);
    const size_t ib = static_cast<size_t>(std::lower_bound(s.begin(), s.end(), sb) - s.begin());
    const double length = half * base[std::min(ib, base.size() - 1)];
    std::vector<double> next = factor;
    bool ok = true;
    for (size_t i = 0; i < s.size() && ok; ++i) {
      const double x = (s[i] - sb) / length;
      if (std::abs(x) >= 1) continue;
      const double c = std::cos(0.5 * std::numbers::pi * x);
      next[i] += a * c * c;
      ok = !allowed || allowed(i, base[i] * next[i]);
    }
    if (ok) factor = std::move(next);
  }
  for (size_t i = 0; i < s.size(); ++i) curve.radius_mm[i] = base[i] * factor[i];
}

// --- pockets -------------------------------------------------------------------------------
std::vector<Pocket> place_pockets(const std::vector<PhantomCurve>& curves, const std::vector<PhantomCurve>& clearance_curves,
                                  int per_curve, double depth_radii, const WallNoise* noise, double clearance_mm,
                                  PhantomRng& rng,
                                  const std::function<bool(const Vec3&, double)>& allowed) {
  std::vector<Pocket> pockets;
  if (per_curve <= 0) return pockets;
  const double inflate = 1 + (noise ? noise->amplitude() : 0.0);
  std::vector<std::vector<double>> arcs;
  for (const PhantomCurve& c : clearance_curves) arcs.push_back(arc_lengths(c));
  for (size_t c = 0; c < curves.size(); ++c) {
    const PhantomCurve& curve = curves[c];
    if (curve.points_mm.size() < 2) continue;
    const CurveFrames frames = noise ? noise->frames(static_cast<int>(c)) : parallel_transport_frames(curve);
    const double total = frames.s_mm.back();
    for (int p = 0; p < per_curve; ++p) {
      for (int attempt = 0; attempt < 20; ++attempt) {
        const double fraction = rng.uniform(0, 1), theta = rng.uniform(0, 2 * std::numbers::pi);
        const double shrink = rng.uniform(0.6, 1);
        const double s = fraction * total;
        const size_t i = frames.index_at(s);
        const double r = curve.radius_mm[i];
        if (s < 2 * std::max(r, curve.radius_mm.front()) || total - s < 2 * std::max(r, curve.radius_mm.back())) continue;
        const double depth = depth_radii * r, rho = shrink * depth;
        const double wall = r * (1 + (noise ? noise->at_angle(static_cast<int>(c), s, theta) : 0.0));
        const Vec3 dir = frames.n1[i] * std::cos(theta) + frames.n2[i] * std::sin(theta);
        const Vec3 centre = curve.points_mm[i] + dir * (wall + depth - rho);
        bool clear = allowed(centre, rho);
        for (size_t o = 0; clear && o < clearance_curves.size(); ++o) {
          const PhantomCurve& other = clearance_curves[o];
          for (size_t q = 0; q < other.points_mm.size(); q += 2) {
            if (o == c && std::abs(arcs[o][q] - s) <= 3 * (r + depth)) continue;
            if (distance(centre, other.points_mm[q]) < other.radius_mm[q] * inflate + rho + clearance_mm) {
              clear = false;
              break;
            }
          }
        }
        if (!clear) continue;
        pockets.push_back({centre, rho, static_cast<int>(c), s});
        break;
      }
    }
  }
  return pockets;
}

}  // namespace skelnav::detail
