// Servo and motor dynamics between a set-point and what the fins and propeller really do.
#pragma once

#include <optional>
#include <vector>

#include "vehicle_params.h"

namespace lauv::sim {

struct ActuatorSetpoints {
  std::vector<double> fin_angles_rad;  // one per fin; missing entries hold 0
  double propeller_rpm = 0.0;
  // The paper's X_prop imposed directly, bypassing the thrust curve and the motor (trim
  // comparisons, model work). Empty: thrust from the motor's actual speed.
  std::optional<double> thrust_N;
};

struct ActuatorState {
  std::vector<double> fin_angles_rad;
  double propeller_rpm = 0.0;
};

// Servo: saturation at the mechanical stop, then a slew-rate limit. Motor: first-order lag
// towards the (saturated) speed set-point. Exact discretisation of the lag, so any step works.
class ActuatorDynamics {
 public:
  explicit ActuatorDynamics(const VehicleParams& params);
  void advance(const ActuatorSetpoints& setpoints, double dt_s, ActuatorState& state) const;
  ActuatorState initial_state() const;

 private:
  TailParams tail_;
  PropellerParams propeller_;
};

}  // namespace lauv::sim
