// The ribcage phantom (the paper's second experiment, §4): a spine (a gently curved
// vertical bone cylinder) with ribs/2 left-right pairs of curved ribs attached, each rib
// an arc around the chest sloping down towards the front, free at its anterior end (no
// sternum: costal cartilage is not bone). Lungs (-850 HU) inside, soft tissue and a
// fat layer around, air outside the body. The navigable region is the bone.
// Truth: curves[0] = the spine axis from bottom (source) to top; each rib is a level-1
// branch (parent 0) from its attachment on the spine axis to its tip.
//
// Sections: chest shape per rib level · spine and ribs · checks · HU model ·
// ribcage_phantom_layout.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <numbers>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/phantom/phantom_detail.hpp"

namespace skelnav {

namespace {

using detail::PhantomRng;
using detail::TubeKnot;

constexpr Index3 kDims1{512, 512, 247};
constexpr Vec3 kSpacing1{0.7, 0.7, 1.25};
constexpr double kSpineBottom = -124, kSpineTop = 124;  // mm
constexpr double kTopRibZ = 112, kRibSpan = 205;        // z of the first rib's head; first to last
constexpr double kRibRadius = 6.0, kRibTipRadius = 4.5, kSpineRadiusLow = 16, kSpineRadiusHigh = 12;
constexpr double kBodyA = 176, kBodyB = 134, kBodyY = 20, kSkin = 6, kFat = 12;

// --- chest shape per rib level (t = 0 first rib .. 1 last) ---------------------------------
double chest_a(double t) { return 145 - 90 * std::pow(1 - t, 3) - 15 * std::pow(t, 4); }
double chest_b(double t) { return 0.65 * chest_a(t); }
double spine_y(double z) { return 95 + 8 * std::sin(std::numbers::pi * (z - kSpineBottom) / (kSpineTop - kSpineBottom)); }
// The rib arc's end angle from the back (degrees): anterior for true ribs, lateral for floating ones.
double end_angle_deg(double t) { return t <= 0.75 ? 150 : 150 - (t - 0.75) / 0.25 * 55; }

struct Layout {
  PhantomCurve spine;
  std::vector<PhantomCurve> ribs;
  double drop_mm = 45;
  double wobble = 1.0;
};

Layout draw_ribcage(const RibcagePhantomOptions& o, PhantomRng& rng, double step) {
  Layout L;
  // --- spine ---
  std::vector<TubeKnot> spine_knots;
  const double scoliosis = rng.uniform(-4, 4), phase = rng.uniform(0, std::numbers::pi);
  for (int q = 0; q <= 6; ++q) {
    const double z = kSpineBottom + (kSpineTop - kSpineBottom) * q / 6.0;
    const double f = q / 6.0;
    spine_knots.push_back({{scoliosis * std::sin(std::numbers::pi * f + phase), spine_y(z), z},
                           kSpineRadiusLow + (kSpineRadiusHigh - kSpineRadiusLow) * f});
  }
  L.spine = detail::spline_curve(spine_knots, step);
  L.spine.level = 0;
  L.spine.parent = -1;
  // --- ribs ---
  const int levels = o.ribs / 2;
  L.drop_mm = rng.uniform(40, 50);
  for (int q = 0; q < levels; ++q) {
    const double t = levels > 1 ? q / double(levels - 1) : 0.5;
    const double z_head = kTopRibZ - kRibSpan * t;
    // The spine axis point at that height.
    size_t at = 0;
    for (size_t i = 0; i < L.spine.points_mm.size(); ++i) {
      if (std::abs(L.spine.points_mm[i].z - z_head) < std::abs(L.spine.points_mm[at].z - z_head)) at = i;
    }
    const Vec3 head = L.spine.points_mm[at];
    for (const double side : {1.0, -1.0}) {  // +x: patient's left
      const double a = chest_a(t) * rng.uniform(0.97, 1.03), b = chest_b(t) * rng.uniform(0.97, 1.03);
      const double cy = head.y + 10 - b;
      const double phi1 = end_angle_deg(t) * rng.uniform(0.97, 1.0);
      std::vector<TubeKnot> knots{{head, kRibRadius}};
      const int arcs = 8;
      for (int m = 0; m <= arcs; ++m) {
        const double phi_deg = 30 + (phi1 - 30) * m / double(arcs);
        const double phi = phi_deg * std::numbers::pi / 180;
        const double along = (phi_deg - 30) / 120;
        const double r = kRibRadius + (kRibTipRadius - kRibRadius) * (m / double(arcs));
        knots.push_back({{head.x + side * a * std::sin(phi), cy + b * std::cos(phi),
                          z_head - L.drop_mm * (a / 145) * std::pow(along, 1.2)},
                         r});
      }
      PhantomCurve rib = detail::spline_curve(knots, step);
      rib.level = 1;
      rib.parent = 0;
      L.ribs.push_back(std::move(rib));
    }
  }
  return L;
}

// --- checks ---------------------------------------------------------------------------------
std::string check_ribcage(const Layout& L, const Geometry& g) {
  // 8 mm inside the physical extent (the same at every scale, so the anatomy is too).
  const double zlo = g.origin_mm.z - 0.5 * g.spacing_mm.z + 8;
  const double zhi = g.origin_mm.z + (static_cast<double>(g.dims[2]) - 0.5) * g.spacing_mm.z - 8;
  std::vector<PhantomCurve> curves{L.spine};
  curves.insert(curves.end(), L.ribs.begin(), L.ribs.end());
  for (const PhantomCurve& c : curves) {
    for (size_t i = 0; i < c.points_mm.size(); i += 4) {
      const Vec3& p = c.points_mm[i];
      const double e = c.radius_mm[i] + 3;
      const double qx = (std::abs(p.x) + e) / (kBodyA - kSkin - kFat);
      const double qy = (std::abs(p.y - kBodyY) + e) / (kBodyB - kSkin - kFat);
      if (qx * qx + qy * qy > 1 || p.z - e < zlo || p.z + e > zhi) {
        return "leaves the body at (" + std::to_string(p.x) + "," + std::to_string(p.y) + "," + std::to_string(p.z) +
               ")";
      }
    }
    if (detail::min_bend_ratio(c, 4.0, 1.0) < 1.1) return "bend too tight";
  }
  if (detail::clearance_deficit_mm(curves, 1.0, 2.0, 2.0) > 0) return "ribs touch";
  return {};
}

}  // namespace

PhantomLayout ribcage_phantom_layout(const RibcagePhantomOptions& o, const RunContext&) {
  const Geometry g = detail::scaled_grid(kDims1, kSpacing1, o.scale);
  if (o.ribs < 2 || o.ribs > 26 || o.ribs % 2 != 0) {
    throw InputError("ribcage phantom ribs must be even and within 2..26, not " + std::to_string(o.ribs));
  }
  if (!(o.noise_hu >= 0)) throw InputError("ribcage phantom noise_hu must be >= 0");
  const double step = std::min(0.25, 0.5 * g.min_spacing_mm());
  Layout L;
  std::string failure = "none";
  for (uint32_t attempt = 0; attempt < 64 && !failure.empty(); ++attempt) {
    PhantomRng rng(uint64_t{o.seed} * 0x100000001B3ull + attempt * 0x9E3779B97F4A7C15ull + 0x21Bull);
    L = draw_ribcage(o, rng, step);
    failure = check_ribcage(L, g);
    if (std::getenv("SKELNAV_PHANTOM_DEBUG")) std::fprintf(stderr, "ribcage attempt %u: %s\n", attempt, failure.c_str());
  }
  if (!failure.empty()) {
    throw InputError("could not lay out a ribcage for seed " + std::to_string(o.seed) + " (" + failure +
                     "); try another seed or fewer ribs");
  }
  PhantomTruth truth;
  truth.curves.push_back(L.spine);
  for (PhantomCurve& rib : L.ribs) truth.curves.push_back(std::move(rib));
  detail::fill_truth_ends(truth);

  const float h = detail::partial_volume_half_width_mm(g);
  detail::PhantomPainter painter;
  painter.grid = g;
  painter.tubes = std::make_shared<const detail::TubeRaster>(truth.curves, 2.0 * h, g);

  // --- HU model: body per (i, j); lungs per slice from the chest shape at that height ---
  const int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  std::vector<float> body(static_cast<size_t>(nx * ny));
  for (int64_t j = 0; j < ny; ++j) {
    for (int64_t i = 0; i < nx; ++i) {
      const Vec3 p = g.index_to_mm({static_cast<double>(i), static_cast<double>(j), 0});
      const double rho = std::hypot(p.x / kBodyA, (p.y - kBodyY) / kBodyB);
      float v = -1000.f;
      if (rho <= 1) v = rho > 1 - kSkin / kBodyB ? 40.f : rho > 1 - (kSkin + kFat) / kBodyB ? -100.f : 40.f;
      body[static_cast<size_t>(i + nx * j)] = v;
    }
  }
  struct SliceLung {
    bool any = false;
    double a = 0, b = 0, cy = 0;
  };
  std::vector<SliceLung> lung(static_cast<size_t>(nz));
  for (int64_t k = 0; k < nz; ++k) {
    const double z = g.index_to_mm({0, 0, static_cast<double>(k)}).z;
    if (z < kTopRibZ - kRibSpan - 10 || z > kTopRibZ + 12) continue;
    // The ribs slope down to the front by drop_mm: the chest at height z is shaped by
    // the rib levels whose heads lie between z and z + drop.
    const double t = std::clamp((kTopRibZ + 0.5 * L.drop_mm - z) / kRibSpan, 0.0, 1.0);
    const double a = chest_a(t), b = chest_b(t);
    lung[static_cast<size_t>(k)] = {true, 0.72 * a, 0.72 * b, spine_y(z) + 10 - b};
  }
  auto voxel_hu = [body = std::move(body), lung = std::move(lung), g, nx, h](int64_t i, int64_t j, int64_t k,
                                                                             float sd) {
    float bg = body[static_cast<size_t>(i + nx * j)];
    const SliceLung& s = lung[static_cast<size_t>(k)];
    if (s.any && bg == 40.f) {
      const Vec3 p = g.index_to_mm({static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)});
      const double q = std::hypot(p.x / s.a, (p.y - s.cy) / s.b);
      if (q < 1 && std::abs(p.x) > 28) bg = -850.f;  // lungs, apart from the mediastinum
    }
    if (!(sd < 2 * h)) return bg;
    // Bone: cortical shell (~900 HU) over cancellous bone (~450 HU), blended into the background.
    const float inner = 450.f + 450.f * detail::smooth_step(sd + 1.5f, h);
    return inner + (bg - inner) * detail::smooth_step(sd, h);
  };
  painter.hu = detail::hu_by_voxel(std::move(voxel_hu));
  painter.noise_hu = o.noise_hu;
  painter.noise_seed = o.seed ^ 0x21Bu;
  return detail::painted_layout("ribcage", o.seed, o.scale, std::move(truth), std::move(painter));
}

Phantom make_ribcage_phantom(const RibcagePhantomOptions& o, const RunContext& ctx) {
  return paint_phantom(ribcage_phantom_layout(o, ctx), ctx);
}

}  // namespace skelnav
