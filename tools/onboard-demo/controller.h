// The on-board software's autopilot and mission, as in the LAUV's first in-water tests:
// depth -> pitch reference -> pitch PID with q damping -> delta_s; heading PI with r damping
// -> delta_r; roll stabilisation against the propeller's reaction torque -> delta_roll; DUNE's
// fin allocation. Pure: measurements (with their time) in, commands out; no I/O, no clocks.
//
// Conventions (SNAME, NED): depth positive down; theta positive nose up; psi clockwise from
// north; positive delta_s dives (nose down); positive delta_r yaws to port (negative r);
// positive delta_roll gives a positive roll moment (starboard down).
#pragma once

#include <array>
#include <cstddef>
#include <numbers>
#include <string>
#include <vector>

namespace lauv::onboard {

inline constexpr std::size_t kFinCount = 4;  // servo order: 0 lower, 1 port, 2 starboard, 3 upper
using FinAngles = std::array<double, kFinCount>;

inline constexpr double deg_to_rad(double deg) { return deg * std::numbers::pi / 180.0; }
inline constexpr double rad_to_deg(double rad) { return rad * 180.0 / std::numbers::pi; }

// Wraps to (-pi, pi].
double wrap_angle_rad(double angle_rad);
// Shortest signed turn from psi to the reference: positive means turn clockwise (starboard).
double heading_error_rad(double heading_ref_rad, double heading_rad);
// Heading in [0, 360) degrees, for people.
double heading_deg_0_360(double heading_rad);

// The on-board speed map: 900 rpm <-> 1.0 m/s, 1150 rpm <-> 1.3 m/s, linear and extrapolated.
double rpm_for_speed(double speed_m_s);
double speed_for_rpm(double rpm);

// DUNE's LAUV allocation (matches the DBC's fin comments), each fin limited to +-limit:
// fin0 lower = dr - droll, fin1 port = ds + droll, fin2 starboard = ds - droll, fin3 upper = dr + droll.
FinAngles allocate_fins(double delta_s_rad, double delta_r_rad, double delta_roll_rad, double fin_limit_rad);

// PID on an error with the derivative taken from a measured rate (no derivative kick when the
// reference steps): output = kp e + ki * integral(e) - kd rate, saturated to +-output_limit.
// Anti-windup: the integral stops growing while the output is saturated in the direction the
// error pushes, and its contribution is never larger than integral_limit.
struct PidGains {
  double kp = 0.0;
  double ki = 0.0;  // per second
  double kd = 0.0;  // on the measured rate
  double integral_limit = 0.0;  // bound on ki * integral, output units
  double output_limit = 0.0;
};

class PidController {
 public:
  PidController() = default;
  explicit PidController(const PidGains& gains) : gains_(gains) {}
  // dt_s <= 0 only evaluates (no integration): the first sample, or a time jump.
  double update(double error, double rate, double dt_s);
  void reset() { integral_term_ = 0.0; }
  double integral_term() const { return integral_term_; }  // ki * integral, output units
  const PidGains& gains() const { return gains_; }

 private:
  PidGains gains_;
  double integral_term_ = 0.0;
};

// Tuned in virtual time on the full 6-DOF model (tests/onboard/closed_loop_test.cpp): the
// default mission holds 3 m within 2 cm and heading within 1 deg, roll within 3.5 deg, and
// stays so with AHRS noise, 1 cm depth steps and up to 200 ms of command latency.
struct ControlGains {
  // Depth error [m] (positive: too shallow) -> pitch reference [rad]; the sign is flipped
  // inside so that "too shallow" asks for nose down. Saturated at +-20 deg.
  PidGains depth{.kp = 0.35, .ki = 0.03, .kd = 0.0, .integral_limit = deg_to_rad(10.0),
                 .output_limit = deg_to_rad(20.0)};
  // Pitch error [rad] -> delta_s [rad] (flipped inside: nose too low -> negative delta_s), kd on q.
  PidGains pitch{.kp = 1.5, .ki = 0.3, .kd = 0.6, .integral_limit = 0.15, .output_limit = 0.436};
  // Heading error [rad] -> delta_r [rad] (flipped inside: turn to starboard -> negative
  // delta_r), kd on r. The limit keeps turns at about 20 deg/s.
  PidGains heading{.kp = 1.0, .ki = 0.15, .kd = 1.0, .integral_limit = 0.1, .output_limit = 0.3};
  // delta_roll = -k_phi phi - k_i integral(phi) - k_p p. Roll is fast (I_x = 0.04 kg m^2) and
  // the fins' roll authority large, so k_phi stays small for phase margin at 20 Hz; the
  // integral trims out the propeller torque (delta_roll about 0.057 rad at 1.5 m/s).
  PidGains roll{.kp = 0.2, .ki = 0.5, .kd = 0.02, .integral_limit = 0.2, .output_limit = 0.25};
  double fin_limit_rad = 0.436;  // +-25 deg, the allocator's limit
  // The propeller spins up gradually: full thrust from rest heels the vehicle (reaction
  // torque) long before the fins have the speed to hold it level.
  double rpm_slew_rpm_per_s = 80.0;
};

struct MissionPlan {
  double depth_m = 3.0;
  double speed_m_s = 1.5;
  double first_heading_deg = 45.0;    // dive leg
  double second_heading_deg = 135.0;  // turn leg
  double leg_duration_s = 60.0;
  double surface_pitch_deg = 20.0;    // climb attitude while surfacing (with thrust)
  double surfaced_depth_m = 0.5;      // surfacing ends, thruster off, below this depth
  double metrics_window_s = 30.0;     // steady state: the last part of each leg
};

enum class MissionPhase { kDive, kTurn, kSurface, kCompleted, kStopped };
const char* to_string(MissionPhase phase);

struct Measurements {
  double time_s = 0.0;  // any monotonic time base, seconds
  double depth_m = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double heading_rad = 0.0;
  double roll_rate_rad_s = 0.0;   // p
  double pitch_rate_rad_s = 0.0;  // q
  double yaw_rate_rad_s = 0.0;    // r
};

struct ControlOutput {
  MissionPhase phase = MissionPhase::kDive;
  double depth_ref_m = 0.0;
  double pitch_ref_rad = 0.0;
  double heading_ref_rad = 0.0;
  double rpm = 0.0;
  bool thruster_enabled = false;
  double delta_s_rad = 0.0;
  double delta_r_rad = 0.0;
  double delta_roll_rad = 0.0;
  FinAngles fin_angles_rad{};
};

// Steady-state errors of one leg over the last metrics_window_s of it.
struct LegMetrics {
  std::string name;
  double depth_ref_m = 0.0;
  double heading_ref_deg = 0.0;
  double window_start_s = 0.0;  // mission time
  double window_end_s = 0.0;
  std::size_t samples = 0;
  double depth_error_sum_m = 0.0;
  double depth_error_max_m = 0.0;
  double heading_error_sum_deg = 0.0;
  double heading_error_max_deg = 0.0;
  bool leg_finished = false;  // the leg ran its whole duration

  double depth_error_mean_m() const { return samples ? depth_error_sum_m / double(samples) : 0.0; }
  double heading_error_mean_deg() const { return samples ? heading_error_sum_deg / double(samples) : 0.0; }
};

class MissionController {
 public:
  MissionController(const MissionPlan& plan, const ControlGains& gains);

  // One control step. The first call starts the mission at m.time_s.
  ControlOutput update(const Measurements& m);
  // Ends the mission without completing it: thruster off, fins at 0 from now on.
  void stop();

  MissionPhase phase() const { return phase_; }
  bool completed() const { return phase_ == MissionPhase::kCompleted; }
  double mission_time_s() const { return last_time_s_ - start_time_s_; }
  const std::vector<LegMetrics>& leg_metrics() const { return legs_; }
  const MissionPlan& plan() const { return plan_; }

 private:
  ControlOutput safe_output() const;
  void record_metrics(double mission_time_s, double depth_m, double heading_rad);

  MissionPlan plan_;
  ControlGains gains_;
  PidController depth_pid_;
  PidController pitch_pid_;
  PidController heading_pid_;
  PidController roll_pid_;
  MissionPhase phase_ = MissionPhase::kDive;
  bool started_ = false;
  double start_time_s_ = 0.0;
  double last_time_s_ = 0.0;
  double heading_ref_rad_ = 0.0;
  double rpm_command_ = 0.0;  // after the slew limit
  std::vector<LegMetrics> legs_;
};

}  // namespace lauv::onboard
