// bias: a reading (target.field) offset by value.
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct BiasParams final : FaultParams {
  double value = 0.0;  // in the field's unit
  void declare(ParamSchema& s) override { s.number("value", &value, -1e300, 1e300, "the field's", "added to the reading"); }
  std::optional<FaultProblem> missing(const std::set<std::string>& given) const override {
    if (given.count("value")) return std::nullopt;
    return FaultProblem{FaultProblem::At::kParams, "params.value", "bias needs value"};
  }
};

class BiasEffect final : public FaultEffect {
 public:
  explicit BiasEffect(const BiasParams& p) : p_(p) {}
  void sample(FaultEntry&, SampleView& s) override { offset_field(s.view, s.field, p_.value); }

 private:
  const BiasParams& p_;
};

inline constexpr FaultKind kBiasFault = fault_kind<BiasParams, BiasEffect>(
    "bias", "a reading offset by value", {.device = true, .field = true}, /*samples=*/true);

}  // namespace lauv::bridge::kinds
