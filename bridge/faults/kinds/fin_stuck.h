// fin_stuck: a fin jammed at angle_deg, or where it is at activation.
#pragma once

#include <numbers>
#include <optional>

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct FinStuckParams final : FaultParams {
  std::optional<double> angle_deg;
  void declare(ParamSchema& s) override { s.number("angle_deg", &angle_deg, -90.0, 90.0, "deg", "where it is jammed"); }
};

class FinStuckEffect final : public FaultEffect {
 public:
  explicit FinStuckEffect(const FinStuckParams& p) : p_(p) {}
  void on_activate(FaultEntry& e, FaultEngine&, const FaultActivation& a) override {
    stuck_rad_ = p_.angle_deg ? *p_.angle_deg * std::numbers::pi / 180.0
                              : a.physics.fin_angle_rad(static_cast<std::size_t>(e.spec.target.fin));
  }
  void physics(const FaultEntry& e, PhysicsFaultInputs& in, double) const override {
    in.actuators.fins[static_cast<std::size_t>(std::max(e.spec.target.fin, 0))].stuck_rad = stuck_rad_;
  }

 private:
  const FinStuckParams& p_;
  std::optional<double> stuck_rad_;
};

inline constexpr FaultKind kFinStuckFault = fault_kind<FinStuckParams, FinStuckEffect>(
    "fin_stuck", "a fin jammed at angle_deg (default: where it is)", {.fin = true});

}  // namespace lauv::bridge::kinds
