#include "fault_limits.h"

#include <fmt/format.h>

namespace lauv::bridge {

double can_frame_bits(const can::CanFrame& frame) {
  const double data_bits = frame.remote ? 0.0 : 10.0 * frame.len;
  return (frame.extended ? 80.0 : 55.0) + data_bits;
}

double can_frames_per_s(const can::CanFrame& frame, std::uint32_t bitrate_bit_s) {
  return static_cast<double>(bitrate_bit_s) / can_frame_bits(frame);
}

std::optional<std::string> can_traffic_over_budget(const char* kind, const std::string& frame_text, const can::CanFrame& frame,
                                                   double rate_hz, std::uint32_t bitrate_bit_s) {
  const double max_hz = can_frames_per_s(frame, bitrate_bit_s);
  if (rate_hz <= max_hz) return std::nullopt;
  return fmt::format("{} of {} at {} Hz needs {:.0f} bit/s; the bus carries {} bit/s, at most {:.0f} such frames per second", kind,
                     frame_text, rate_hz, rate_hz * can_frame_bits(frame), bitrate_bit_s, max_hz);
}

}  // namespace lauv::bridge
