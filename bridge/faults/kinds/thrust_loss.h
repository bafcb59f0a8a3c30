// thrust_loss: a fouled or damaged propeller gives `value` (0..1) of its thrust.
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct ThrustLossParams final : FaultParams {
  double value = 0.0;  // the fraction of the thrust left
  void declare(ParamSchema& s) override { s.number("value", &value, -1e300, 1e300, "", "the fraction of the thrust left"); }
  std::optional<FaultProblem> missing(const std::set<std::string>& given) const override {
    if (given.count("value") && value >= 0.0 && value <= 1.0) return std::nullopt;
    return FaultProblem{FaultProblem::At::kParams, "params.value", "thrust_loss needs value in [0, 1] (the thrust left)"};
  }
};

class ThrustLossEffect final : public FaultEffect {
 public:
  explicit ThrustLossEffect(const ThrustLossParams& p) : p_(p) {}
  void physics(const FaultEntry&, PhysicsFaultInputs& in, double) const override { in.actuators.thrust_fraction *= p_.value; }

 private:
  const ThrustLossParams& p_;
};

inline constexpr FaultKind kThrustLossFault = fault_kind<ThrustLossParams, ThrustLossEffect>(
    "thrust_loss", "the propeller gives `value` (0..1) of its thrust", {});

}  // namespace lauv::bridge::kinds
