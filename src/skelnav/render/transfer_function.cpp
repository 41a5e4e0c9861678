#include "skelnav/render/transfer_function.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"

namespace skelnav {
namespace {

bool in_unit(float v) { return std::isfinite(v) && v >= 0.0f && v <= 1.0f; }

// Piecewise-linear value of the sorted control points at hu (clamped at the ends).
std::array<float, 4> evaluate(const std::vector<TransferPoint>& p, double hu) {
  auto rgba = [](const TransferPoint& q) { return std::array<float, 4>{q.r, q.g, q.b, q.opacity}; };
  if (hu <= p.front().hu) return rgba(p.front());
  if (hu >= p.back().hu) return rgba(p.back());
  size_t hi = 1;
  while (hi < p.size() && p[hi].hu < hu) ++hi;
  const TransferPoint& a = p[hi - 1];
  const TransferPoint& b = p[hi];
  const double span = static_cast<double>(b.hu) - a.hu;
  const double t = span > 0 ? (hu - a.hu) / span : 1.0;
  const auto ca = rgba(a), cb = rgba(b);
  std::array<float, 4> out{};
  for (int c = 0; c < 4; ++c) out[c] = static_cast<float>(ca[c] + t * (cb[c] - ca[c]));
  return out;
}

}  // namespace

TransferFunction make_transfer_function(std::vector<TransferPoint> points, const PhongMaterial& material,
                                        float unit_distance_mm) {
  if (points.empty()) throw InputError("a transfer function needs at least one control point (hu, r, g, b, opacity)");
  if (!(std::isfinite(unit_distance_mm) && unit_distance_mm > 0)) {
    throw InputError("transfer function unit distance " + number_text(unit_distance_mm) +
                     " mm must be a positive number");
  }
  for (const TransferPoint& q : points) {
    if (!std::isfinite(q.hu)) throw InputError("transfer function control point with a non-finite value");
    if (!in_unit(q.r) || !in_unit(q.g) || !in_unit(q.b) || !in_unit(q.opacity)) {
      throw InputError("transfer function control point at " + number_text(q.hu) +
                       " HU has a colour or opacity outside [0, 1]");
    }
  }
  std::stable_sort(points.begin(), points.end(),
                   [](const TransferPoint& a, const TransferPoint& b) { return a.hu < b.hu; });
  TransferFunction tf;
  tf.points = std::move(points);
  tf.material = material;
  tf.unit_distance_mm = unit_distance_mm;
  tf.hu_min = tf.points.front().hu;
  tf.hu_max = tf.points.back().hu;
  if (!(tf.hu_max > tf.hu_min)) tf.hu_max = tf.hu_min + 1.0f;
  tf.table_scale = static_cast<float>((TransferFunction::kTableSize - 1) / (static_cast<double>(tf.hu_max) - tf.hu_min));
  tf.table.resize(TransferFunction::kTableSize);
  for (int i = 0; i < TransferFunction::kTableSize; ++i) {
    const double hu = tf.hu_min + (static_cast<double>(tf.hu_max) - tf.hu_min) * i / (TransferFunction::kTableSize - 1);
    tf.table[static_cast<size_t>(i)] = evaluate(tf.points, hu);
  }
  tf.specular_table.resize(TransferFunction::kSpecularTableSize);
  for (int i = 0; i < TransferFunction::kSpecularTableSize; ++i)
    tf.specular_table[static_cast<size_t>(i)] = static_cast<float>(
        material.specular * std::pow(static_cast<double>(i) / (TransferFunction::kSpecularTableSize - 1),
                                     static_cast<double>(material.shininess)));
  // Lowest value that reads as non-transparent through the table.
  tf.first_opaque_hu = std::numeric_limits<float>::infinity();
  for (int i = 0; i < TransferFunction::kTableSize; ++i) {
    if (tf.table[static_cast<size_t>(i)][3] > 0) {
      tf.first_opaque_hu = i == 0 ? -std::numeric_limits<float>::infinity()
                                  : tf.hu_min + (i - 0.5f) / tf.table_scale;
      break;
    }
  }
  return tf;
}

TransferFunction preset_transfer_function(TransferPreset preset) {
  switch (preset) {
    case TransferPreset::endoluminal:
      // Air transparent; the mucosa at the air/tissue transition an opaque pink-orange, a
      // little deeper red for denser tissue (the look of optical colonoscopy).
      return make_transfer_function({{-1024, 0.0f, 0.0f, 0.0f, 0.0f},
                                     {-650, 0.95f, 0.62f, 0.55f, 0.0f},
                                     {-500, 0.93f, 0.58f, 0.50f, 0.6f},
                                     {-350, 0.88f, 0.50f, 0.42f, 1.0f},
                                     {100, 0.80f, 0.38f, 0.32f, 1.0f},
                                     {3000, 0.95f, 0.92f, 0.85f, 1.0f}},
                                    {0.22f, 0.78f, 0.30f, 28.0f}, 1.0f);
    case TransferPreset::biopsy:
      // The wall translucent; soft tissue faint; contrast-filled vessels and bone bright and
      // more opaque: what lies behind the wall shows through (electronic biopsy).
      return make_transfer_function({{-1024, 0.0f, 0.0f, 0.0f, 0.0f},
                                     {-650, 0.95f, 0.70f, 0.62f, 0.0f},
                                     {-450, 0.95f, 0.70f, 0.62f, 0.15f},
                                     {-200, 0.95f, 0.85f, 0.55f, 0.005f},
                                     {40, 0.85f, 0.30f, 0.28f, 0.01f},
                                     {150, 0.95f, 0.20f, 0.15f, 0.25f},
                                     {400, 1.00f, 0.95f, 0.85f, 0.6f},
                                     {3000, 1.00f, 1.00f, 1.00f, 0.9f}},
                                    {0.35f, 0.65f, 0.20f, 16.0f}, 1.0f);
    case TransferPreset::bone:
      return make_transfer_function({{-1024, 0.0f, 0.0f, 0.0f, 0.0f},
                                     {150, 0.90f, 0.82f, 0.70f, 0.0f},
                                     {300, 0.95f, 0.90f, 0.80f, 0.6f},
                                     {700, 1.00f, 0.98f, 0.92f, 1.0f},
                                     {3000, 1.00f, 1.00f, 1.00f, 1.0f}},
                                    {0.20f, 0.80f, 0.35f, 32.0f}, 1.0f);
    case TransferPreset::soft:
      return make_transfer_function({{-1024, 0.0f, 0.0f, 0.0f, 0.0f},
                                     {-200, 0.90f, 0.80f, 0.50f, 0.0f},
                                     {-80, 0.90f, 0.80f, 0.50f, 0.02f},
                                     {20, 0.85f, 0.40f, 0.35f, 0.06f},
                                     {120, 0.90f, 0.35f, 0.30f, 0.12f},
                                     {250, 0.95f, 0.92f, 0.85f, 0.7f},
                                     {3000, 1.00f, 1.00f, 1.00f, 1.0f}},
                                    {0.30f, 0.70f, 0.25f, 20.0f}, 1.0f);
  }
  throw InputError("unknown transfer function preset");
}

TransferPreset parse_transfer_preset(std::string_view name) {
  for (TransferPreset p :
       {TransferPreset::endoluminal, TransferPreset::biopsy, TransferPreset::bone, TransferPreset::soft}) {
    if (name == transfer_preset_name(p)) return p;
  }
  throw InputError("unknown transfer function preset '" + std::string(name) +
                   "'; choose one of: endoluminal, biopsy, bone, soft");
}

std::string_view transfer_preset_name(TransferPreset preset) {
  switch (preset) {
    case TransferPreset::endoluminal: return "endoluminal";
    case TransferPreset::biopsy: return "biopsy";
    case TransferPreset::bone: return "bone";
    case TransferPreset::soft: return "soft";
  }
  return "?";
}

}  // namespace skelnav
