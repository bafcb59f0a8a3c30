// What a device twin may see and touch: the vehicle's truth (to sample), the actuators'
// actual state (to report) and their set-points (to command). Handed to the twins by the
// bridge every step; twins keep no pointer to it.
#pragma once

#include "actuator_dynamics.h"
#include "vehicle_params.h"
#include "vehicle_state.h"

namespace lauv::shim {

struct DeviceWorld {
  const sim::VehicleState& truth;
  const sim::ActuatorState& actuators;
  sim::ActuatorSetpoints& setpoints;
  const sim::EnvironmentParams& environment;
};

}  // namespace lauv::shim
