// current: the water current is current_ned_m_s while the fault is on; the environment's
// (as configured or `ctl set`) again when it ends.
#pragma once

#include <cmath>

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct CurrentParams final : FaultParams {
  sim::Vector3 current_ned_m_s = sim::Vector3::Zero();
  void declare(ParamSchema& s) override {
    s.vector3("current_ned_m_s", &current_ned_m_s, -1e300, 1e300, "m/s", "north, east, down").check([this]() -> std::string {
      const double speed = std::hypot(current_ned_m_s.x(), current_ned_m_s.y(), current_ned_m_s.z());
      if (speed <= kMaxWaterCurrent_m_s) return "";
      return fmt::format("a current of {} m/s is above {} m/s, not water the LAUV can be in", speed, kMaxWaterCurrent_m_s);
    });
  }
  std::optional<FaultProblem> missing(const std::set<std::string>& given) const override {
    if (given.count("current_ned_m_s")) return std::nullopt;
    return FaultProblem{FaultProblem::At::kParams, "params.current_ned_m_s", "current needs current_ned_m_s [n, e, d]"};
  }
};

class CurrentEffect final : public FaultEffect {
 public:
  explicit CurrentEffect(const CurrentParams& p) : p_(p) {}
  void physics(const FaultEntry&, PhysicsFaultInputs& in, double) const override { in.current_ned_m_s = p_.current_ned_m_s; }

 private:
  const CurrentParams& p_;
};

inline constexpr FaultKind kCurrentFault = fault_kind<CurrentParams, CurrentEffect>(
    "current", "the water current changes (restored when cleared)", {});

}  // namespace lauv::bridge::kinds
