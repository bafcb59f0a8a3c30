// thruster_reversed: the motor is wired backwards and turns the other way.
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

class ThrusterReversedEffect final : public FaultEffect {
 public:
  explicit ThrusterReversedEffect(const NoParams&) {}
  void physics(const FaultEntry&, PhysicsFaultInputs& in, double) const override { in.actuators.motor_reversed = true; }
};

inline constexpr FaultKind kThrusterReversedFault =
    fault_kind<NoParams, ThrusterReversedEffect>("thruster_reversed", "the motor turns the wrong way", {});

}  // namespace lauv::bridge::kinds
