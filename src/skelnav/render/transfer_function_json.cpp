#include "skelnav/render/transfer_function_json.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/core/json_document.hpp"
#include "skelnav/io/atomic_file.hpp"

namespace skelnav {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "skelnav-transfer-function";

float number(const json& object, const char* key, const std::string& where) {
  if (!object.contains(key)) throw InputError(where + " has no \"" + key + "\"");
  if (!object[key].is_number()) throw InputError(where + ": \"" + key + "\" must be a number");
  return object[key].get<float>();
}

TransferPoint point_from(const json& p, size_t index) {
  const std::string where = "point " + std::to_string(index);
  if (!p.is_object()) throw InputError(where + " must be an object {\"value\", \"rgb\", \"opacity\"}");
  TransferPoint q;
  q.hu = number(p, "value", where);
  if (!p.contains("rgb") || !p["rgb"].is_array() || p["rgb"].size() != 3)
    throw InputError(where + ": \"rgb\" must be an array of 3 numbers in [0, 1]");
  for (const json& c : p["rgb"])
    if (!c.is_number()) throw InputError(where + ": \"rgb\" must hold numbers");
  q.r = p["rgb"][0].get<float>();
  q.g = p["rgb"][1].get<float>();
  q.b = p["rgb"][2].get<float>();
  q.opacity = number(p, "opacity", where);
  return q;
}

PhongMaterial material_from(const json& m) {
  if (!m.is_object()) throw InputError("\"material\" must be an object");
  PhongMaterial out;
  auto field = [&](const char* key, float& value) {
    if (!m.contains(key)) return;
    value = number(m, key, "\"material\"");
    if (!(std::isfinite(value) && value >= 0)) throw InputError("\"material\": \"" + std::string(key) + "\" must be >= 0");
  };
  field("ambient", out.ambient);
  field("diffuse", out.diffuse);
  field("specular", out.specular);
  field("shininess", out.shininess);
  field("surface_gradient_per_mm", out.surface_gradient_hu_mm);
  // A misspelt key would leave its default in place unnoticed.
  for (const auto& [key, value] : m.items())
    if (key != "ambient" && key != "diffuse" && key != "specular" && key != "shininess" &&
        key != "surface_gradient_per_mm")
      throw InputError("\"material\" has an unknown key \"" + key +
                       "\" (known: ambient, diffuse, specular, shininess, surface_gradient_per_mm)");
  return out;
}

// The shortest decimal that reads back as the same float (0.22, not 0.2199999988079071): the
// file is meant to be edited by hand.
double tidy(float v) {
  char text[32];
  for (int digits = 6; digits < 9; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, static_cast<double>(v));
    if (std::strtof(text, nullptr) == v) return std::strtod(text, nullptr);
  }
  std::snprintf(text, sizeof text, "%.9g", static_cast<double>(v));
  return std::strtod(text, nullptr);
}

}  // namespace

TransferFunction read_transfer_function_json(const std::filesystem::path& path) {
  const std::string hint = "; write one to start from with `skelnav transfer endoluminal -o FILE.tf.json`";
  const json doc = read_json_file(path, "transfer function file", hint.substr(2));
  if (!doc.is_object() || !doc.contains("format") || doc["format"] != kFormat)
    throw InputError(path.string() + " is not a skelnav transfer function (\"format\" is not \"" + kFormat + "\")" + hint);
  if (!doc.contains("version") || doc["version"] != 1)
    throw InputError(path.string() + " has transfer function format version " +
                     (doc.contains("version") ? json_excerpt(doc.at("version")) : std::string("(none)")) +
                     "; this skelnav reads version 1");
  try {
    if (!doc.contains("points") || !doc["points"].is_array() || doc["points"].empty())
      throw InputError("\"points\" must be a non-empty array");
    std::vector<TransferPoint> points;
    for (size_t i = 0; i < doc["points"].size(); ++i) points.push_back(point_from(doc["points"][i], i));
    const PhongMaterial material = doc.contains("material") ? material_from(doc["material"]) : PhongMaterial{};
    const float unit_distance_mm = doc.contains("unit_distance_mm") ? number(doc, "unit_distance_mm", "the file") : 1.0f;
    return make_transfer_function(std::move(points), material, unit_distance_mm);
  } catch (const InputError& e) {
    throw InputError(path.string() + " is not a valid transfer function: " + e.what());
  } catch (const json::exception& e) {
    throw InputError(path.string() + " is not a valid transfer function: " + e.what());
  }
}

void write_transfer_function_json(const TransferFunction& tf, const std::filesystem::path& path) {
  // Written in the order of the format's description (transfer_function_json.hpp).
  nlohmann::ordered_json points = nlohmann::ordered_json::array();
  for (const TransferPoint& p : tf.points)
    points.push_back({{"value", tidy(p.hu)}, {"rgb", {tidy(p.r), tidy(p.g), tidy(p.b)}}, {"opacity", tidy(p.opacity)}});
  const PhongMaterial& m = tf.material;
  const nlohmann::ordered_json doc = {{"format", kFormat},
                                      {"version", 1},
                                      {"points", points},
                                      {"material",
                                       {{"ambient", tidy(m.ambient)},
                                        {"diffuse", tidy(m.diffuse)},
                                        {"specular", tidy(m.specular)},
                                        {"shininess", tidy(m.shininess)},
                                        {"surface_gradient_per_mm", tidy(m.surface_gradient_hu_mm)}}},
                                      {"unit_distance_mm", tidy(tf.unit_distance_mm)}};
  write_file_atomically(path, [&](const std::filesystem::path& temporary) {
    std::ofstream out(temporary);
    out << doc.dump(2) << "\n";
    if (!out) throw InputError("cannot write " + path.string() + ": check the folder exists and is writable");
  });
}

}  // namespace skelnav
