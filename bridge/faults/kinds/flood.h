// flood: a babbling node, sending a CAN frame or serial bytes at rate_hz.
#pragma once

#include "traffic.h"

namespace lauv::bridge::kinds {

struct FloodParams final : TrafficParams {
  std::optional<FaultProblem> missing(const std::set<std::string>& given) const override {
    if (auto problem = one_of_frame_or_bytes("flood", given)) return problem;
    if (rate_hz > 0) return std::nullopt;
    return FaultProblem{FaultProblem::At::kParams, "params.rate_hz", "flood needs rate_hz > 0"};
  }
  std::optional<std::string> over_budget(const LinkBudget& link) const override {
    if (frame.empty()) return std::nullopt;
    return can_traffic_over_budget("flood", frame, can_frame, rate_hz, link.can_bitrate_bit_s);
  }
};

class FloodEffect final : public TrafficEffect {
 public:
  explicit FloodEffect(const FloodParams& p) : TrafficEffect(p) {}
};

inline constexpr FaultKind kFloodFault = fault_kind<FloodParams, FloodEffect>(
    "flood", "a babbling node sending a frame (CAN) or bytes (serial) at rate_hz", {});

}  // namespace lauv::bridge::kinds
