#include "skelnav/camera/pose_file.hpp"

#include <nlohmann/json.hpp>

#include "skelnav/core/error.hpp"
#include "skelnav/core/json_document.hpp"

namespace skelnav {
namespace {

Vec3 json_vec3(const nlohmann::json& j, const std::string& key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3)
    throw InputError(where + ": \"" + key + "\" must be an array of 3 numbers");
  Vec3 v;
  for (int a = 0; a < 3; ++a) {
    if (!j[key][a].is_number()) throw InputError(where + ": \"" + key + "\" must hold numbers");
    v[a] = j[key][a].get<double>();
  }
  return v;
}

}  // namespace

CameraPose read_pose_file(const std::string& path, int frame) {
  // (Strict: text after the JSON value is an error, unlike `in >> doc`.)
  nlohmann::json doc = read_json_file(path, "pose file");
  if (!doc.is_object())
    throw InputError("pose file " + path + " holds no JSON object; expected one pose or the poses of `skelnav navigate`");
  std::string where = path;
  // A field of view that is not a number would otherwise fall back to 90 degrees unnoticed.
  auto fov_of = [&](const nlohmann::json& j, double fallback, const std::string& at) {
    if (!j.contains("fov_deg")) return fallback;
    if (!j["fov_deg"].is_number()) throw InputError(at + ": \"fov_deg\" must be a number (degrees)");
    return j["fov_deg"].get<double>();
  };
  const double fov = fov_of(doc, 90, path);
  if (doc.contains("frames")) {
    if (!doc["frames"].is_array() || doc["frames"].empty()) throw InputError(path + ": \"frames\" is empty");
    const int n = static_cast<int>(doc["frames"].size());
    if (frame < 0) frame = 0;
    if (frame >= n) throw InputError("--frame " + std::to_string(frame) + ": " + path + " has " + std::to_string(n) + " frames (0.." + std::to_string(n - 1) + ")");
    where = path + " frames[" + std::to_string(frame) + "]";
    nlohmann::json one = doc["frames"][static_cast<size_t>(frame)];
    doc = std::move(one);
    if (!doc.is_object()) throw InputError(where + " is not a JSON object");
  } else if (frame >= 0) {
    throw InputError("--frame is for poses files with a \"frames\" list; " + path + " holds one pose");
  }
  CameraPose pose;
  pose.position_mm = json_vec3(doc, "position_mm", where);
  pose.view = json_vec3(doc, "view", where);
  pose.up = doc.contains("up") ? json_vec3(doc, "up", where) : Vec3{0, -1, 0};
  pose.fov_deg = fov_of(doc, fov, where);
  return pose;
}

}  // namespace skelnav
