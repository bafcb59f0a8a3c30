#include "actuator_dynamics.h"

#include <algorithm>
#include <cmath>

namespace lauv::sim {

ActuatorDynamics::ActuatorDynamics(const VehicleParams& params) : tail_(params.tail), propeller_(params.propeller) {}

ActuatorState ActuatorDynamics::initial_state() const {
  ActuatorState s;
  s.fin_angles_rad.assign(tail_.fins.size(), 0.0);
  return s;
}

bool ActuatorFaults::any() const {
  for (const auto& f : fins)
    if (f.stuck_rad || f.slew_rate_rad_s) return true;
  return motor_dead || motor_reversed || thrust_fraction != 1.0;
}

void ActuatorDynamics::advance(const ActuatorSetpoints& sp, double dt_s, ActuatorState& state,
                               const ActuatorFaults& faults) const {
  state.fin_angles_rad.resize(tail_.fins.size(), 0.0);
  for (size_t i = 0; i < state.fin_angles_rad.size(); ++i) {
    const FinFault healthy;
    const FinFault& fault = i < faults.fins.size() ? faults.fins[i] : healthy;
    if (fault.stuck_rad) {
      state.fin_angles_rad[i] = *fault.stuck_rad;  // a jam is where the fin is, not a limit
      continue;
    }
    const double slew_rad_s = std::min(tail_.slew_rate_rad_s, fault.slew_rate_rad_s.value_or(tail_.slew_rate_rad_s));
    const double max_step_rad = slew_rad_s * dt_s;
    const double wanted = i < sp.fin_angles_rad.size() ? sp.fin_angles_rad[i] : 0.0;
    const double target = std::clamp(wanted, -tail_.max_angle_rad, tail_.max_angle_rad);
    const double error = target - state.fin_angles_rad[i];
    state.fin_angles_rad[i] += std::clamp(error, -max_step_rad, max_step_rad);
  }
  double target_rpm = std::clamp(sp.propeller_rpm, -propeller_.max_rpm, propeller_.max_rpm);
  if (faults.motor_reversed) target_rpm = -target_rpm;
  if (faults.motor_dead) target_rpm = 0.0;
  if (propeller_.motor_time_constant_s <= 0.0) {
    state.propeller_rpm = target_rpm;
  } else {
    const double alpha = 1.0 - std::exp(-dt_s / propeller_.motor_time_constant_s);
    state.propeller_rpm += alpha * (target_rpm - state.propeller_rpm);
  }
}

}  // namespace lauv::sim
