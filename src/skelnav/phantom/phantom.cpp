// Shared parts of the phantom API: curve length, layouts by name, painting a whole phantom,
// truth JSON.

#include "skelnav/phantom/phantom.hpp"

#include <cinttypes>
#include <cstdio>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/phantom/phantom_detail.hpp"

namespace skelnav {

double PhantomCurve::length_mm() const {
  double total = 0;
  for (size_t i = 1; i < points_mm.size(); ++i) total += distance(points_mm[i - 1], points_mm[i]);
  return total;
}

Geometry phantom_grid(const std::string& kind, double scale) {
  if (kind == "colon") return detail::scaled_grid({512, 512, 361}, {0.7, 0.7, 1.0}, scale);
  if (kind == "tree") return detail::scaled_grid({256, 256, 256}, {1.0, 1.0, 1.0}, scale);
  if (kind == "ribcage") return detail::scaled_grid({512, 512, 247}, {0.7, 0.7, 1.25}, scale);
  throw InputError("unknown phantom kind '" + kind + "'; use one of: colon, tree, ribcage");
}

PhantomLayout phantom_layout(const std::string& kind, uint32_t seed, double scale, const RunContext& ctx) {
  if (kind == "colon") return colon_phantom_layout({.seed = seed, .scale = scale}, ctx);
  if (kind == "tree") return tree_phantom_layout({.seed = seed, .scale = scale}, ctx);
  if (kind == "ribcage") return ribcage_phantom_layout({.seed = seed, .scale = scale}, ctx);
  throw InputError("unknown phantom kind '" + kind + "'; use one of: colon, tree, ribcage");
}

Phantom make_phantom(const std::string& kind, uint32_t seed, double scale, const RunContext& ctx) {
  return paint_phantom(phantom_layout(kind, seed, scale, ctx), ctx);
}

Phantom paint_phantom(const PhantomLayout& layout, const RunContext& ctx) {
  Phantom ph;
  ph.kind = layout.kind;
  ph.seed = layout.seed;
  ph.scale = layout.scale;
  ph.truth = layout.truth;
  ph.ct = ScalarVolume(layout.grid, 0.f);
  ph.lumen = MaskVolume(layout.grid, 0);
  layout.paint(0, layout.grid.dims[2], ph.ct.voxels.data(), ph.lumen.voxels.data(), ctx);
  if (ctx.progress) ctx.report("phantom", 1.0);
  return ph;
}

namespace {

void append(std::string& out, const char* format, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, a);
  out += buf;
}

// A number with 4 decimals, without "-0.0000".
void num(std::string& out, double v) {
  if (v > -0.00005 && v < 0.00005) v = 0;
  append(out, "%.4f", v);
}

void vec(std::string& out, const Vec3& v) {
  out += '[';
  num(out, v.x);
  out += ',';
  num(out, v.y);
  out += ',';
  num(out, v.z);
  out += ']';
}

void vec_list(std::string& out, const std::vector<Vec3>& points) {
  out += '[';
  for (size_t i = 0; i < points.size(); ++i) {
    if (i) out += ',';
    vec(out, points[i]);
  }
  out += ']';
}

}  // namespace

std::string phantom_truth_json(const Phantom& phantom) {
  PhantomLayout layout;  // (what the JSON says of a layout; no painter needed)
  layout.kind = phantom.kind;
  layout.seed = phantom.seed;
  layout.scale = phantom.scale;
  layout.grid = phantom.ct.geometry;
  layout.truth = phantom.truth;
  int64_t lumen_voxels = 0;
  for (const uint8_t v : phantom.lumen.voxels) lumen_voxels += v != 0;
  return phantom_truth_json(layout, lumen_voxels);
}

std::string phantom_truth_json(const PhantomLayout& phantom, int64_t lumen_voxels) {
  const Geometry& g = phantom.grid;
  const auto to_ijk = [&](const std::vector<Vec3>& pts) {
    std::vector<Vec3> out;
    out.reserve(pts.size());
    for (const Vec3& p : pts) out.push_back(g.mm_to_index(p));
    return out;
  };
  std::string out;
  out += "{\n\"format\": \"skelnav-phantom-truth\", \"version\": 1,\n";
  out += "\"kind\": \"" + phantom.kind + "\", \"seed\": " + std::to_string(phantom.seed) + ", \"scale\": ";
  append(out, "%.6g", phantom.scale);
  out += ",\n\"volume\": {\"dims\": [" + std::to_string(g.dims[0]) + "," + std::to_string(g.dims[1]) + "," +
         std::to_string(g.dims[2]) + "], \"spacing\": ";
  out += '[';
  for (int a = 0; a < 3; ++a) {
    if (a) out += ',';
    append(out, "%.9g", g.spacing_mm[a]);
  }
  out += "], \"origin\": [";
  for (int a = 0; a < 3; ++a) {
    if (a) out += ',';
    append(out, "%.9g", g.origin_mm[a]);
  }
  out += "], \"direction\": [";
  for (int a = 0; a < 9; ++a) {
    if (a) out += ',';
    append(out, "%.9g", g.direction[static_cast<size_t>(a)]);
  }
  out += "]},\n\"lumen_voxels\": " + std::to_string(lumen_voxels) + ",\n";
  out += "\"source_mm\": ";
  vec(out, phantom.truth.source_mm);
  out += ", \"source_ijk\": ";
  vec(out, g.mm_to_index(phantom.truth.source_mm));
  out += ",\n\"end_mm\": ";
  vec(out, phantom.truth.end_mm);
  out += ", \"end_ijk\": ";
  vec(out, g.mm_to_index(phantom.truth.end_mm));
  out += ",\n\"tips_mm\": ";
  vec_list(out, phantom.truth.tips_mm);
  out += ",\n\"tips_ijk\": ";
  vec_list(out, to_ijk(phantom.truth.tips_mm));
  out += ",\n\"pockets_mm\": ";
  vec_list(out, phantom.truth.pockets_mm);
  out += ",\n\"pockets_ijk\": ";
  vec_list(out, to_ijk(phantom.truth.pockets_mm));
  out += ",\n\"pocket_radius_mm\": [";
  for (size_t i = 0; i < phantom.truth.pocket_radius_mm.size(); ++i) {
    if (i) out += ',';
    num(out, phantom.truth.pocket_radius_mm[i]);
  }
  out += ']';
  out += ",\n\"curves\": [\n";
  for (size_t c = 0; c < phantom.truth.curves.size(); ++c) {
    const PhantomCurve& curve = phantom.truth.curves[c];
    if (c) out += ",\n";
    out += "{\"id\": " + std::to_string(c) + ", \"level\": " + std::to_string(curve.level) + ", \"parent\": " +
           (curve.parent < 0 ? std::string("null") : std::to_string(curve.parent)) + ", \"length_mm\": ";
    num(out, curve.length_mm());
    out += ",\n \"xyz_mm\": ";
    vec_list(out, curve.points_mm);
    out += ",\n \"ijk\": ";
    vec_list(out, to_ijk(curve.points_mm));
    out += ",\n \"radius_mm\": [";
    for (size_t i = 0; i < curve.radius_mm.size(); ++i) {
      if (i) out += ',';
      num(out, curve.radius_mm[i]);
    }
    out += "]}";
  }
  out += "\n]\n}\n";
  return out;
}

}  // namespace skelnav
