// Internals of the phantom generators: curves, clearance, grid, painting (the tubes:
// tube_raster.cpp).
// Sections: curves · clearance · grid · painting.

#include "skelnav/phantom/phantom_detail.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/core/parallel.hpp"

namespace skelnav::detail {

// --- curves --------------------------------------------------------------------

namespace {

struct Knot4 {
  Vec3 p;
  double r;
};

Knot4 lerp4(const Knot4& a, const Knot4& b, double ta, double tb, double t) {
  const double w = (t - ta) / (tb - ta);
  return {a.p * (1 - w) + b.p * w, a.r * (1 - w) + b.r * w};
}

// Barry-Goldman pyramid for the centripetal Catmull-Rom span p1..p2.
Knot4 catmull_rom(const Knot4& p0, const Knot4& p1, const Knot4& p2, const Knot4& p3, double u) {
  const double t0 = 0;
  const double t1 = t0 + std::sqrt(std::max(distance(p0.p, p1.p), 1e-6));
  const double t2 = t1 + std::sqrt(std::max(distance(p1.p, p2.p), 1e-6));
  const double t3 = t2 + std::sqrt(std::max(distance(p2.p, p3.p), 1e-6));
  const double t = t1 + (t2 - t1) * u;
  const Knot4 a1 = lerp4(p0, p1, t0, t1, t);
  const Knot4 a2 = lerp4(p1, p2, t1, t2, t);
  const Knot4 a3 = lerp4(p2, p3, t2, t3, t);
  const Knot4 b1 = lerp4(a1, a2, t0, t2, t);
  const Knot4 b2 = lerp4(a2, a3, t1, t3, t);
  return lerp4(b1, b2, t1, t2, t);
}

}  // namespace

std::vector<double> arc_lengths(const PhantomCurve& curve) {
  std::vector<double> s(curve.points_mm.size(), 0.0);
  for (size_t i = 1; i < s.size(); ++i) s[i] = s[i - 1] + distance(curve.points_mm[i - 1], curve.points_mm[i]);
  return s;
}

PhantomCurve resample_curve(const PhantomCurve& curve, double step_mm) {
  assert(curve.points_mm.size() >= 2 && step_mm > 0);
  const std::vector<double> s = arc_lengths(curve);
  const double total = s.back();
  const auto n = static_cast<size_t>(std::max(1.0, std::ceil(total / step_mm)));
  PhantomCurve out;
  out.level = curve.level;
  out.parent = curve.parent;
  out.points_mm.reserve(n + 1);
  out.radius_mm.reserve(n + 1);
  size_t seg = 0;
  for (size_t q = 0; q <= n; ++q) {
    const double target = total * static_cast<double>(q) / static_cast<double>(n);
    while (seg + 2 < s.size() && s[seg + 1] < target) ++seg;
    const double len = s[seg + 1] - s[seg];
    const double w = len > 0 ? std::clamp((target - s[seg]) / len, 0.0, 1.0) : 0.0;
    out.points_mm.push_back(curve.points_mm[seg] * (1 - w) + curve.points_mm[seg + 1] * w);
    out.radius_mm.push_back(curve.radius_mm[seg] * (1 - w) + curve.radius_mm[seg + 1] * w);
  }
  return out;
}

PhantomCurve spline_curve(const std::vector<TubeKnot>& knots, double step_mm) {
  assert(knots.size() >= 2);
  std::vector<Knot4> k;
  k.reserve(knots.size() + 2);
  const auto extrapolate = [](const TubeKnot& a, const TubeKnot& b) {
    return Knot4{a.p_mm * 2.0 - b.p_mm, 2 * a.r_mm - b.r_mm};
  };
  k.push_back(extrapolate(knots[0], knots[1]));
  for (const TubeKnot& t : knots) k.push_back({t.p_mm, t.r_mm});
  k.push_back(extrapolate(knots[knots.size() - 1], knots[knots.size() - 2]));
  PhantomCurve dense;
  constexpr int kSamplesPerSpan = 96;
  for (size_t span = 1; span + 2 < k.size(); ++span) {
    for (int q = 0; q < kSamplesPerSpan; ++q) {
      const Knot4 p = catmull_rom(k[span - 1], k[span], k[span + 1], k[span + 2], q / double(kSamplesPerSpan));
      dense.points_mm.push_back(p.p);
      dense.radius_mm.push_back(p.r);
    }
  }
  dense.points_mm.push_back(knots.back().p_mm);
  dense.radius_mm.push_back(knots.back().r_mm);
  return resample_curve(dense, step_mm);
}

PhantomCurve add_helical_wiggle(const PhantomCurve& curve, const std::function<double(double)>& amplitude_mm,
                                double wavelength_mm, double phase_rad, double step_mm) {
  const CurveFrames frames = parallel_transport_frames(curve);
  PhantomCurve out = curve;
  for (size_t i = 0; i < curve.points_mm.size(); ++i) {
    const double s = frames.s_mm[i];
    const double theta = 2 * std::numbers::pi * s / wavelength_mm + phase_rad;
    out.points_mm[i] += (frames.n1[i] * std::cos(theta) + frames.n2[i] * std::sin(theta)) * amplitude_mm(s);
  }
  return resample_curve(out, step_mm);
}

double min_bend_ratio(const PhantomCurve& curve, double window_mm, double outer_mm) {
  const std::vector<double> s = arc_lengths(curve);
  const size_t n = s.size();
  if (n < 3) return std::numeric_limits<double>::infinity();
  const double step = s.back() / static_cast<double>(n - 1);
  const auto w = static_cast<size_t>(std::max(1.0, std::round(window_mm / step)));
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = w; i + w < n; ++i) {
    const Vec3 a = curve.points_mm[i] - curve.points_mm[i - w];
    const Vec3 b = curve.points_mm[i + w] - curve.points_mm[i];
    const double c = std::clamp(dot(normalized(a), normalized(b)), -1.0, 1.0);
    const double angle = std::acos(c);
    if (angle > 1e-9) best = std::min(best, 0.5 * (norm(a) + norm(b)) / angle / (curve.radius_mm[i] + outer_mm));
  }
  return best;
}

namespace {

// Bend ratio at each point of a uniformly sampled curve, chords of w points.
std::vector<double> bend_ratios(const PhantomCurve& c, size_t w, double step, double outer_mm) {
  const size_t n = c.points_mm.size();
  std::vector<double> ratio(n, std::numeric_limits<double>::infinity());
  for (size_t i = w; i + w < n; ++i) {
    const Vec3 a = c.points_mm[i] - c.points_mm[i - w];
    const Vec3 b = c.points_mm[i + w] - c.points_mm[i];
    const double angle = std::acos(std::clamp(dot(normalized(a), normalized(b)), -1.0, 1.0));
    if (angle > 1e-9) ratio[i] = (static_cast<double>(w) * step / angle) / (c.radius_mm[i] + outer_mm);
  }
  return ratio;
}

}  // namespace

PhantomCurve relax_bends(const PhantomCurve& curve, double outer_mm, double target, double step_mm, int max_passes) {
  constexpr double kCoarse = 2.0;
  PhantomCurve c = resample_curve(curve, kCoarse);
  const size_t n = c.points_mm.size();
  const double step = c.length_mm() / static_cast<double>(std::max<size_t>(1, n - 1));
  const size_t w = 3, spread = 10;
  for (int pass = 0; pass < max_passes; ++pass) {
    const std::vector<double> ratio = bend_ratios(c, w, step, outer_mm);
    std::vector<uint8_t> move(n, 0);
    bool any = false;
    for (size_t i = 0; i < n; ++i) {
      if (ratio[i] >= target) continue;
      any = true;
      for (size_t q = i > spread ? i - spread : 1; q <= std::min(n - 2, i + spread); ++q) move[q] = 1;
    }
    if (!any) break;
    std::vector<Vec3> next = c.points_mm;
    for (size_t i = 1; i + 1 < n; ++i) {
      if (move[i]) next[i] = c.points_mm[i] * 0.5 + (c.points_mm[i - 1] + c.points_mm[i + 1]) * 0.25;
    }
    c.points_mm = std::move(next);
  }
  std::vector<TubeKnot> knots;
  knots.reserve(n);
  for (size_t i = 0; i < n; ++i) knots.push_back({c.points_mm[i], c.radius_mm[i]});
  PhantomCurve out = spline_curve(knots, step_mm);
  out.level = curve.level;
  out.parent = curve.parent;
  return out;
}

// --- clearance -----------------------------------------------------------------

double clearance_deficit_mm(const std::vector<PhantomCurve>& curves, double outer_mm, double margin_mm,
                            double sample_mm, double adjacency) {
  // Where each branch joins its parent (arc length on the parent of its first point).
  std::vector<std::vector<double>> s(curves.size());
  std::vector<double> junction_s(curves.size(), 0.0);
  for (size_t c = 0; c < curves.size(); ++c) s[c] = arc_lengths(curves[c]);
  for (size_t c = 0; c < curves.size(); ++c) {
    const int p = curves[c].parent;
    if (p < 0) continue;
    const Vec3 start = curves[c].points_mm.front();
    double best = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < curves[p].points_mm.size(); ++i) {
      const double d = distance(curves[p].points_mm[i], start);
      if (d < best) best = d, junction_s[c] = s[p][i];
    }
  }
  struct Sample {
    Vec3 p;
    double r;
    int curve;
    double s;
  };
  std::vector<Sample> samples;
  for (size_t c = 0; c < curves.size(); ++c) {
    const double total = s[c].back();
    const auto n = static_cast<size_t>(std::max(1.0, std::ceil(total / sample_mm)));
    size_t i = 0;
    for (size_t q = 0; q <= n; ++q) {
      const double target = total * static_cast<double>(q) / static_cast<double>(n);
      while (i + 1 < s[c].size() && s[c][i] < target) ++i;
      samples.push_back({curves[c].points_mm[i], curves[c].radius_mm[i] + outer_mm, static_cast<int>(c), s[c][i]});
    }
  }
  // Distance along the tree between two samples: climb both ancestor chains to the
  // first common curve.
  struct Link {
    int curve;
    double pos;
    double acc;
  };
  const auto chain = [&](int c, double pos) {
    std::vector<Link> out;
    double acc = 0;
    while (c >= 0) {
      out.push_back({c, pos, acc});
      acc += pos;
      pos = junction_s[static_cast<size_t>(c)];
      c = curves[static_cast<size_t>(c)].parent;
    }
    return out;
  };
  std::vector<std::vector<Link>> chains;
  chains.reserve(samples.size());
  for (const Sample& a : samples) chains.push_back(chain(a.curve, a.s));
  double worst = -std::numeric_limits<double>::infinity();
  for (size_t a = 0; a < samples.size(); ++a) {
    for (size_t b = a + 1; b < samples.size(); ++b) {
      const double need = samples[a].r + samples[b].r + margin_mm;
      const double d = distance(samples[a].p, samples[b].p);
      if (d >= need) continue;
      double along = std::numeric_limits<double>::infinity();
      for (const Link& la : chains[a]) {
        for (const Link& lb : chains[b]) {
          if (la.curve == lb.curve) along = std::min(along, la.acc + lb.acc + std::abs(la.pos - lb.pos));
        }
      }
      if (along > adjacency * need) worst = std::max(worst, need - d);
    }
  }
  return worst;
}

// --- grid ------------------------------------------------------------------------

Geometry scaled_grid(const Index3& dims1, const Vec3& spacing1_mm, double scale) {
  if (!(scale > 0) || !std::isfinite(scale) || scale > 4) {
    throw InputError("phantom scale " + std::to_string(scale) +
                     " is out of range; use a value in (0, 4] (1 = paper scale, 0.3 = a small test volume)");
  }
  Geometry g;
  for (int a = 0; a < 3; ++a) {
    g.dims[a] = std::max<int64_t>(8, std::llround(static_cast<double>(dims1[a]) * scale));
    const double extent = static_cast<double>(dims1[a]) * spacing1_mm[a];
    g.spacing_mm[a] = extent / static_cast<double>(g.dims[a]);
    g.origin_mm[a] = -0.5 * extent + 0.5 * g.spacing_mm[a];
  }
  return g;
}

// --- painting ---------------------------------------------------------------------

const std::vector<float>& gaussian_table() {
  static const std::vector<float> table = [] {
    PhantomRng rng(0x5EEDF00Dull);
    std::vector<float> t(65536);
    for (size_t i = 0; i < t.size(); i += 2) {
      const double u1 = rng.uniform(1e-12, 1.0), u2 = rng.uniform(0.0, 1.0);
      const double rad = std::sqrt(-2 * std::log(u1));
      t[i] = static_cast<float>(rad * std::cos(2 * std::numbers::pi * u2));
      t[i + 1] = static_cast<float>(rad * std::sin(2 * std::numbers::pi * u2));
    }
    return t;
  }();
  return table;
}

void PhantomPainter::paint(int64_t k0, int64_t slices, float* ct_hu, uint8_t* lumen, const RunContext& ctx) const {
  const std::vector<float>& table = gaussian_table();
  const auto sigma = static_cast<float>(noise_hu);
  const int64_t nx = grid.dims[0], ny = grid.dims[1], slice = nx * ny;
  parallel_for(ctx, 0, slices, [&](int64_t s) {
    const int64_t k = k0 + s;
    // The distances go where the HU will (each voxel's HU needs only its own distance); a mask
    // alone needs a slice of them.
    thread_local std::vector<float> own_sd;
    float* sd = ct_hu ? ct_hu + slice * s : (own_sd.resize(static_cast<size_t>(slice)), own_sd.data());
    std::fill(sd, sd + slice, std::numeric_limits<float>::infinity());
    tubes->lower_slice(k, sd);
    if (balls) balls->lower_slice(k, sd);
    if (cut) cut(k, sd);
    if (lumen)
      for (int64_t v = 0; v < slice; ++v) lumen[slice * s + v] = sd[v] < 0 ? 1 : 0;
    if (!ct_hu) return;
    for (int64_t j = 0; j < ny; ++j) {
      const int64_t row = nx * j;
      float* values = sd + row;
      hu(j, k, nx, values);
      if (sigma > 0)
        for (int64_t i = 0; i < nx; ++i)
          values[i] += sigma * table[voxel_hash(static_cast<uint64_t>(row + i + slice * k), noise_seed) >> 48];
    }
  });
}

PhantomLayout painted_layout(const std::string& kind, uint32_t seed, double scale, PhantomTruth truth,
                             PhantomPainter painter) {
  PhantomLayout layout;
  layout.kind = kind;
  layout.seed = seed;
  layout.scale = scale;
  layout.grid = painter.grid;
  layout.truth = std::move(truth);
  layout.paint = [p = std::make_shared<const PhantomPainter>(std::move(painter))](
                     int64_t k0, int64_t slices, float* ct_hu, uint8_t* lumen, const RunContext& ctx) {
    p->paint(k0, slices, ct_hu, lumen, ctx);
  };
  return layout;
}

void fill_truth_ends(PhantomTruth& truth) {
  truth.tips_mm.clear();
  for (const PhantomCurve& c : truth.curves) truth.tips_mm.push_back(c.points_mm.back());
  truth.source_mm = truth.curves.at(0).points_mm.front();
  truth.end_mm = truth.curves.at(0).points_mm.back();
}

}  // namespace skelnav::detail
