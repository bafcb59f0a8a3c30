// What a device twin may see: the vehicle's truth (to sample), the actuators' actual state
// (to report) and the set-points in force, and in a world of several vehicles the other
// vehicles' acoustic modems. Read-only: a twin's set-point changes are outputs
// (TwinOutput::set_setpoints). Handed to the twins by the bridge; twins keep no pointer to it.
#pragma once

#include <span>
#include <string>

#include "actuator_dynamics.h"
#include "vehicle_params.h"
#include "vehicle_state.h"

namespace lauv::shim {

// Another vehicle's Micro-Modem in the same world (lauv-hil run --world): the address it
// answers to and where its transducer is at the time of the DeviceWorld. Empty in a world of one.
struct AcousticPeer {
  std::string vehicle;  // its name (for events)
  int address = 0;      // its SRC; 0: it does not answer
  sim::Vector3 transducer_ned_m = sim::Vector3::Zero();
};

struct DeviceWorld {
  const sim::VehicleState& truth;
  const sim::ActuatorState& actuators;
  const sim::ActuatorSetpoints& setpoints;
  const sim::EnvironmentParams& environment;
  std::span<const AcousticPeer> acoustic_peers{};
};

}  // namespace lauv::shim
