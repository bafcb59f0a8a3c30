// drift: a reading (target.field) offset by rate per second since activation.
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct DriftParams final : FaultParams {
  double rate = 0.0;  // the field's unit per second
  void declare(ParamSchema& s) override { s.number("rate", &rate, -1e300, 1e300, "the field's per s", "the offset's growth"); }
  std::optional<FaultProblem> missing(const std::set<std::string>& given) const override {
    if (given.count("rate")) return std::nullopt;
    return FaultProblem{FaultProblem::At::kParams, "params.rate", "drift needs rate (per second)"};
  }
};

class DriftEffect final : public FaultEffect {
 public:
  explicit DriftEffect(const DriftParams& p) : p_(p) {}
  void sample(FaultEntry&, SampleView& s) override { offset_field(s.view, s.field, p_.rate * s.elapsed_s); }

 private:
  const DriftParams& p_;
};

inline constexpr FaultKind kDriftFault = fault_kind<DriftParams, DriftEffect>(
    "drift", "a reading offset growing at rate per second", {.device = true, .field = true}, /*samples=*/true);

}  // namespace lauv::bridge::kinds
