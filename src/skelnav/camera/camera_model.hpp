#pragma once
// The paper's §3 dual-mode camera: a physically based interactive walk-through
// (Eq. 1-8) and an automatic fly-through along a precomputed flight path (§3.2),
// with no window code, so the renderer, the movie export and the viewer share it.
//
// Sections: CameraParams (every constant, with units and defaults) · CameraInput
// (what the user holds) · CameraState (everything that evolves) · CameraWorld (what
// the camera moves in) · the functions.
//
// Frames and angles (Eq. 5). Eq. 5 writes the view V from a yaw a and a pitch b in a
// fixed world frame. We keep, in the state, a reference frame (forward F, left L,
// vertical U; orthonormal, right-handed: F x L = U) and use
//     V = cos b cos a F + cos b sin a L + sin b U,   up = -sin b cos a F - sin b sin a L + cos b U
// (up = dV/db: the up vector lies in the vertical plane through V, so the camera has
// no roll against the frame's horizontal). Positive yaw turns left (about U), positive
// pitch looks up. The frame starts level with CameraParams::vertical (default: patient
// anterior, -y in LPS, which is "up" in the room for a supine patient; along a colon
// or an airway the view is mostly horizontal in that sense). Gimbal: when |b| exceeds
// rebase_pitch_deg the frame is re-based on the current pose (F = V, U = up, a = b = 0),
// which leaves V and up unchanged, so the user can loop freely; afterwards the frame is
// rolled back about V toward the level attitude with time constant level_time_s.
// Roll is never a user input (the paper: it "does not provide more information").
//
// Translation (Eq. 1, 8). Unit mass: momentum P (mm/s) = velocity. Each internal step
//     P += dt * (F_user - k P - grad D(X)),      F_user = +-user_force * V while held
// then translation is constrained to the (new) view direction (Eq. 8 with the sign of
// the motion): the signed speed u = P . V_old is carried to V_new, P = u V_new,
// X += u dt V_new. D is Eq. 2: D = C_s (rho / dfb(X) - 1)^2 for 0 < dfb < rho, else 0;
// grad D = D'(dfb) grad dfb with grad dfb by central differences on the trilinear DFB.
// Rotation (Eq. 3, 4, 6, 7; unit inertia, L = omega): L += dt (tau - k_rot L) (damping
// opposes the motion), a += L_yaw dt, b += L_pitch dt; tau = torque * cursor offset.
//
// Safety (what the potential alone does not give): every move (manual or automatic)
// goes through move_safely(): the segment X -> X' is marched through the DFB field and
// cut at the first point where the trilinear DFB would fall below the safety margin
// (sphere tracing with the DFB's Lipschitz bound, then bisection; see
// segment_clearance.hpp). A manual move that is cut bounces: u = -restitution * u.
// So the camera's DFB never falls below the margin (minus one tracing tolerance of
// 0.05 voxel * sqrt(3)), whatever the step, the speed, a narrow opening or a corner.
// A camera that starts below the margin may only move to points no closer to the wall.
// One exception: where the flight path itself passes a pinch narrower than the margin (a
// one-voxel bridge in a noisy lumen), the automatic camera follows it down to a tenth of
// the margin (CameraState::pinch_steps counts those steps) instead of stopping before it.
//
// Automatic fly-through (§3.2). Along the flight path toward the source (decreasing
// DFS) or away from it, at fly_speed_mm_s (the speed along the path ramps with time
// constant speed_time_s, so starting, reversing and stopping at the end are smooth).
// The view is smoothed exponentially (time constant view_smoothing_s, turn rate capped at
// max_turn_deg_s) toward the look target: the path point look_ahead_mm ahead (LookMode::ahead), or the last path point
// ahead still visible from the camera before the path first disappears around a corner
// (LookMode::first_disappear; sight lines through the region, up to max_look_mm). The up
// vector is carried by the minimal rotation taking the old view to the new one (the
// double-reflection rotation-minimising frame, rotation_minimizing_frame.hpp), so it
// never flips, and is levelled slowly like the manual frame.
// Dual mode: switching to automatic first "joins" the path: the camera flies straight to
// the nearest path point it can see (checked through the region) while its view turns
// smoothly toward the path; then it follows the path. When no path point is visible (a
// side pocket, around a corner), it first flies along a route through the region: the
// minimum-cost voxel route to the path (Dijkstra over 26-neighbours, cost length / DFB,
// so the route keeps to the middle), shortcut to the farthest route point in sight. Switching back re-bases the manual frame on the current
// pose (a = b = 0, angular momenta zero) and keeps the current speed along the view, so
// nothing jumps.
//
// Time. advance_camera() runs whole internal Euler steps of time_step_s, however long
// the frame: the trajectory does not depend on the frame rate (a frame shows the state
// after the last whole internal step not beyond the frame's time).
//
// Cost per internal step: O(1) field lookups in manual mode; in automatic mode up to
// max_look_mm / step of path samples for first_disappear (each a segment march); a
// switch to automatic scans the path once (O(path samples)), plus, only when no path point
// is in sight, one Dijkstra over at most the region (O(V log V), 8 bytes per region voxel,
// freed at once). No allocation per step otherwise.
// Thread safety: functions are pure over their arguments; distinct states may be
// advanced concurrently with a shared world.
//
// Degenerate cases: an empty flight path (no samples) -> automatic mode is refused
// (toggle ignored, stays manual); a path of one sample -> the camera flies to it and
// stops. NaN-free by construction (unit vectors are re-normalised each step, zero
// vectors replaced by the previous value).

#include <cstdint>
#include <span>
#include <vector>

#include "skelnav/core/camera_pose.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/core/vec3.hpp"
#include "skelnav/skeleton/flight_path.hpp"

namespace skelnav {

enum class LookMode { ahead, first_disappear };
enum class CameraMode { manual, automatic };
/// Direction of the automatic flight: toward the source (decreasing DFS) or away from it.
enum class PathDirection { toward_source, away_from_source };

struct CameraParams {
  // --- translation (Eq. 1, 2, 8) ---
  double user_force_mm_s2 = 100.0;   // |F_user| while forward/backward is held (unit mass)
  double viscosity_per_s = 4.0;      // k; max speed = user_force / k = 25 mm/s, time constant 1/k = 0.25 s
  double stop_brake_per_s = 20.0;    // extra viscosity while the stop button is held
  double repulsion_cs_mm2_s2 = 0.0;  // C_s of Eq. 2; 0: 0.5 * user_force * rho_mm (the push equals
                                     // 4 * user_force at dfb = rho/2, and balances it at 0.68 rho)
  double rho_voxels = 2.5;           // rho of Eq. 2 in voxel lengths (smallest spacing); the paper: 2-3
  double safety_margin_mm = 0.0;     // the camera's DFB never falls below this; 0: half the smallest spacing
  double bounce_restitution = 0.5;   // speed kept (reversed) when a step is cut at the margin
  // --- rotation (Eq. 3-7) ---
  double yaw_torque_rad_s2 = 6.0;    // torque at full cursor offset (|x| = 1)
  double pitch_torque_rad_s2 = 6.0;
  double yaw_damping_per_s = 4.0;    // k_yaw: max turn rate = torque / k = 1.5 rad/s (86 deg/s)
  double pitch_damping_per_s = 4.0;
  double cursor_dead_zone = 0.05;    // |offset| below this gives no torque (per axis)
  double rebase_pitch_deg = 60.0;    // re-base the reference frame beyond this pitch (< 90)
  Vec3 vertical{0, -1, 0};           // "up" of the level attitude (LPS: -y is anterior)
  double level_time_s = 2.0;         // roll back toward level with this time constant; 0: never
  // --- integration ---
  double time_step_s = 1.0 / 240.0;  // fixed internal Euler step
  // --- automatic fly-through (§3.2) ---
  double fly_speed_mm_s = 20.0;      // speed along the flight path (and when joining it)
  double speed_time_s = 0.3;         // time constant of the speed ramp
  LookMode look_mode = LookMode::ahead;
  double look_ahead_mm = 15.0;       // LookMode::ahead: look at the path point this far ahead
  double max_look_mm = 80.0;         // LookMode::first_disappear: farthest path point considered
  double view_smoothing_s = 0.3;     // time constant of the view's exponential smoothing
  double max_turn_deg_s = 120.0;     // automatic: the view never turns faster (4 deg per frame at 30 fps)
  double look_update_s = 1.0 / 30.0; // how often the look target (and a blocked join) is re-evaluated
  double visibility_dfb_mm = 0.0;    // a sight line is blocked where the DFB falls below this;
                                     // 0: half the smallest spacing (the wall's voxel faces)
  // --- output ---
  double fov_deg = 90.0;             // copied into CameraPose
};

/// What the user is doing during a frame. Buttons are "held"; toggle and reverse are
/// presses: advance_camera() acts on them once at its start, so send them in one call only.
struct CameraInput {
  bool forward = false;
  bool backward = false;          // forward and backward together cancel
  bool stop = false;              // brake (extra viscosity); wins over forward/backward
  double cursor_x = 0;            // [-1, 1]: right of the screen centre positive (yaw right)
  double cursor_y = 0;            // [-1, 1]: top of the screen positive (pitch up)
  bool toggle_automatic = false;  // switch manual <-> automatic
  bool reverse_direction = false; // automatic: flip toward/away from the source
};

/// Where the automatic mode is: flying straight to a visible path point (joining), along a
/// route through the region to the path when none is visible (routing), or on the path.
enum class AutoPhase { joining, routing, on_path };

struct CameraState {
  // pose
  Vec3 position_mm;                 // X (LPS)
  Vec3 view{1, 0, 0};               // V, unit
  Vec3 up{0, 0, 1};                 // unit, orthogonal to view
  // translation: P = speed_mm_s * view (unit mass)
  Vec3 momentum_mm_s;               // P
  // rotation, in the reference frame (Eq. 5)
  Vec3 frame_forward{1, 0, 0}, frame_left{0, 1, 0}, frame_up{0, 0, 1};
  double yaw_rad = 0, pitch_rad = 0;                 // a, b
  double yaw_momentum_rad_s = 0, pitch_momentum_rad_s = 0;  // L_yaw, L_pitch (= angular velocity)
  // mode
  CameraMode mode = CameraMode::manual;
  PathDirection direction = PathDirection::toward_source;
  AutoPhase phase = AutoPhase::joining;
  double arc_mm = 0;                // position along the flight path (automatic, on_path / join target)
  double arc_speed_mm_s = 0;        // signed speed along increasing arc (automatic)
  Vec3 join_target_mm;              // where the camera is heading while joining / routing
  std::vector<Vec3> route_mm;       // routing: voxel route from the camera to a path sample (mm)
  size_t route_next = 0;            // routing: index of the route point being flown to
  Vec3 look_target_mm;              // what the automatic view turns toward (refreshed at ~30 Hz)
  bool look_valid = false;
  // time
  int64_t steps = 0;                // internal steps taken; time_s() = steps * time_step_s
  double clock_s = 0;               // time requested so far (sum of frame durations)
  int64_t bounces = 0;              // manual steps cut at the safety margin (diagnostics)
  int64_t pinch_steps = 0;          // automatic steps along the path below the margin (diagnostics)
};

/// What the camera moves in; references must outlive every call that uses the world.
struct CameraWorld {
  const Region& region;
  std::span<const float> dfb_mm;    // DFB per region voxel (distance_from_boundary_mm)
  const FlightPath& path;           // may be empty (then no automatic mode)
};

/// Margins and radii resolved against the world's voxel size (the 0 = "derived" defaults).
struct ResolvedCameraParams {
  double rho_mm = 0;
  double cs_mm2_s2 = 0;
  double margin_mm = 0;
  double visibility_mm = 0;
};
ResolvedCameraParams resolve_camera_params(const CameraWorld& world, const CameraParams& params);

/// Throws InputError naming the parameter when a value is out of range (non-positive
/// step, rho, negative force, margin >= rho, rebase_pitch_deg not in (0, 89], ...).
void validate_camera_params(const CameraParams& params);

/// Where a camera at arc length arc_mm of `path`, flying toward increasing arc (sign +1) or
/// decreasing (-1), looks first: toward the path point params.look_ahead_mm on, as the
/// automatic view does in flight (not along the path's local direction, which at an end on
/// the wall may run sideways across it); the tangent where that point is the camera's own.
Vec3 view_along_path(const FlightPath& path, double arc_mm, double sign, const CameraParams& params);

/// Manual mode at rest at the start of the flight path's far end from the source (the
/// end E for a centerline), looking along the path toward the source (view_along_path), level
/// with params.vertical. An empty path: at the region voxel of largest DFB (lowest index on
/// ties), looking along the frame's forward axis.
CameraState initial_camera_state(const CameraWorld& world, const CameraParams& params);

/// Manual mode at rest at a given pose; the position must be inside (DFB > 0), else
/// InputError. The view is normalised; the frame is level with params.vertical when
/// possible.
CameraState camera_state_at(const CameraWorld& world, const CameraParams& params, const Vec3& position_mm,
                            const Vec3& view);

/// Advances by frame_dt_s (>= 0): acts on input.toggle_automatic / reverse_direction
/// once, then runs whole internal steps up to state.clock_s + frame_dt_s.
void advance_camera(CameraState& state, const CameraInput& input, double frame_dt_s, const CameraWorld& world,
                    const CameraParams& params);

/// Runs exactly `steps` internal steps with `input` held (toggle / reverse acted on first);
/// clock_s advances by steps * time_step_s. What replays use to place events on steps.
void advance_camera_steps(CameraState& state, const CameraInput& input, int64_t steps, const CameraWorld& world,
                          const CameraParams& params);

/// Simulated time of the state: steps * time_step_s.
inline double camera_time_s(const CameraState& state, const CameraParams& params) {
  return static_cast<double>(state.steps) * params.time_step_s;
}

/// The pose to render (position, view, up, fov).
CameraPose camera_pose(const CameraState& state, const CameraParams& params = {});

/// Trilinear DFB (mm) at the camera.
double camera_dfb_mm(const CameraState& state, const CameraWorld& world);
/// Distance from source (mm) at the camera: the flight path's DFS at the current arc when
/// on the path, else at the nearest path sample; -1 for an empty path.
double camera_dfs_mm(const CameraState& state, const CameraWorld& world);

/// Eq. 2 potential D(dfb) and its derivative dD/d(dfb) (mm^2/s^2 and mm/s^2).
double repulsion_potential(double dfb_mm, double rho_mm, double cs_mm2_s2);
double repulsion_potential_derivative(double dfb_mm, double rho_mm, double cs_mm2_s2);

}  // namespace skelnav
