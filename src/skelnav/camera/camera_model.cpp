// The dual-mode camera of camera_model.hpp.
// Sections: small vector helpers · parameters · frames and levelling · safe moves ·
// manual step (Eq. 1-8) · automatic step (joining, climbing, on the path) · public API.

#include "skelnav/camera/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <string>
#include <vector>

#include "skelnav/camera/rotation_minimizing_frame.hpp"
#include "skelnav/camera/segment_clearance.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/core/region_field.hpp"

namespace skelnav {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// ---------------------------------------------------------------- vector helpers

/// Rotation of v about unit axis by angle (Rodrigues).
Vec3 rotate_about(const Vec3& v, const Vec3& axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return v * c + cross(axis, v) * s + axis * (dot(axis, v) * (1 - c));
}

/// Unit vector orthogonal to unit t, as close to v as possible; `fallback` when v is along t.
Vec3 orthogonal_part(const Vec3& t, const Vec3& v, const Vec3& fallback) {
  Vec3 r = v - t * dot(t, v);
  if (norm(r) < 1e-9) r = fallback - t * dot(t, fallback);
  if (norm(r) < 1e-9) {
    const Vec3 axis = std::fabs(t.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    r = axis - t * dot(t, axis);
  }
  return normalized(r);
}

/// 1 - exp(-dt / tau): the fraction of the way an exponential smoother moves in one step.
double smoothing_fraction(double dt, double tau) { return tau > 0 ? 1.0 - std::exp(-dt / tau) : 1.0; }

/// Turns unit v toward unit target by `fraction` of the angle between them (spherical), by
/// at most max_angle; about `spin_axis` when they are opposite.
Vec3 turn_toward(const Vec3& v, const Vec3& target, double fraction, double max_angle, const Vec3& spin_axis) {
  const double c = std::clamp(dot(v, target), -1.0, 1.0);
  const double angle = std::acos(c);
  if (angle < 1e-12) return target;
  Vec3 axis = cross(v, target);
  if (norm(axis) < 1e-9) axis = spin_axis;
  axis = normalized(axis);
  return normalized(rotate_about(v, axis, std::min(angle * fraction, max_angle)));
}

// ---------------------------------------------------------------- parameters

double min_spacing(const CameraWorld& world) {
  const double s = world.region.scan_geometry().min_spacing_mm();
  return s > 0 ? s : 1.0;
}

/// +1 when "toward the source" is increasing arc, else -1.
double toward_source_sign(const FlightPath& path) {
  if (path.dfs_mm.size() < 2) return 1.0;
  return path.dfs_mm.back() <= path.dfs_mm.front() ? 1.0 : -1.0;
}

double arc_sign(const FlightPath& path, PathDirection direction) {
  const double s = toward_source_sign(path);
  return direction == PathDirection::toward_source ? s : -s;
}

double max_manual_speed(const CameraParams& p) {
  return p.user_force_mm_s2 > 0 ? 2.0 * p.user_force_mm_s2 / p.viscosity_per_s : 2.0 * p.fly_speed_mm_s;
}

int64_t look_update_steps(const CameraParams& p) {
  return std::max<int64_t>(1, std::llround(p.look_update_s / p.time_step_s));
}

// ---------------------------------------------------------------- frames and levelling

Vec3 eq5_view(const CameraState& s) {
  const double ca = std::cos(s.yaw_rad), sa = std::sin(s.yaw_rad), cb = std::cos(s.pitch_rad),
               sb = std::sin(s.pitch_rad);
  return normalized(s.frame_forward * (cb * ca) + s.frame_left * (cb * sa) + s.frame_up * sb);
}

Vec3 eq5_up(const CameraState& s) {
  const double ca = std::cos(s.yaw_rad), sa = std::sin(s.yaw_rad), cb = std::cos(s.pitch_rad),
               sb = std::sin(s.pitch_rad);
  return normalized(s.frame_forward * (-sb * ca) + s.frame_left * (-sb * sa) + s.frame_up * cb);
}

/// Reference frame on the current pose: a = b = 0, view and up unchanged.
void rebase_on_pose(CameraState& s) {
  s.frame_forward = s.view;
  s.frame_up = orthogonal_part(s.view, s.up, s.frame_up);
  s.frame_left = normalized(cross(s.frame_up, s.frame_forward));
  s.up = s.frame_up;
  s.yaw_rad = 0;
  s.pitch_rad = 0;
}

/// Level frame for view v: vertical = params.vertical made orthogonal to the horizontal
/// forward; pitch = elevation of v. Re-based on the pose when too steep.
void set_level_frame(CameraState& s, const Vec3& view, const CameraParams& p) {
  const Vec3 g = normalized(p.vertical);
  s.view = normalized(view);
  const double elevation = std::asin(std::clamp(dot(s.view, g), -1.0, 1.0));
  if (std::fabs(elevation) <= p.rebase_pitch_deg * kDeg) {
    s.frame_up = g;
    s.frame_forward = orthogonal_part(g, s.view, Vec3{1, 0, 0});
    s.frame_left = normalized(cross(s.frame_up, s.frame_forward));
    s.yaw_rad = 0;
    s.pitch_rad = elevation;
    s.view = eq5_view(s);
    s.up = eq5_up(s);
  } else {
    s.up = orthogonal_part(s.view, g, Vec3{0, 0, 1});
    rebase_on_pose(s);
  }
}

/// Signed angle about unit v from unit a to unit b (both orthogonal to v).
double angle_about(const Vec3& v, const Vec3& a, const Vec3& b) {
  return std::atan2(dot(cross(a, b), v), std::clamp(dot(a, b), -1.0, 1.0));
}

/// The roll (about the view) that would make `up` level with params.vertical; 0 when the
/// view is within 25 degrees of the vertical (no meaningful horizon there) or levelling is off.
double level_roll(const Vec3& view, const Vec3& up, const CameraParams& p) {
  if (!(p.level_time_s > 0)) return 0.0;
  const Vec3 g = normalized(p.vertical);
  if (std::fabs(dot(view, g)) > std::cos(25.0 * kDeg)) return 0.0;
  const Vec3 level_up = orthogonal_part(view, g, up);
  return angle_about(view, up, level_up);
}

// ---------------------------------------------------------------- safe moves

struct Resolved {
  ResolvedCameraParams r;
  double gradient_h_mm = 0;
  double spacing_mm = 1;
};

Resolved resolve(const CameraWorld& world, const CameraParams& p) {
  Resolved out;
  out.r = resolve_camera_params(world, p);
  out.spacing_mm = min_spacing(world);
  out.gradient_h_mm = 0.25 * out.spacing_mm;
  return out;
}

double dfb_at(const CameraWorld& world, const Vec3& x) {
  return sample_region_field_mm(world.region, world.dfb_mm, x, 0.0f);
}

/// The threshold a move from x must respect: the margin, or (when the camera is already
/// closer than the margin) its current DFB, so it may only move to points no closer.
double move_threshold(const CameraWorld& world, const Vec3& x, double margin_mm) {
  const double f = dfb_at(world, x);
  return std::min(margin_mm, f);
}

/// Moves state.position_mm toward `to` as far as is clear; returns true when it got there.
bool move_safely(CameraState& s, const Vec3& to, const CameraWorld& world, double margin_mm) {
  if (!is_finite(to)) return false;
  const double threshold = move_threshold(world, s.position_mm, margin_mm);
  const double t = clear_fraction(world.region, world.dfb_mm, s.position_mm, to, threshold);
  if (t >= 1.0) {
    s.position_mm = to;
    return true;
  }
  s.position_mm = s.position_mm + (to - s.position_mm) * t;
  return false;
}

// ---------------------------------------------------------------- manual step (Eq. 1-8)

double shaped_cursor(double c, double dead_zone) {
  if (!std::isfinite(c)) return 0.0;
  c = std::clamp(c, -1.0, 1.0);
  const double a = std::fabs(c);
  if (a <= dead_zone) return 0.0;
  return std::copysign((a - dead_zone) / (1.0 - dead_zone), c);
}

void manual_step(CameraState& s, const CameraInput& in, const CameraWorld& world, const CameraParams& p,
                 const Resolved& res) {
  const double dt = p.time_step_s;
  // Rotation (Eq. 3, 4 with damping opposing the motion; Eq. 6, 7 semi-implicit).
  const double tau_yaw = -p.yaw_torque_rad_s2 * shaped_cursor(in.cursor_x, p.cursor_dead_zone);
  const double tau_pitch = p.pitch_torque_rad_s2 * shaped_cursor(in.cursor_y, p.cursor_dead_zone);
  s.yaw_momentum_rad_s += dt * (tau_yaw - p.yaw_damping_per_s * s.yaw_momentum_rad_s);
  s.pitch_momentum_rad_s += dt * (tau_pitch - p.pitch_damping_per_s * s.pitch_momentum_rad_s);
  s.yaw_rad += s.yaw_momentum_rad_s * dt;
  s.pitch_rad += s.pitch_momentum_rad_s * dt;
  if (s.yaw_rad > kPi) s.yaw_rad -= 2 * kPi;
  if (s.yaw_rad < -kPi) s.yaw_rad += 2 * kPi;
  const Vec3 old_view = s.view;
  s.view = eq5_view(s);
  s.up = eq5_up(s);
  if (std::fabs(s.pitch_rad) > p.rebase_pitch_deg * kDeg) rebase_on_pose(s);
  // Roll the frame about the view back toward level (V and a, b unchanged).
  const double roll = level_roll(s.view, s.up, p) * smoothing_fraction(dt, p.level_time_s);
  if (roll != 0.0) {
    s.frame_forward = normalized(rotate_about(s.frame_forward, s.view, roll));
    s.frame_left = normalized(rotate_about(s.frame_left, s.view, roll));
    s.frame_up = normalized(rotate_about(s.frame_up, s.view, roll));
    s.up = eq5_up(s);
  }

  // Translation (Eq. 1), constrained to the new view (Eq. 8).
  double u = dot(s.momentum_mm_s, old_view);
  double force = 0, damping = p.viscosity_per_s;
  if (in.stop) {
    damping += p.stop_brake_per_s;
  } else {
    if (in.forward) force += p.user_force_mm_s2;
    if (in.backward) force -= p.user_force_mm_s2;
  }
  double repulsion = 0;
  const double f = dfb_at(world, s.position_mm);
  if (f < res.r.rho_mm) {
    const Vec3 grad_dfb = region_field_gradient_mm(world.region, world.dfb_mm, s.position_mm, res.gradient_h_mm);
    const double dD = repulsion_potential_derivative(std::max(f, 1e-3 * res.spacing_mm), res.r.rho_mm,
                                                     res.r.cs_mm2_s2);
    repulsion = dD * dot(grad_dfb, s.view);   // (grad D) . V
  }
  u += dt * (force - damping * u - repulsion);
  const double vmax = max_manual_speed(p);
  u = std::clamp(u, -vmax, vmax);
  if (!std::isfinite(u)) u = 0;
  const Vec3 target = s.position_mm + s.view * (u * dt);
  if (u != 0 && !move_safely(s, target, world, res.r.margin_mm)) {
    u = -p.bounce_restitution * u;
    ++s.bounces;
  }
  s.momentum_mm_s = s.view * u;
}

// ---------------------------------------------------------------- automatic step

/// Nearest path sample whose straight segment from the camera is clear (at the move
/// threshold); -1 when none of the nearest `max_candidates` is.
int64_t nearest_visible_sample(const CameraState& s, const CameraWorld& world, double margin_mm,
                               size_t max_candidates = 96) {
  const auto& pts = world.path.points_mm;
  std::vector<std::pair<double, int64_t>> order(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const Vec3 d = pts[i] - s.position_mm;
    order[i] = {dot(d, d), static_cast<int64_t>(i)};
  }
  const size_t n = std::min(max_candidates, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n), order.end());
  const double threshold = move_threshold(world, s.position_mm, margin_mm);
  for (size_t c = 0; c < n; ++c) {
    const Vec3& q = pts[static_cast<size_t>(order[c].second)];
    if (segment_is_clear(world.region, world.dfb_mm, s.position_mm, q, threshold)) return order[c].second;
  }
  return -1;
}

/// The region voxel of the cell around x nearest to x (-1 when none of the 8 is in the region).
int64_t voxel_near(const Region& region, const Vec3& x_mm) {
  const Vec3 b = region.box_geometry().mm_to_index(x_mm);
  if (!is_finite(b)) return -1;
  const auto i0 = static_cast<int64_t>(std::floor(b.x)), j0 = static_cast<int64_t>(std::floor(b.y)),
             k0 = static_cast<int64_t>(std::floor(b.z));
  int64_t best = -1;
  double best_d = 1e300;
  for (int c = 0; c < 8; ++c) {
    const int64_t r = region.region_index_box_ijk(i0 + (c & 1), j0 + ((c >> 1) & 1), k0 + ((c >> 2) & 1));
    if (r < 0) continue;
    const double d = distance(region.mm_of(r), x_mm);
    if (d < best_d) best_d = d, best = r;
  }
  return best;
}

/// Minimum-cost voxel route (26-neighbours, cost = step length / DFB) from the camera's
/// voxel to the voxel of a path sample; ends with that sample's point. Sets arc_out to the
/// sample's arc. Empty when no route exists.
std::vector<Vec3> route_to_path(const CameraState& s, const CameraWorld& world, double& arc_out) {
  const Region& region = world.region;
  const FlightPath& path = world.path;
  const int64_t start = voxel_near(region, s.position_mm);
  if (start < 0 || path.points_mm.empty()) return {};
  std::vector<std::pair<int64_t, int64_t>> targets;   // (region index, sample index)
  for (size_t i = 0; i < path.points_mm.size(); ++i) {
    const int64_t r = voxel_near(region, path.points_mm[i]);
    if (r >= 0) targets.push_back({r, static_cast<int64_t>(i)});
  }
  std::sort(targets.begin(), targets.end());
  const auto target_sample = [&](int64_t r) -> int64_t {
    auto it = std::lower_bound(targets.begin(), targets.end(), std::pair<int64_t, int64_t>{r, -1});
    return it != targets.end() && it->first == r ? it->second : -1;
  };
  const size_t n = static_cast<size_t>(region.size());
  std::vector<float> cost(n, std::numeric_limits<float>::infinity());
  std::vector<int32_t> parent(n, -1);
  using Item = std::pair<double, int64_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  cost[static_cast<size_t>(start)] = 0;
  heap.push({0.0, start});
  const Vec3 sp = region.scan_geometry().spacing_mm;
  int64_t found = -1;
  while (!heap.empty()) {
    const auto [c, r] = heap.top();
    heap.pop();
    if (c > cost[static_cast<size_t>(r)]) continue;
    if (target_sample(r) >= 0) {
      found = r;
      break;
    }
    const Index3 ijk = region.box_ijk_of(r);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy && !dz) continue;
          const int64_t q = region.region_index_box_ijk(ijk[0] + dx, ijk[1] + dy, ijk[2] + dz);
          if (q < 0) continue;
          const double len = std::sqrt(dx * dx * sp.x * sp.x + dy * dy * sp.y * sp.y + dz * dz * sp.z * sp.z);
          const double nc = c + len / std::max(1e-6, static_cast<double>(world.dfb_mm[static_cast<size_t>(q)]));
          if (nc < cost[static_cast<size_t>(q)]) {
            cost[static_cast<size_t>(q)] = static_cast<float>(nc);
            parent[static_cast<size_t>(q)] = static_cast<int32_t>(r);
            heap.push({nc, q});
          }
        }
  }
  if (found < 0) return {};
  std::vector<Vec3> route;
  for (int64_t r = found; r >= 0; r = parent[static_cast<size_t>(r)]) route.push_back(region.mm_of(r));
  std::reverse(route.begin(), route.end());
  const auto sample = static_cast<size_t>(target_sample(found));
  route.push_back(path.points_mm[sample]);
  arc_out = path.arc_mm[sample];
  return route;
}

void plan_join(CameraState& s, const CameraWorld& world, const Resolved& res) {
  const int64_t i = nearest_visible_sample(s, world, res.r.margin_mm);
  if (i >= 0) {
    s.phase = AutoPhase::joining;
    s.arc_mm = world.path.arc_mm[static_cast<size_t>(i)];
    s.join_target_mm = world.path.points_mm[static_cast<size_t>(i)];
    s.route_mm.clear();
    return;
  }
  s.phase = AutoPhase::routing;
  double arc = world.path.nearest_arc_mm(s.position_mm);
  s.route_mm = route_to_path(s, world, arc);
  s.arc_mm = arc;
  s.route_next = 0;
  s.join_target_mm = s.route_mm.empty() ? s.position_mm : s.route_mm.front();
}

/// Routing: aim at the farthest route point in sight (at most 64 ahead of the current one).
void aim_along_route(CameraState& s, const CameraWorld& world, const Resolved& res) {
  if (s.route_mm.empty()) return;
  const double threshold = move_threshold(world, s.position_mm, res.r.margin_mm);
  const size_t last = std::min(s.route_mm.size() - 1, s.route_next + 64);
  for (size_t j = last; j > s.route_next; --j) {
    if (segment_is_clear(world.region, world.dfb_mm, s.position_mm, s.route_mm[j], threshold)) {
      s.route_next = j;
      break;
    }
  }
  s.join_target_mm = s.route_mm[s.route_next];
}

/// The point the automatic view turns toward.
Vec3 look_target(const CameraState& s, const CameraWorld& world, const CameraParams& p, const Resolved& res) {
  const FlightPath& path = world.path;
  const double sign = arc_sign(path, s.direction);
  const double length = path.length_mm();
  const Vec3 ahead = path.point_at(std::clamp(s.arc_mm + sign * p.look_ahead_mm, 0.0, length));
  if (s.phase == AutoPhase::routing) return s.join_target_mm;
  if (p.look_mode == LookMode::ahead || s.phase != AutoPhase::on_path) return ahead;
  // First disappearance: the last path point ahead still visible from the camera.
  const double stride = std::max(path.step_mm, res.spacing_mm);
  const double limit = std::min(p.max_look_mm, sign > 0 ? length - s.arc_mm : s.arc_mm);
  Vec3 best = ahead;
  bool any = false;
  for (double d = stride; d <= limit + 1e-9; d += stride) {
    const Vec3 q = path.point_at(s.arc_mm + sign * d);
    if (!segment_is_clear(world.region, world.dfb_mm, s.position_mm, q, res.r.visibility_mm)) break;
    best = q;
    any = true;
  }
  return any ? best : ahead;
}

/// Turns the view toward the look target (exponential smoothing) and carries the up by the
/// minimal rotation, then levels it slowly.
void steer_view(CameraState& s, const CameraWorld& world, const CameraParams& p, const Resolved& res,
                const Vec3& fallback_direction) {
  const double dt = p.time_step_s;
  if (!s.look_valid || s.steps % look_update_steps(p) == 0) {
    s.look_target_mm = look_target(s, world, p, res);
    s.look_valid = true;
  }
  Vec3 want = s.look_target_mm - s.position_mm;
  if (norm(want) < 0.5 * res.spacing_mm) want = fallback_direction;
  want = normalized(want);
  if (norm(want) == 0) return;
  const Vec3 old_view = s.view;
  s.view = turn_toward(s.view, want, smoothing_fraction(dt, p.view_smoothing_s), p.max_turn_deg_s * kDeg * dt, s.up);
  s.up = orthogonal_part(s.view, minimal_rotation(old_view, s.view, s.up), s.up);
  const double roll = level_roll(s.view, s.up, p) * smoothing_fraction(dt, p.level_time_s);
  if (roll != 0.0) s.up = orthogonal_part(s.view, rotate_about(s.up, s.view, roll), s.up);
}

double ramp(double current, double target, const CameraParams& p) {
  return current + (target - current) * smoothing_fraction(p.time_step_s, p.speed_time_s);
}

// Where the flight path itself comes nearer the wall than the safety margin, the automatic
// camera follows it down to this fraction of the margin (it would otherwise wait there forever,
// as no path point beyond is reachable at the margin).
constexpr double kPinchFraction = 0.1;

void automatic_step(CameraState& s, const CameraWorld& world, const CameraParams& p, const Resolved& res) {
  const double dt = p.time_step_s;
  const FlightPath& path = world.path;
  const double sign = arc_sign(path, s.direction);
  const double length = path.length_mm();
  const Vec3 before = s.position_mm;
  Vec3 fallback = path.tangent_at(s.arc_mm) * sign;

  if (s.phase == AutoPhase::on_path) {
    const double remaining = sign > 0 ? length - s.arc_mm : s.arc_mm;
    // Brake toward the end (reaching it at 5% of the fly speed, then stopping there).
    const double brake_speed =
        p.speed_time_s > 0 ? remaining / (2.0 * p.speed_time_s) + 0.05 * p.fly_speed_mm_s : p.fly_speed_mm_s;
    const double target = sign * std::min(p.fly_speed_mm_s, brake_speed);
    s.arc_speed_mm_s = ramp(s.arc_speed_mm_s, target, p);
    const double next_arc = std::clamp(s.arc_mm + s.arc_speed_mm_s * dt, 0.0, length);
    const Vec3 from = s.position_mm, to = path.point_at(next_arc);
    if (move_safely(s, to, world, res.r.margin_mm)) {
      s.arc_mm = next_arc;
    } else {
      // The path passes a pinch narrower than the margin (a one-voxel bridge of a noisy
      // lumen): the fly-through follows it there rather than stop for good before it.
      s.position_mm = from;  // (the move above stopped short, at the margin)
      if (move_safely(s, to, world, kPinchFraction * res.r.margin_mm)) {
        s.arc_mm = next_arc;
        ++s.pinch_steps;
      } else {
        // The path itself is blocked here (nearer the wall than even that): rejoin.
        plan_join(s, world, res);
      }
    }
    if (next_arc <= 0.0 || next_arc >= length) {
      if ((next_arc <= 0.0 && s.arc_speed_mm_s < 0) || (next_arc >= length && s.arc_speed_mm_s > 0))
        s.arc_speed_mm_s = 0;
    }
  } else {
    // Joining or climbing: a speed magnitude in arc_speed_mm_s.
    const double speed = ramp(std::fabs(s.arc_speed_mm_s), p.fly_speed_mm_s, p);
    s.arc_speed_mm_s = speed;
    if (s.phase == AutoPhase::joining) {
      const Vec3 d = s.join_target_mm - s.position_mm;
      const double dist = norm(d);
      if (dist <= speed * dt) {
        if (move_safely(s, s.join_target_mm, world, res.r.margin_mm)) {
          s.phase = AutoPhase::on_path;
          // Carry the speed onto the path, in the flight direction.
          s.arc_speed_mm_s = sign * speed;
          s.look_valid = false;
        } else {
          plan_join(s, world, res);
        }
      } else if (!move_safely(s, s.position_mm + d * (speed * dt / dist), world, res.r.margin_mm)) {
        plan_join(s, world, res);
      }
      fallback = normalized(d);
    } else {  // routing through the region until a path point is in sight
      if (s.steps % look_update_steps(p) == 0) {
        const int64_t i = nearest_visible_sample(s, world, res.r.margin_mm);
        if (i >= 0) {
          plan_join(s, world, res);
        } else {
          aim_along_route(s, world, res);
        }
      }
      if (s.phase == AutoPhase::routing && !s.route_mm.empty()) {
        const Vec3 d = s.join_target_mm - s.position_mm;
        const double dist = norm(d);
        const Vec3 to = dist <= speed * dt ? s.join_target_mm : s.position_mm + d * (speed * dt / dist);
        const bool arrived = move_safely(s, to, world, res.r.margin_mm) && dist <= speed * dt;
        if (arrived && s.route_next + 1 < s.route_mm.size()) {
          ++s.route_next;
          s.join_target_mm = s.route_mm[s.route_next];
        } else if (arrived) {
          s.phase = AutoPhase::on_path;
          s.arc_speed_mm_s = sign * speed;
          s.look_valid = false;
        }
        if (dist > 0) fallback = normalized(d);
      }
    }
  }
  steer_view(s, world, p, res, norm(fallback) > 0 ? fallback : s.view);
  s.momentum_mm_s = (s.position_mm - before) / dt;
}

// ---------------------------------------------------------------- mode switches

void switch_mode(CameraState& s, const CameraWorld& world, const CameraParams& p, const Resolved& res) {
  if (s.mode == CameraMode::manual) {
    if (world.path.points_mm.empty()) return;   // nothing to fly along
    s.mode = CameraMode::automatic;
    s.arc_speed_mm_s = std::fabs(dot(s.momentum_mm_s, s.view));
    s.yaw_momentum_rad_s = 0;
    s.pitch_momentum_rad_s = 0;
    s.look_valid = false;
    plan_join(s, world, res);
  } else {
    s.mode = CameraMode::manual;
    const double u = dot(s.momentum_mm_s, s.view);
    rebase_on_pose(s);
    s.yaw_momentum_rad_s = 0;
    s.pitch_momentum_rad_s = 0;
    s.momentum_mm_s = s.view * std::clamp(u, -max_manual_speed(p), max_manual_speed(p));
  }
}

void one_step(CameraState& s, const CameraInput& in, const CameraWorld& world, const CameraParams& p,
              const Resolved& res) {
  if (s.mode == CameraMode::automatic)
    automatic_step(s, world, p, res);
  else
    manual_step(s, in, world, p, res);
  ++s.steps;
}

void act_on_presses(CameraState& s, const CameraInput& in, const CameraWorld& world, const CameraParams& p,
                    const Resolved& res) {
  if (in.reverse_direction) {
    s.direction = s.direction == PathDirection::toward_source ? PathDirection::away_from_source
                                                              : PathDirection::toward_source;
    s.look_valid = false;
  }
  if (in.toggle_automatic) switch_mode(s, world, p, res);
}

}  // namespace

// ---------------------------------------------------------------- public API

double repulsion_potential(double dfb_mm, double rho_mm, double cs_mm2_s2) {
  if (!(dfb_mm > 0) || dfb_mm >= rho_mm) return 0.0;
  const double q = rho_mm / dfb_mm - 1.0;
  return cs_mm2_s2 * q * q;
}

double repulsion_potential_derivative(double dfb_mm, double rho_mm, double cs_mm2_s2) {
  if (!(dfb_mm > 0) || dfb_mm >= rho_mm) return 0.0;
  const double q = rho_mm / dfb_mm - 1.0;
  return -2.0 * cs_mm2_s2 * q * rho_mm / (dfb_mm * dfb_mm);
}

ResolvedCameraParams resolve_camera_params(const CameraWorld& world, const CameraParams& p) {
  const double spacing = min_spacing(world);
  ResolvedCameraParams r;
  r.rho_mm = p.rho_voxels * spacing;
  r.cs_mm2_s2 = p.repulsion_cs_mm2_s2 > 0 ? p.repulsion_cs_mm2_s2 : 0.5 * p.user_force_mm_s2 * r.rho_mm;
  r.margin_mm = p.safety_margin_mm > 0 ? p.safety_margin_mm : 0.5 * spacing;
  r.visibility_mm = p.visibility_dfb_mm > 0 ? p.visibility_dfb_mm : 0.5 * spacing;
  if (r.margin_mm >= r.rho_mm)
    throw InputError("camera safety margin (" + number_text(r.margin_mm) + " mm) must be smaller than rho (" +
                     number_text(r.rho_mm) + " mm); lower safety_margin_mm or raise rho_voxels");
  return r;
}

void validate_camera_params(const CameraParams& p) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw InputError("camera parameter " + what);
  };
  require(std::isfinite(p.user_force_mm_s2) && p.user_force_mm_s2 >= 0, "user_force_mm_s2 must be >= 0");
  require(std::isfinite(p.viscosity_per_s) && p.viscosity_per_s > 0, "viscosity_per_s must be > 0");
  require(std::isfinite(p.stop_brake_per_s) && p.stop_brake_per_s >= 0, "stop_brake_per_s must be >= 0");
  require(std::isfinite(p.repulsion_cs_mm2_s2) && p.repulsion_cs_mm2_s2 >= 0,
          "repulsion_cs_mm2_s2 must be >= 0 (0: derived)");
  require(std::isfinite(p.rho_voxels) && p.rho_voxels > 0, "rho_voxels must be > 0 (the paper uses 2-3)");
  require(std::isfinite(p.safety_margin_mm) && p.safety_margin_mm >= 0, "safety_margin_mm must be >= 0");
  require(p.bounce_restitution >= 0 && p.bounce_restitution <= 1, "bounce_restitution must be in [0, 1]");
  require(std::isfinite(p.yaw_torque_rad_s2) && p.yaw_torque_rad_s2 >= 0, "yaw_torque_rad_s2 must be >= 0");
  require(std::isfinite(p.pitch_torque_rad_s2) && p.pitch_torque_rad_s2 >= 0, "pitch_torque_rad_s2 must be >= 0");
  require(std::isfinite(p.yaw_damping_per_s) && p.yaw_damping_per_s > 0, "yaw_damping_per_s must be > 0");
  require(std::isfinite(p.pitch_damping_per_s) && p.pitch_damping_per_s > 0, "pitch_damping_per_s must be > 0");
  require(p.cursor_dead_zone >= 0 && p.cursor_dead_zone < 1, "cursor_dead_zone must be in [0, 1)");
  require(p.rebase_pitch_deg > 0 && p.rebase_pitch_deg <= 89, "rebase_pitch_deg must be in (0, 89]");
  require(is_finite(p.vertical) && norm(p.vertical) > 0, "vertical must be a nonzero vector");
  require(std::isfinite(p.level_time_s) && p.level_time_s >= 0, "level_time_s must be >= 0 (0: never level)");
  require(std::isfinite(p.time_step_s) && p.time_step_s > 0 && p.time_step_s <= 0.05,
          "time_step_s must be in (0, 0.05] s");
  require(p.viscosity_per_s * p.time_step_s < 1 && (p.viscosity_per_s + p.stop_brake_per_s) * p.time_step_s < 1,
          "time_step_s is too large for the viscosity (need (k + brake) * dt < 1)");
  require(std::isfinite(p.fly_speed_mm_s) && p.fly_speed_mm_s > 0, "fly_speed_mm_s must be > 0");
  require(std::isfinite(p.speed_time_s) && p.speed_time_s >= 0, "speed_time_s must be >= 0");
  require(std::isfinite(p.look_ahead_mm) && p.look_ahead_mm > 0, "look_ahead_mm must be > 0");
  require(std::isfinite(p.max_look_mm) && p.max_look_mm > 0, "max_look_mm must be > 0");
  require(std::isfinite(p.view_smoothing_s) && p.view_smoothing_s >= 0, "view_smoothing_s must be >= 0");
  require(std::isfinite(p.max_turn_deg_s) && p.max_turn_deg_s > 0, "max_turn_deg_s must be > 0");
  require(std::isfinite(p.look_update_s) && p.look_update_s > 0, "look_update_s must be > 0");
  require(std::isfinite(p.visibility_dfb_mm) && p.visibility_dfb_mm >= 0, "visibility_dfb_mm must be >= 0");
  require(p.fov_deg > 0 && p.fov_deg < 180, "fov_deg must be in (0, 180)");
}

CameraState camera_state_at(const CameraWorld& world, const CameraParams& params, const Vec3& position_mm,
                            const Vec3& view) {
  if (!is_finite(position_mm) || !(dfb_at(world, position_mm) > 0))
    throw InputError("camera start " + vec_text(position_mm) +
                     " mm is outside the navigable region; give a point inside it");
  if (!is_finite(view) || norm(view) == 0)
    throw InputError("camera start view must be a nonzero vector");
  CameraState s;
  s.position_mm = position_mm;
  set_level_frame(s, view, params);
  if (!world.path.points_mm.empty()) s.arc_mm = world.path.nearest_arc_mm(position_mm);
  return s;
}

Vec3 view_along_path(const FlightPath& path, double arc_mm, double sign, const CameraParams& params) {
  const Vec3 from = path.point_at(arc_mm);
  const Vec3 ahead = path.point_at(std::clamp(arc_mm + sign * params.look_ahead_mm, 0.0, path.length_mm()));
  if (norm(ahead - from) > 1e-9) return normalized(ahead - from);
  const Vec3 tangent = path.tangent_at(arc_mm) * sign;
  return norm(tangent) > 0 ? tangent : Vec3{1, 0, 0};
}

CameraState initial_camera_state(const CameraWorld& world, const CameraParams& params) {
  const FlightPath& path = world.path;
  if (!path.points_mm.empty()) {
    const double sign = toward_source_sign(path);
    const double arc = sign > 0 ? 0.0 : path.length_mm();
    const Vec3 view = view_along_path(path, arc, sign, params);
    CameraState s = camera_state_at(world, params, path.point_at(arc), view);
    s.arc_mm = arc;
    return s;
  }
  if (world.region.empty()) throw InputError("the navigable region is empty; there is nowhere to put a camera");
  int64_t best = 0;
  for (int64_t r = 1; r < world.region.size(); ++r)
    if (world.dfb_mm[static_cast<size_t>(r)] > world.dfb_mm[static_cast<size_t>(best)]) best = r;
  CameraState s;
  s.position_mm = world.region.mm_of(best);
  set_level_frame(s, orthogonal_part(normalized(params.vertical), Vec3{1, 0, 0}, Vec3{0, 0, 1}), params);
  return s;
}

void advance_camera_steps(CameraState& state, const CameraInput& input, int64_t steps, const CameraWorld& world,
                          const CameraParams& params) {
  const Resolved res = resolve(world, params);
  act_on_presses(state, input, world, params, res);
  for (int64_t i = 0; i < steps; ++i) one_step(state, input, world, params, res);
  state.clock_s = static_cast<double>(state.steps) * params.time_step_s;
}

void advance_camera(CameraState& state, const CameraInput& input, double frame_dt_s, const CameraWorld& world,
                    const CameraParams& params) {
  const Resolved res = resolve(world, params);
  act_on_presses(state, input, world, params, res);
  if (!(frame_dt_s > 0)) return;
  state.clock_s += frame_dt_s;
  const auto target = static_cast<int64_t>(std::floor(state.clock_s / params.time_step_s + 1e-9));
  while (state.steps < target) one_step(state, input, world, params, res);
}

CameraPose camera_pose(const CameraState& state, const CameraParams& params) {
  CameraPose pose;
  pose.position_mm = state.position_mm;
  pose.view = state.view;
  pose.up = state.up;
  pose.fov_deg = params.fov_deg;
  return pose;
}

double camera_dfb_mm(const CameraState& state, const CameraWorld& world) { return dfb_at(world, state.position_mm); }

double camera_dfs_mm(const CameraState& state, const CameraWorld& world) {
  if (world.path.points_mm.empty()) return -1.0;
  if (state.mode == CameraMode::automatic && state.phase == AutoPhase::on_path)
    return world.path.dfs_at(state.arc_mm);
  return world.path.dfs_at(world.path.nearest_arc_mm(state.position_mm));
}

}  // namespace skelnav
