// leak: water in the hull: weight growing at rate_N_s up to max_N, at position_m from the CB.
#pragma once

#include <cmath>

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct LeakParams final : FaultParams {
  double rate_N_s = 0.0;
  double max_N = 0.0;
  sim::Vector3 position_m = sim::Vector3::Zero();
  void declare(ParamSchema& s) override {
    s.number("rate_N_s", &rate_N_s, 0.0, kMaxLeakRate_N_s, "N/s", "how fast the water comes in")
        .number("max_N", &max_N, 0.0, kMaxLeakWeight_N, "N", "the most water")
        .vector3("position_m", &position_m, -1e300, 1e300, "m", "where, from the CB")
        .check([this]() -> std::string {
          for (double x : position_m)
            if (std::abs(x) > kMaxLeakOffset_m) return fmt::format("{} m is out of range [-{}, {}]", x, kMaxLeakOffset_m, kMaxLeakOffset_m);
          return "";
        });
  }
  std::optional<FaultProblem> missing(const std::set<std::string>&) const override {
    if (rate_N_s > 0 && max_N > 0) return std::nullopt;
    return FaultProblem{FaultProblem::At::kParams, "params.rate_N_s", "leak needs rate_N_s > 0 and max_N > 0"};
  }
};

class LeakEffect final : public FaultEffect {
 public:
  explicit LeakEffect(const LeakParams& p) : p_(p) {}
  void physics(const FaultEntry& e, PhysicsFaultInputs& in, double t_s) const override {
    in.leak_N += std::min(p_.max_N, p_.rate_N_s * (t_s - e.on_s));
    in.leak_at_m = p_.position_m;
  }

 private:
  const LeakParams& p_;
};

inline constexpr FaultKind kLeakFault = fault_kind<LeakParams, LeakEffect>(
    "leak", "water in the hull: weight growing at rate_N_s up to max_N", {});

}  // namespace lauv::bridge::kinds
