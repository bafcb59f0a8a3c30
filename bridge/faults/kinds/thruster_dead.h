// thruster_dead: the motor does not turn (its speed decays to 0).
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

class ThrusterDeadEffect final : public FaultEffect {
 public:
  explicit ThrusterDeadEffect(const NoParams&) {}
  void physics(const FaultEntry&, PhysicsFaultInputs& in, double) const override { in.actuators.motor_dead = true; }
};

inline constexpr FaultKind kThrusterDeadFault =
    fault_kind<NoParams, ThrusterDeadEffect>("thruster_dead", "the motor does not turn", {});

}  // namespace lauv::bridge::kinds
