// inject: put a CAN frame (ID#DATA) or serial bytes on the link, once or at rate_hz.
#pragma once

#include "traffic.h"

namespace lauv::bridge::kinds {

struct InjectParams final : TrafficParams {
  std::optional<FaultProblem> missing(const std::set<std::string>& given) const override {
    return one_of_frame_or_bytes("inject", given);
  }
  std::optional<std::string> over_budget(const LinkBudget& link) const override {
    if (!frame.empty()) {
      if (rate_hz <= 0.0) return std::nullopt;
      return can_traffic_over_budget("inject", frame, can_frame, rate_hz, link.can_bitrate_bit_s);
    }
    if (link.serial_baud <= 0 || bytes.empty()) return std::nullopt;
    const double line_bytes_per_s = serial_line_bytes_per_s(link.serial_baud);
    if (bytes.size() > link.serial_queue_bytes)
      return fmt::format("inject of {} bytes at once does not fit the line's {}-byte buffer", bytes.size(), link.serial_queue_bytes);
    const double need_bytes_per_s = static_cast<double>(bytes.size()) * rate_hz;
    if (rate_hz > 0.0 && need_bytes_per_s > line_bytes_per_s)
      return fmt::format("inject of {} bytes at {} Hz needs {:.0f} bytes/s; the line carries {:.0f} bytes/s at {} baud", bytes.size(),
                         rate_hz, need_bytes_per_s, line_bytes_per_s, link.serial_baud);
    return std::nullopt;
  }
};

class InjectEffect final : public TrafficEffect {
 public:
  explicit InjectEffect(const InjectParams& p) : TrafficEffect(p) {}
};

inline constexpr FaultKind kInjectFault = fault_kind<InjectParams, InjectEffect>(
    "inject", "put a frame (ID#DATA) or bytes on the link, once or at rate_hz", {});

}  // namespace lauv::bridge::kinds
