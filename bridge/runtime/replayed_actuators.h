// A replayed node stands in for the device that moves an actuator: with the MCU's twin off,
// the recorded MCU_ThrusterStatus.ActualRpm is the simulated motor's set-point; with the
// SCU's, SCU_FinStatus.FinNActual are the fins' set-points. The physics then moves as the
// recorded vehicle did, so the sensors live on the bus agree with the replayed frames (the
// motor and servo models lag them by their time constants).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "actuator_dynamics.h"
#include "can_frame.h"
#include "dbc.h"

namespace lauv::bridge {

class ReplayedActuators {
 public:
  // nodes: the replayed ones; those that drive no actuator (sensors) are ignored.
  ReplayedActuators(const can::Database& dbc, const std::vector<std::string>& nodes);
  // The set-points a replayed frame commands: true when it is a status frame of a replayed
  // actuator node (then `setpoints` holds its values).
  bool apply(const can::CanFrame& frame, sim::ActuatorSetpoints& setpoints) const;
  bool any() const { return thruster_status_ != nullptr || fin_status_ != nullptr; }

 private:
  const can::MessageDef* thruster_status_ = nullptr;
  const can::SignalDef* actual_rpm_ = nullptr;
  const can::MessageDef* fin_status_ = nullptr;
  std::vector<const can::SignalDef*> fin_actual_;  // Fin0Actual, Fin1Actual, ... as the DBC has them
};

}  // namespace lauv::bridge
