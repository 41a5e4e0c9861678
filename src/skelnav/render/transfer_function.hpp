#pragma once
// 1-D transfer functions: colour and opacity as functions of the scan value (HU for CT),
// piecewise linear between control points, plus the Phong material of the surface.
// Presets for virtual endoscopy (paper §4: "volume rendering ... opaque wall" and the
// electronic biopsy's translucent wall).
//
// Opacity convention (as VTK's "scalar opacity unit distance"): a control point's opacity is
// the opacity of a slab `unit_distance_mm` thick. A ray sample of length dt_mm gets
//   alpha = 1 - (1 - opacity)^(dt_mm / unit_distance_mm)   (opacity correction for the step).

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace skelnav {

/// One control point: at value `hu`, colour (r, g, b in [0, 1]) and opacity in [0, 1].
struct TransferPoint {
  float hu = 0;
  float r = 0, g = 0, b = 0;
  float opacity = 0;
};

/// Phong material (headlight): colour = tf_colour * (ambient + diffuse * |n.l|) + specular * (n.h)^shininess
/// at a surface, weighted by s = min(1, |gradient| / surface_gradient_hu_mm) against the unshaded
/// tf_colour * (ambient + diffuse): tissue interfaces (hundreds of HU per mm) are fully shaded,
/// homogeneous tissue, whose gradient is noise (a few tens of HU per mm), hardly at all.
struct PhongMaterial {
  float ambient = 0.25f;
  float diffuse = 0.75f;
  float specular = 0.25f;
  float shininess = 24.0f;
  float surface_gradient_hu_mm = 100.0f;  // 0: shade every sample fully
};

enum class TransferPreset { endoluminal, biopsy, bone, soft };

/// A transfer function with a lookup table over [hu_min, hu_max] (values outside clamp to the
/// end points). Build with make_transfer_function; plain data, copyable, thread safe to read.
struct TransferFunction {
  std::vector<TransferPoint> points;  // sorted by hu, at least one
  PhongMaterial material;
  float unit_distance_mm = 1.0f;
  // Lookup table (filled by make_transfer_function): kTableSize entries, linear in hu.
  static constexpr int kTableSize = 4096;
  float hu_min = 0, hu_max = 1;
  std::vector<std::array<float, 4>> table;  // r, g, b, opacity (per unit distance)
  /// Lowest value with opacity > 0 (+inf when fully transparent); values below are empty space.
  float first_opaque_hu = 0;

  /// r, g, b, opacity at a value (table lookup, nearest entry). Thread safe.
  const std::array<float, 4>& at(float hu) const {
    float t = (hu - hu_min) * table_scale;
    t = t < 0 ? 0 : (t > kTableSize - 1 ? kTableSize - 1 : t);
    return table[static_cast<size_t>(t + 0.5f)];
  }
  float table_scale = 0;  // (kTableSize - 1) / (hu_max - hu_min)
  // The material's specular term, specular * x^shininess, at x = i / (kSpecularTableSize - 1)
  // (filled by make_transfer_function: a renderer reads it per shaded sample; built per frame,
  // its 1024 powers were a serial step before the frame's threads start).
  static constexpr int kSpecularTableSize = 1024;
  std::vector<float> specular_table;
};

/// Builds the function from control points (any order; sorted by hu, equal hu keep their order).
/// Throws InputError when there are no points, a value is not finite, a colour or opacity lies
/// outside [0, 1], or unit_distance_mm <= 0.
TransferFunction make_transfer_function(std::vector<TransferPoint> points, const PhongMaterial& material = {},
                                        float unit_distance_mm = 1.0f);

/// The presets (CT, HU):
///  endoluminal: air transparent, the mucosa an opaque pink-orange wall at the air/tissue
///               transition (about -600..-300 HU), like optical colonoscopy;
///  biopsy:      the wall translucent (low opacity), soft tissue faintly red, vessels with
///               contrast and bone brighter and more opaque: shows what lies behind the wall;
///  bone:        only bone (> ~200 HU), ivory and opaque;
///  soft:        fat and soft tissue (-150..+200 HU) translucent, bone opaque.
TransferFunction preset_transfer_function(TransferPreset preset);

/// "endoluminal" | "biopsy" | "bone" | "soft"; throws InputError listing the names otherwise.
TransferPreset parse_transfer_preset(std::string_view name);
std::string_view transfer_preset_name(TransferPreset preset);

}  // namespace skelnav
