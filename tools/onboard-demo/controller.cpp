#include "controller.h"

#include <algorithm>
#include <cmath>

namespace lauv::onboard {

namespace {

// The on-board speed map's two calibration points.
constexpr double kSlowSpeed_m_s = 1.0;
constexpr double kSlowRpm = 900.0;
constexpr double kFastSpeed_m_s = 1.3;
constexpr double kFastRpm = 1150.0;
constexpr double kRpmPerSpeed = (kFastRpm - kSlowRpm) / (kFastSpeed_m_s - kSlowSpeed_m_s);

// Longer gaps than this between two samples are a restart, not a step to integrate over.
constexpr double kMaxIntegrationStep_s = 0.5;

}  // namespace

double wrap_angle_rad(double angle_rad) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  double wrapped = std::fmod(angle_rad + std::numbers::pi, two_pi);
  if (wrapped <= 0.0) wrapped += two_pi;
  return wrapped - std::numbers::pi;
}

double heading_error_rad(double heading_ref_rad, double heading_rad) {
  return wrap_angle_rad(heading_ref_rad - heading_rad);
}

double heading_deg_0_360(double heading_rad) {
  double deg = std::fmod(rad_to_deg(heading_rad), 360.0);
  if (deg < 0.0) deg += 360.0;
  return deg;
}

double rpm_for_speed(double speed_m_s) { return kSlowRpm + (speed_m_s - kSlowSpeed_m_s) * kRpmPerSpeed; }

double speed_for_rpm(double rpm) { return kSlowSpeed_m_s + (rpm - kSlowRpm) / kRpmPerSpeed; }

FinAngles allocate_fins(double delta_s_rad, double delta_r_rad, double delta_roll_rad, double fin_limit_rad) {
  FinAngles fins{
      delta_r_rad - delta_roll_rad,  // lower
      delta_s_rad + delta_roll_rad,  // port
      delta_s_rad - delta_roll_rad,  // starboard
      delta_r_rad + delta_roll_rad,  // upper
  };
  for (double& fin : fins) fin = std::clamp(fin, -fin_limit_rad, fin_limit_rad);
  return fins;
}

double PidController::update(double error, double rate, double dt_s) {
  const double limit = gains_.output_limit;
  const auto output_with = [&](double integral_term) { return gains_.kp * error + integral_term - gains_.kd * rate; };
  if (dt_s > 0.0 && gains_.ki != 0.0) {
    const double candidate =
        std::clamp(integral_term_ + gains_.ki * error * dt_s, -gains_.integral_limit, gains_.integral_limit);
    const double output = output_with(candidate);
    const double change = candidate - integral_term_;
    // Conditional integration: while saturated, only let the integral pull back out.
    const bool winds_up = (output > limit && change > 0.0) || (output < -limit && change < 0.0);
    if (!winds_up) integral_term_ = candidate;
  }
  return std::clamp(output_with(integral_term_), -limit, limit);
}

const char* to_string(MissionPhase phase) {
  switch (phase) {
    case MissionPhase::kDive: return "dive";
    case MissionPhase::kTurn: return "turn";
    case MissionPhase::kSurface: return "surface";
    case MissionPhase::kCompleted: return "completed";
    case MissionPhase::kStopped: return "stopped";
  }
  return "?";
}

MissionController::MissionController(const MissionPlan& plan, const ControlGains& gains)
    : plan_(plan),
      gains_(gains),
      depth_pid_(gains.depth),
      pitch_pid_(gains.pitch),
      heading_pid_(gains.heading),
      roll_pid_(gains.roll) {
  const double window_s = std::min(plan_.metrics_window_s, plan_.leg_duration_s);
  const double first_end_s = plan_.leg_duration_s;
  const double second_end_s = 2.0 * plan_.leg_duration_s;
  legs_.push_back({.name = "dive", .depth_ref_m = plan_.depth_m, .heading_ref_deg = plan_.first_heading_deg,
                   .window_start_s = first_end_s - window_s, .window_end_s = first_end_s});
  legs_.push_back({.name = "turn", .depth_ref_m = plan_.depth_m, .heading_ref_deg = plan_.second_heading_deg,
                   .window_start_s = second_end_s - window_s, .window_end_s = second_end_s});
}

ControlOutput MissionController::safe_output() const {
  ControlOutput out;
  out.phase = phase_;
  out.heading_ref_rad = heading_ref_rad_;
  return out;  // thruster disabled at 0 rpm, fins at 0
}

void MissionController::stop() {
  if (phase_ != MissionPhase::kCompleted) phase_ = MissionPhase::kStopped;
}

void MissionController::record_metrics(double mission_time_s, double depth_m, double heading_rad) {
  for (auto& leg : legs_) {
    if (mission_time_s < leg.window_start_s || mission_time_s > leg.window_end_s) continue;
    const double depth_error_m = std::abs(leg.depth_ref_m - depth_m);
    const double heading_error_deg = std::abs(rad_to_deg(heading_error_rad(deg_to_rad(leg.heading_ref_deg), heading_rad)));
    ++leg.samples;
    leg.depth_error_sum_m += depth_error_m;
    leg.depth_error_max_m = std::max(leg.depth_error_max_m, depth_error_m);
    leg.heading_error_sum_deg += heading_error_deg;
    leg.heading_error_max_deg = std::max(leg.heading_error_max_deg, heading_error_deg);
  }
}

ControlOutput MissionController::update(const Measurements& m) {
  double dt_s = 0.0;
  if (!started_) {
    started_ = true;
    start_time_s_ = m.time_s;
  } else {
    dt_s = m.time_s - last_time_s_;
    if (dt_s > kMaxIntegrationStep_s) dt_s = 0.0;
  }
  last_time_s_ = m.time_s;
  if (phase_ == MissionPhase::kCompleted || phase_ == MissionPhase::kStopped) return safe_output();

  const double t_s = m.time_s - start_time_s_;
  if (phase_ == MissionPhase::kDive && t_s >= plan_.leg_duration_s) {
    legs_[0].leg_finished = true;
    phase_ = MissionPhase::kTurn;
  }
  if (phase_ == MissionPhase::kTurn && t_s >= 2.0 * plan_.leg_duration_s) {
    legs_[1].leg_finished = true;
    phase_ = MissionPhase::kSurface;
  }
  if (phase_ == MissionPhase::kSurface && m.depth_m < plan_.surfaced_depth_m) {
    phase_ = MissionPhase::kCompleted;
    return safe_output();
  }
  if (phase_ == MissionPhase::kDive || phase_ == MissionPhase::kTurn) record_metrics(t_s, m.depth_m, m.heading_rad);

  ControlOutput out;
  out.phase = phase_;
  heading_ref_rad_ = deg_to_rad(phase_ == MissionPhase::kDive ? plan_.first_heading_deg : plan_.second_heading_deg);
  out.heading_ref_rad = heading_ref_rad_;

  if (phase_ == MissionPhase::kSurface) {
    out.depth_ref_m = 0.0;
    out.pitch_ref_rad = deg_to_rad(plan_.surface_pitch_deg);
  } else {
    out.depth_ref_m = plan_.depth_m;
    // Too shallow (positive error) asks for nose down (negative pitch).
    out.pitch_ref_rad = -depth_pid_.update(out.depth_ref_m - m.depth_m, 0.0, dt_s);
  }
  // Nose too low (positive error) needs negative delta_s (nose up); delta_s = ... + kd q damps
  // a nose-up rate with a nose-down moment.
  out.delta_s_rad = -pitch_pid_.update(out.pitch_ref_rad - m.pitch_rad, m.pitch_rate_rad_s, dt_s);
  // Turn to starboard (positive error) needs negative delta_r; delta_r = ... + kd r damps a
  // starboard turn with a port yaw moment.
  out.delta_r_rad = -heading_pid_.update(heading_error_rad(out.heading_ref_rad, m.heading_rad), m.yaw_rate_rad_s, dt_s);
  // Reference 0: delta_roll = -k_phi phi - k_i integral(phi) - k_p p.
  out.delta_roll_rad = roll_pid_.update(-m.roll_rad, m.roll_rate_rad_s, dt_s);

  // Roll keeps its authority when the fins run out: pitch and yaw get what is left.
  const double pitch_yaw_limit_rad = std::max(0.0, gains_.fin_limit_rad - std::abs(out.delta_roll_rad));
  out.delta_s_rad = std::clamp(out.delta_s_rad, -pitch_yaw_limit_rad, pitch_yaw_limit_rad);
  out.delta_r_rad = std::clamp(out.delta_r_rad, -pitch_yaw_limit_rad, pitch_yaw_limit_rad);
  out.fin_angles_rad = allocate_fins(out.delta_s_rad, out.delta_r_rad, out.delta_roll_rad, gains_.fin_limit_rad);

  const double rpm_target = rpm_for_speed(plan_.speed_m_s);
  const double rpm_step = gains_.rpm_slew_rpm_per_s * dt_s;
  rpm_command_ = std::clamp(rpm_target, rpm_command_ - rpm_step, rpm_command_ + rpm_step);
  out.rpm = rpm_command_;
  out.thruster_enabled = true;
  return out;
}

}  // namespace lauv::onboard
