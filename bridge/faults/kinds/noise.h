// noise: extra white noise N(0, sigma) on a reading (target.field).
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct NoiseParams final : FaultParams {
  double sigma = 0.0;
  void declare(ParamSchema& s) override { s.number("sigma", &sigma, 0.0, 1e300, "the field's", "standard deviation"); }
  std::optional<FaultProblem> missing(const std::set<std::string>&) const override {
    if (sigma > 0) return std::nullopt;
    return FaultProblem{FaultProblem::At::kParams, "params.sigma", "noise needs sigma > 0"};
  }
};

class NoiseEffect final : public FaultEffect {
 public:
  explicit NoiseEffect(const NoiseParams& p) : p_(p) {}
  void sample(FaultEntry& e, SampleView& s) override { offset_field(s.view, s.field, p_.sigma * e.random.normal()); }

 private:
  const NoiseParams& p_;
};

inline constexpr FaultKind kNoiseFault = fault_kind<NoiseParams, NoiseEffect>(
    "noise", "extra white noise on a reading", {.device = true, .field = true}, /*samples=*/true);

}  // namespace lauv::bridge::kinds
