// Internals of the phantom generators: curves, clearance, rasterisation, final pass.
// Sections: curves · clearance · grid · rasterisation · final pass.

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

// --- rasterisation ------------------------------------------------------------------

namespace {

struct RasterSegment {
  int curve = 0;
  Vec3 a, u;             // start, unit direction
  double length = 0;     // mm
  double ra = 0, rb = 0; // radii at the ends
  double s0 = 0;         // arc length (mm) of the curve at a
  double margin_lo = 0, margin_hi = 0;  // slab extension before a / after b (mm)
  Index3 lo{0, 0, 0}, hi{-1, -1, -1};   // voxel box (inclusive)
};

}  // namespace

void rasterize_tubes(const std::vector<PhantomCurve>& curves, double outer_mm, const Geometry& grid, float* sd,
                     const RunContext& ctx, const WallFactor& wall_factor) {
  const double seg_len = grid.min_spacing_mm();
  const double max_spacing = std::max({grid.spacing_mm.x, grid.spacing_mm.y, grid.spacing_mm.z});
  std::vector<RasterSegment> segments;
  for (size_t curve_id = 0; curve_id < curves.size(); ++curve_id) {
    const PhantomCurve& curve = curves[curve_id];
    const size_t n = curve.points_mm.size();
    if (n < 2) continue;
    // Every `stride`-th point, always keeping the last one.
    const std::vector<double> s = arc_lengths(curve);
    const double step = s.back() / static_cast<double>(n - 1);
    const auto stride = static_cast<size_t>(std::max(1.0, std::floor(seg_len / std::max(step, 1e-9))));
    std::vector<size_t> picks;
    for (size_t i = 0; i < n - 1; i += stride) picks.push_back(i);
    picks.push_back(n - 1);
    const size_t first = segments.size();
    for (size_t q = 0; q + 1 < picks.size(); ++q) {
      RasterSegment seg;
      seg.curve = static_cast<int>(curve_id);
      seg.a = curve.points_mm[picks[q]];
      const Vec3 b = curve.points_mm[picks[q + 1]];
      seg.length = distance(seg.a, b);
      if (seg.length <= 1e-9) continue;
      seg.u = (b - seg.a) / seg.length;
      seg.ra = curve.radius_mm[picks[q]];
      seg.rb = curve.radius_mm[picks[q + 1]];
      seg.s0 = s[picks[q]];
      segments.push_back(seg);
    }
    // Slab margins: the free ends get a full cap; interior joints cover the wedge
    // that opens on the outer side of a bend.
    for (size_t q = first; q < segments.size(); ++q) {
      RasterSegment& seg = segments[q];
      const double reach = std::max(seg.ra, seg.rb) + outer_mm + max_spacing;
      if (q == first) {
        seg.margin_lo = reach;
      } else {
        const double angle = std::acos(std::clamp(dot(seg.u, segments[q - 1].u), -1.0, 1.0));
        seg.margin_lo = segments[q - 1].length + reach * std::sin(std::min(angle, std::numbers::pi / 2)) + max_spacing;
      }
      if (q + 1 == segments.size()) {
        seg.margin_hi = reach;
      } else {
        const double angle = std::acos(std::clamp(dot(seg.u, segments[q + 1].u), -1.0, 1.0));
        seg.margin_hi = segments[q + 1].length + reach * std::sin(std::min(angle, std::numbers::pi / 2)) + max_spacing;
      }
      const Vec3 b = seg.a + seg.u * seg.length;
      const double r = std::max(seg.ra, seg.rb) + outer_mm;
      Vec3 lo_mm, hi_mm;
      for (int ax = 0; ax < 3; ++ax) {
        lo_mm[ax] = std::min(seg.a[ax], b[ax]) - r;
        hi_mm[ax] = std::max(seg.a[ax], b[ax]) + r;
      }
      // Box in index space from the 8 corners (any direction matrix).
      Vec3 ilo{1e300, 1e300, 1e300}, ihi{-1e300, -1e300, -1e300};
      for (int corner = 0; corner < 8; ++corner) {
        const Vec3 c{(corner & 1) ? hi_mm.x : lo_mm.x, (corner & 2) ? hi_mm.y : lo_mm.y,
                     (corner & 4) ? hi_mm.z : lo_mm.z};
        const Vec3 ijk = grid.mm_to_index(c);
        for (int ax = 0; ax < 3; ++ax) ilo[ax] = std::min(ilo[ax], ijk[ax]), ihi[ax] = std::max(ihi[ax], ijk[ax]);
      }
      for (int ax = 0; ax < 3; ++ax) {
        seg.lo[ax] = std::max<int64_t>(0, static_cast<int64_t>(std::floor(ilo[ax])));
        seg.hi[ax] = std::min<int64_t>(grid.dims[ax] - 1, static_cast<int64_t>(std::ceil(ihi[ax])));
      }
    }
  }
  // Segments per slice, in segment order.
  const int64_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
  std::vector<std::vector<int32_t>> buckets(static_cast<size_t>(nz));
  for (size_t q = 0; q < segments.size(); ++q) {
    for (int64_t k = segments[q].lo[2]; k <= segments[q].hi[2]; ++k)
      buckets[static_cast<size_t>(k)].push_back(static_cast<int32_t>(q));
  }
  const Vec3 step_i = grid.index_vector_to_mm({1, 0, 0});
  parallel_for(ctx, 0, nz, [&](int64_t k) {
    const auto& bucket = buckets[static_cast<size_t>(k)];
    if (bucket.empty()) return;
    float* slice = sd + nx * ny * k;
    // For the curve being drawn: distance to its nearest axis point so far, and the
    // signed distance to its surface there (merged into the slice by min per curve).
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<float> nearest(static_cast<size_t>(nx * ny), inf), own(static_cast<size_t>(nx * ny), inf);
    int current = -1;
    int64_t blo[2] = {nx, ny}, bhi[2] = {-1, -1};  // touched box (i, j) of the current curve
    // With a wall factor: the nearest segment and its parameter per voxel, the signed
    // distance computed once per voxel and curve at the flush.
    const bool perturbed = static_cast<bool>(wall_factor);
    std::vector<int32_t> near_seg(perturbed ? static_cast<size_t>(nx * ny) : 0, -1);
    std::vector<float> near_t(perturbed ? static_cast<size_t>(nx * ny) : 0, 0.f);
    const auto flush = [&] {
      for (int64_t j = blo[1]; j <= bhi[1]; ++j) {
        for (int64_t i = blo[0]; i <= bhi[0]; ++i) {
          const int64_t v = i + nx * j;
          if (perturbed && near_seg[static_cast<size_t>(v)] >= 0) {
            const RasterSegment& seg = segments[static_cast<size_t>(near_seg[static_cast<size_t>(v)])];
            const double t = near_t[static_cast<size_t>(v)];
            const Vec3 x = grid.index_to_mm({static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)});
            const Vec3 offset = x - (seg.a + seg.u * t);
            const double r = seg.ra + (seg.rb - seg.ra) * t / seg.length;
            own[static_cast<size_t>(v)] =
                static_cast<float>(norm(offset) - r * (1 + wall_factor(seg.curve, seg.s0 + t, offset)));
            near_seg[static_cast<size_t>(v)] = -1;
          }
          slice[v] = std::min(slice[v], own[static_cast<size_t>(v)]);
          own[static_cast<size_t>(v)] = inf;
          nearest[static_cast<size_t>(v)] = inf;
        }
      }
      blo[0] = nx, blo[1] = ny, bhi[0] = -1, bhi[1] = -1;
    };
    for (const int32_t q : bucket) {
      const RasterSegment& seg = segments[static_cast<size_t>(q)];
      if (seg.curve != current) flush(), current = seg.curve;
      const double du = dot(step_i, seg.u);
      const double slab_lo = -seg.margin_lo, slab_hi = seg.length + seg.margin_hi;
      const double dr = (seg.rb - seg.ra) / seg.length;
      for (int64_t j = seg.lo[1]; j <= seg.hi[1]; ++j) {
        const Vec3 w0 = grid.index_to_mm({0, static_cast<double>(j), static_cast<double>(k)}) - seg.a;
        const double c = dot(w0, seg.u);
        int64_t ilo = seg.lo[0], ihi = seg.hi[0];
        if (std::abs(du) > 1e-12) {
          double ta = (slab_lo - c) / du, tb = (slab_hi - c) / du;
          if (ta > tb) std::swap(ta, tb);
          ilo = std::max(ilo, static_cast<int64_t>(std::ceil(ta)));
          ihi = std::min(ihi, static_cast<int64_t>(std::floor(tb)));
        } else if (c < slab_lo || c > slab_hi) {
          continue;
        }
        if (ilo > ihi) continue;
        blo[0] = std::min(blo[0], ilo), bhi[0] = std::max(bhi[0], ihi);
        blo[1] = std::min(blo[1], j), bhi[1] = std::max(bhi[1], j);
        float* own_row = own.data() + nx * j;
        float* near_row = nearest.data() + nx * j;
        int32_t* seg_row = perturbed ? near_seg.data() + nx * j : nullptr;
        float* t_row = perturbed ? near_t.data() + nx * j : nullptr;
        for (int64_t i = ilo; i <= ihi; ++i) {
          const Vec3 w = w0 + step_i * static_cast<double>(i);
          const double t = std::clamp(dot(w, seg.u), 0.0, seg.length);
          const auto d = static_cast<float>(norm(w - seg.u * t));
          if (d < near_row[i]) {
            near_row[i] = d;
            own_row[i] = static_cast<float>(d - (seg.ra + dr * t));
            if (seg_row) seg_row[i] = q, t_row[i] = static_cast<float>(t);
          }
        }
      }
    }
    flush();
  });
}

void rasterize_balls(const std::vector<Vec3>& centres_mm, const std::vector<double>& radii_mm, double outer_mm,
                     const Geometry& grid, float* sd) {
  const int64_t nx = grid.dims[0], ny = grid.dims[1];
  for (size_t b = 0; b < centres_mm.size(); ++b) {
    const Vec3& c = centres_mm[b];
    const double reach = radii_mm[b] + outer_mm;
    Vec3 ilo{1e300, 1e300, 1e300}, ihi{-1e300, -1e300, -1e300};
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 q{c.x + ((corner & 1) ? reach : -reach), c.y + ((corner & 2) ? reach : -reach),
                   c.z + ((corner & 4) ? reach : -reach)};
      const Vec3 ijk = grid.mm_to_index(q);
      for (int ax = 0; ax < 3; ++ax) ilo[ax] = std::min(ilo[ax], ijk[ax]), ihi[ax] = std::max(ihi[ax], ijk[ax]);
    }
    Index3 lo, hi;
    for (int ax = 0; ax < 3; ++ax) {
      lo[ax] = std::max<int64_t>(0, static_cast<int64_t>(std::floor(ilo[ax])));
      hi[ax] = std::min<int64_t>(grid.dims[ax] - 1, static_cast<int64_t>(std::ceil(ihi[ax])));
    }
    for (int64_t k = lo[2]; k <= hi[2]; ++k)
      for (int64_t j = lo[1]; j <= hi[1]; ++j)
        for (int64_t i = lo[0]; i <= hi[0]; ++i) {
          const double d = distance(grid.index_to_mm({static_cast<double>(i), static_cast<double>(j),
                                                      static_cast<double>(k)}), c);
          if (d > reach) continue;
          float& v = sd[i + nx * (j + ny * k)];
          v = std::min(v, static_cast<float>(d - radii_mm[b]));
        }
  }
}

// --- final pass ---------------------------------------------------------------------

std::vector<float> gaussian_table() {
  PhantomRng rng(0x5EEDF00Dull);
  std::vector<float> table(65536);
  for (size_t i = 0; i < table.size(); i += 2) {
    const double u1 = rng.uniform(1e-12, 1.0), u2 = rng.uniform(0.0, 1.0);
    const double rad = std::sqrt(-2 * std::log(u1));
    table[i] = static_cast<float>(rad * std::cos(2 * std::numbers::pi * u2));
    table[i + 1] = static_cast<float>(rad * std::sin(2 * std::numbers::pi * u2));
  }
  return table;
}

void finish_volume(Phantom& phantom, double noise_hu, uint32_t seed,
                   const std::function<float(int64_t, int64_t, int64_t, float)>& hu, const RunContext& ctx) {
  const Geometry& g = phantom.ct.geometry;
  phantom.lumen = MaskVolume(g, 0);
  const std::vector<float> table = gaussian_table();
  const auto sigma = static_cast<float>(noise_hu);
  const int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  float* ct = phantom.ct.voxels.data();
  uint8_t* mask = phantom.lumen.voxels.data();
  parallel_for(ctx, 0, nz, [&](int64_t k) {
    for (int64_t j = 0; j < ny; ++j) {
      const int64_t row = nx * (j + ny * k);
      for (int64_t i = 0; i < nx; ++i) {
        const int64_t v = row + i;
        const float d = ct[v];
        mask[v] = d < 0 ? 1 : 0;
        float value = hu(i, j, k, d);
        if (sigma > 0) value += sigma * table[voxel_hash(static_cast<uint64_t>(v), seed) >> 48];
        ct[v] = value;
      }
    }
  });
  if (ctx.progress) ctx.report("phantom", 1.0);
}

void fill_truth_ends(PhantomTruth& truth) {
  truth.tips_mm.clear();
  for (const PhantomCurve& c : truth.curves) truth.tips_mm.push_back(c.points_mm.back());
  truth.source_mm = truth.curves.at(0).points_mm.front();
  truth.end_mm = truth.curves.at(0).points_mm.back();
}

}  // namespace skelnav::detail
