// The tree phantom: an airway-like tube tree in lung-like tissue. A trunk runs down
// from near the top slice; each level bifurcates into a major and a minor child (their
// plane turned 90 degrees from the parent's), radius and length shrinking per level.
// The truth is the longest-path decomposition the paper's §2.3 extracts: curves[0] runs
// from the trunk top to the tip farthest along the tree; each other subtree hangs off
// the curve it leaves, as a branch to its own farthest tip.
//
// Sections: segments (the bifurcating tubes) · checks · longest-path decomposition ·
// variants (bulges, wall noise, side pockets) · tree_phantom_layout.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/phantom/phantom_detail.hpp"

namespace skelnav {

namespace {

using detail::PhantomRng;
using detail::TubeKnot;

constexpr Index3 kDims1{256, 256, 256};
constexpr Vec3 kSpacing1{1.0, 1.0, 1.0};
constexpr double kBodyA = 122, kBodyB = 112, kSkin = 10;  // mm, elliptic cylinder around the tree

Vec3 rotate(const Vec3& v, const Vec3& axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return v * c + cross(axis, v) * s + axis * (dot(axis, v) * (1 - c));
}

// --- segments ----------------------------------------------------------------------------
struct Segment {
  PhantomCurve curve;  // parent = index of the parent segment
  std::vector<int> children;
};

std::vector<Segment> grow_tree(const TreePhantomOptions& o, const Geometry& g, PhantomRng& rng, double step) {
  const double top = g.origin_mm.z + (static_cast<double>(g.dims[2]) - 0.5) * g.spacing_mm.z;  // physical top
  const double r0 = o.trunk_radius_mm;
  const Vec3 start{rng.uniform(-5, 5), rng.uniform(-5, 5), top - (r0 + o.wall_mm + 14)};
  const double trunk_len = rng.uniform(60, 75);
  std::vector<Segment> segs;
  struct Pending {
    int parent;
    Vec3 from, dir, plane_normal;
    double length, radius;
    int level;
  };
  const auto make_curve = [&](const Vec3& from, const Vec3& dir, const Vec3& bend_axis, double length,
                              double radius, int parent) {
    const double bend = rng.uniform(-0.08, 0.08) * length;
    std::vector<TubeKnot> knots{{from, radius},
                                {from + dir * (0.5 * length) + bend_axis * bend, radius * 0.93},
                                {from + dir * length, radius * 0.86}};
    PhantomCurve c = detail::spline_curve(knots, step);
    c.parent = parent;
    return c;
  };
  const double plane_angle = rng.uniform(0, std::numbers::pi);
  const Vec3 down{0, 0, -1};
  const Vec3 n0{std::cos(plane_angle), std::sin(plane_angle), 0};
  segs.push_back({make_curve(start, down, n0, trunk_len, r0, -1), {}});
  std::vector<Pending> queue;
  const auto spawn = [&](int parent, const Vec3& dir, const Vec3& n, double length, double radius, int level) {
    const Vec3 from = segs[static_cast<size_t>(parent)].curve.points_mm.back();
    const bool major_first = rng.uniform(0, 1) < 0.5;
    const double a_major = rng.uniform(25, 38) * std::numbers::pi / 180;
    const double a_minor = rng.uniform(38, 52) * std::numbers::pi / 180;
    const double l_major = length * rng.uniform(0.78, 0.9), l_minor = length * rng.uniform(0.55, 0.68);
    const double r_major = radius * rng.uniform(0.76, 0.82), r_minor = radius * rng.uniform(0.66, 0.72);
    const double sign = major_first ? 1 : -1;
    const Vec3 d_major = normalized(rotate(dir, n, sign * a_major));
    const Vec3 d_minor = normalized(rotate(dir, n, -sign * a_minor));
    queue.push_back({parent, from, d_major, normalized(cross(d_major, n)), l_major, r_major, level});
    queue.push_back({parent, from, d_minor, normalized(cross(d_minor, n)), l_minor, r_minor, level});
  };
  spawn(0, down, n0, rng.uniform(58, 66), segs[0].curve.radius_mm.back(), 1);
  for (size_t q = 0; q < queue.size(); ++q) {
    const Pending p = queue[q];
    const int id = static_cast<int>(segs.size());
    segs.push_back({make_curve(p.from, p.dir, p.plane_normal, p.length, p.radius, p.parent), {}});
    segs[static_cast<size_t>(p.parent)].children.push_back(id);
    if (p.level < o.levels) spawn(id, p.dir, p.plane_normal, p.length * 0.82, segs.back().curve.radius_mm.back(),
                                  p.level + 1);
  }
  return segs;
}

// --- checks --------------------------------------------------------------------------------
// Whether a ball of radius e around p leaves the body's lung (or comes within 8 mm of the
// physical extent's top or bottom: the same at every scale, so the anatomy is too).
bool leaves_body(const Vec3& p, double e, const Geometry& g) {
  const double zlo = g.origin_mm.z - 0.5 * g.spacing_mm.z + 8;
  const double zhi = g.origin_mm.z + (static_cast<double>(g.dims[2]) - 0.5) * g.spacing_mm.z - 8;
  const double qx = (std::abs(p.x) + e) / (kBodyA - kSkin), qy = (std::abs(p.y) + e) / (kBodyB - kSkin);
  return qx * qx + qy * qy > 1 || p.z - e < zlo || p.z + e > zhi;
}

std::string check_tree(const std::vector<Segment>& segs, const TreePhantomOptions& o, const Geometry& g) {
  std::vector<PhantomCurve> curves;
  for (const Segment& s : segs) {
    for (size_t i = 0; i < s.curve.points_mm.size(); i += 4) {
      if (leaves_body(s.curve.points_mm[i], s.curve.radius_mm[i] + o.wall_mm + 2, g)) return "leaves the body";
    }
    if (detail::min_bend_ratio(s.curve, 4.0, o.wall_mm) < 1.1) return "bend too tight";
    curves.push_back(s.curve);
  }
  if (detail::clearance_deficit_mm(curves, o.wall_mm, 3.0, 1.5, 2.5) > 0) return "branches touch";
  return {};
}

// --- longest-path decomposition ------------------------------------------------------------
PhantomTruth decompose(const std::vector<Segment>& segs) {
  std::vector<double> far(segs.size(), 0.0);  // longest way down from a segment's start
  for (size_t n = segs.size(); n-- > 0;) {
    double best = 0;
    for (const int c : segs[n].children) best = std::max(best, far[static_cast<size_t>(c)]);
    far[n] = segs[n].curve.length_mm() + best;
  }
  PhantomTruth truth;
  struct Job {
    int segment, parent_curve, level;
  };
  std::vector<Job> jobs{{0, -1, 0}};
  for (size_t q = 0; q < jobs.size(); ++q) {
    const Job job = jobs[q];
    PhantomCurve curve;
    curve.level = job.level;
    curve.parent = job.parent_curve;
    const int curve_id = static_cast<int>(truth.curves.size());
    for (int n = job.segment; n >= 0;) {
      const PhantomCurve& piece = segs[static_cast<size_t>(n)].curve;
      const size_t skip = curve.points_mm.empty() ? 0 : 1;  // the joint is shared
      curve.points_mm.insert(curve.points_mm.end(), piece.points_mm.begin() + static_cast<std::ptrdiff_t>(skip),
                             piece.points_mm.end());
      curve.radius_mm.insert(curve.radius_mm.end(), piece.radius_mm.begin() + static_cast<std::ptrdiff_t>(skip),
                             piece.radius_mm.end());
      int next = -1;
      for (const int c : segs[static_cast<size_t>(n)].children) {
        if (next < 0 || far[static_cast<size_t>(c)] > far[static_cast<size_t>(next)]) next = c;
      }
      for (const int c : segs[static_cast<size_t>(n)].children) {
        if (c != next) jobs.push_back({c, curve_id, job.level + 1});
      }
      n = next;
    }
    truth.curves.push_back(std::move(curve));
  }
  detail::fill_truth_ends(truth);
  return truth;
}

// --- variants --------------------------------------------------------------------------------
bool has_variants(const TreePhantomOptions& o) { return o.wall_noise > 0 || o.bulges > 0 || o.side_pockets > 0; }

struct Variants {
  std::optional<detail::WallNoise> noise;
  std::vector<detail::Pocket> pockets;
};

// Bulges into the truth radii, then the checks again on the widest walls (radius x (1 +
// noise)), then the noise and the pockets; a failure names what touched.
std::string apply_variants(PhantomTruth& truth, Variants& v, const TreePhantomOptions& o, const Geometry& g,
                           uint32_t attempt) {
  const uint64_t seed = uint64_t{o.seed} * 0x100000001B3ull + attempt * 0x9E3779B97F4A7C15ull + 0xB0B5ull;
  PhantomRng rng(seed);
  for (PhantomCurve& c : truth.curves) detail::add_bulges(c, o.bulges, o.bulge_amplitude, rng);
  std::vector<PhantomCurve> widest = truth.curves;
  for (PhantomCurve& c : widest) {
    for (double& r : c.radius_mm) r *= 1 + o.wall_noise;
    for (size_t i = 0; i < c.points_mm.size(); i += 4) {
      if (leaves_body(c.points_mm[i], c.radius_mm[i] + o.wall_mm + 2, g)) return "a bulge leaves the body";
    }
  }
  if (o.bulges > 0 || o.wall_noise > 0) {
    if (detail::clearance_deficit_mm(widest, o.wall_mm, 3.0, 1.5, 2.5) > 0) return "bulges or noise touch";
  }
  v.noise.reset();
  if (o.wall_noise > 0) v.noise.emplace(truth.curves, o.wall_noise, seed + 1);
  v.pockets = detail::place_pockets(truth.curves, truth.curves, o.side_pockets, o.pocket_depth, v.noise ? &*v.noise : nullptr,
                                    2 * o.wall_mm + 2, rng, [&](const Vec3& c, double rho) {
                                      return !leaves_body(c, rho + o.wall_mm + 2, g);
                                    });
  return {};
}

}  // namespace

PhantomLayout tree_phantom_layout(const TreePhantomOptions& o, const RunContext&) {
  const Geometry g = detail::scaled_grid(kDims1, kSpacing1, o.scale);
  if (o.levels < 1 || o.levels > 4) throw InputError("tree phantom levels must be 1..4, not " + std::to_string(o.levels));
  if (!(o.trunk_radius_mm >= 4 && o.trunk_radius_mm <= 14) || !(o.wall_mm > 0 && o.wall_mm <= 5) ||
      !(o.noise_hu >= 0)) {
    throw InputError("tree phantom options out of range: need 4 <= trunk_radius_mm <= 14, 0 < wall_mm <= 5, noise_hu >= 0");
  }
  if (!(o.wall_noise >= 0 && o.wall_noise <= 0.3) || o.bulges < 0 || o.bulges > 20 ||
      !(o.bulge_amplitude > 0 && o.bulge_amplitude <= 0.6) || o.side_pockets < 0 || o.side_pockets > 20 ||
      !(o.pocket_depth > 0 && o.pocket_depth <= 1)) {
    throw InputError(
        "tree phantom variants out of range: need 0 <= wall_noise <= 0.3, 0 <= bulges <= 20, 0 < bulge_amplitude <= 0.6, "
        "0 <= side_pockets <= 20, 0 < pocket_depth <= 1");
  }
  const bool variants = has_variants(o);
  PhantomTruth truth;
  Variants v;
  const double step = std::min(0.25, 0.5 * g.min_spacing_mm());
  std::vector<Segment> segs;
  std::string failure = "none";
  for (uint32_t attempt = 0; attempt < 200 && !failure.empty(); ++attempt) {
    PhantomRng rng(uint64_t{o.seed} * 0x100000001B3ull + attempt * 0x9E3779B97F4A7C15ull + 0x7EEull);
    segs = grow_tree(o, g, rng, step);
    failure = check_tree(segs, o, g);
    if (failure.empty() && variants) {
      truth = decompose(segs);
      failure = apply_variants(truth, v, o, g, attempt);
    }
    if (std::getenv("SKELNAV_PHANTOM_DEBUG")) std::fprintf(stderr, "tree attempt %u: %s\n", attempt, failure.c_str());
  }
  if (!failure.empty()) {
    throw InputError("could not lay out a tree for seed " + std::to_string(o.seed) + " (" + failure +
                     "); try another seed, fewer levels or a smaller trunk radius");
  }
  PhantomTruth tree = variants ? std::move(truth) : decompose(segs);

  const float h = detail::partial_volume_half_width_mm(g);
  const float wall = static_cast<float>(o.wall_mm);
  detail::PhantomPainter painter;
  painter.grid = g;
  if (v.noise) {
    double r_max = 0;
    for (const PhantomCurve& c : tree.curves)
      for (const double r : c.radius_mm) r_max = std::max(r_max, r);
    const auto noise = std::make_shared<const detail::WallNoise>(std::move(*v.noise));
    painter.tubes = std::make_shared<const detail::TubeRaster>(
        tree.curves, o.wall_mm + 2.0 * h + o.wall_noise * r_max, g,
        [noise](int c, double s, const Vec3& offset) { return (*noise)(c, s, offset); });
  } else {
    painter.tubes = std::make_shared<const detail::TubeRaster>(tree.curves, o.wall_mm + 2.0 * h, g);
  }
  for (const detail::Pocket& pocket : v.pockets) {
    tree.pockets_mm.push_back(pocket.centre_mm);
    tree.pocket_radius_mm.push_back(pocket.radius_mm);
  }
  painter.balls = std::make_shared<const detail::BallRaster>(tree.pockets_mm, tree.pocket_radius_mm,
                                                             o.wall_mm + 2.0 * h, g);

  const int64_t nx = g.dims[0], ny = g.dims[1];
  std::vector<float> background(static_cast<size_t>(nx * ny));
  for (int64_t j = 0; j < ny; ++j) {
    for (int64_t i = 0; i < nx; ++i) {
      const Vec3 p = g.index_to_mm({static_cast<double>(i), static_cast<double>(j), 0});
      const double rho = std::hypot(p.x / kBodyA, p.y / kBodyB);
      float value = -1000.f;                                          // air outside the body
      if (rho <= 1) value = rho > 1 - kSkin / kBodyB ? 40.f : -850.f;  // chest wall; lung parenchyma
      background[static_cast<size_t>(i + nx * j)] = value;
    }
  }
  constexpr float kAir = -1000.f, kWall = 40.f;
  auto voxel_hu = [background = std::move(background), nx, wall, h](int64_t i, int64_t j, int64_t, float sd) {
    const float bg = background[static_cast<size_t>(i + nx * j)];
    if (!(sd < wall + h)) return bg;
    float value = kAir + (kWall - kAir) * detail::smooth_step(sd, h);
    return value + (bg - value) * detail::smooth_step(sd - wall, h);
  };
  painter.hu = detail::hu_by_voxel(std::move(voxel_hu));
  painter.noise_hu = o.noise_hu;
  painter.noise_seed = o.seed ^ 0x7EEu;
  return detail::painted_layout("tree", o.seed, o.scale, std::move(tree), std::move(painter));
}

Phantom make_tree_phantom(const TreePhantomOptions& o, const RunContext& ctx) {
  return paint_phantom(tree_phantom_layout(o, ctx), ctx);
}

}  // namespace skelnav
