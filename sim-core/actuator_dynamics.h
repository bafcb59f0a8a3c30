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

// A set-point that takes effect part-way through a step: a command that arrived at virtual
// time t_s (the actuators integrate the old set-point up to t_s and this one after it).
struct TimedSetpoints {
  double t_s = 0.0;
  ActuatorSetpoints setpoints;
};

// Hardware failures of the actuators (fault injection): what the servo or motor really does
// whatever it is told. Defaults: healthy.
struct FinFault {
  std::optional<double> stuck_rad;        // jammed at this angle
  std::optional<double> slew_rate_rad_s;  // slower servo (a worn gear, a weak supply)
};
struct ActuatorFaults {
  std::vector<FinFault> fins;    // one per fin; missing entries are healthy
  bool motor_dead = false;       // the motor does not turn (speed decays to 0)
  bool motor_reversed = false;   // wired backwards: turns the other way at the commanded speed
  double thrust_fraction = 1.0;  // fouled/damaged propeller: this fraction of the healthy thrust
  bool any() const;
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
  void advance(const ActuatorSetpoints& setpoints, double dt_s, ActuatorState& state,
               const ActuatorFaults& faults = {}) const;
  ActuatorState initial_state() const;

 private:
  TailParams tail_;
  PropellerParams propeller_;
};

}  // namespace lauv::sim
