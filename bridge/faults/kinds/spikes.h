// spikes: outliers of +-magnitude on a fraction (probability) of a reading's samples.
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct SpikesParams final : FaultParams {
  double magnitude = 0.0;
  double probability = 1.0;
  void declare(ParamSchema& s) override {
    s.number("magnitude", &magnitude, -1e300, 1e300, "the field's", "the outlier's size")
        .number("probability", &probability, 0.0, 1.0, "", "per sample")
        .apply_order({"probability", "magnitude"});
  }
  std::optional<FaultProblem> missing(const std::set<std::string>& given) const override {
    if (given.count("magnitude")) return std::nullopt;
    return FaultProblem{FaultProblem::At::kParams, "params.magnitude", "spikes needs magnitude"};
  }
};

class SpikesEffect final : public FaultEffect {
 public:
  explicit SpikesEffect(const SpikesParams& p) : p_(p) {}
  void sample(FaultEntry& e, SampleView& s) override {
    if (e.random.uniform() >= p_.probability) return;
    offset_field(s.view, s.field, e.random.uniform() < 0.5 ? -p_.magnitude : p_.magnitude);
    ++e.frames_touched;
  }

 private:
  const SpikesParams& p_;
};

inline constexpr FaultKind kSpikesFault = fault_kind<SpikesParams, SpikesEffect>(
    "spikes", "outliers of +-magnitude on a fraction of the samples", {.device = true, .field = true}, /*samples=*/true);

}  // namespace lauv::bridge::kinds
