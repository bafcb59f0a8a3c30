// fin_slow: a fin's servo slew rate limited (a worn gear, a weak supply).
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct FinSlowParams final : FaultParams {
  double slew_deg_s = 0.0;
  void declare(ParamSchema& s) override { s.number("slew_deg_s", &slew_deg_s, 0.0, 1e300, "deg/s", "the servo's slew rate"); }
  std::optional<FaultProblem> missing(const std::set<std::string>&) const override {
    if (slew_deg_s > 0) return std::nullopt;
    return FaultProblem{FaultProblem::At::kParams, "params.slew_deg_s", "fin_slow needs slew_deg_s > 0"};
  }
};

class FinSlowEffect final : public FaultEffect {
 public:
  explicit FinSlowEffect(const FinSlowParams& p) : p_(p) {}
  void physics(const FaultEntry& e, PhysicsFaultInputs& in, double) const override {
    in.actuators.fins[static_cast<std::size_t>(std::max(e.spec.target.fin, 0))].slew_rate_rad_s = p_.slew_deg_s * sim::kRadPerDeg;
  }

 private:
  const FinSlowParams& p_;
};

inline constexpr FaultKind kFinSlowFault =
    fault_kind<FinSlowParams, FinSlowEffect>("fin_slow", "a fin's servo slew rate limited", {.fin = true});

}  // namespace lauv::bridge::kinds
