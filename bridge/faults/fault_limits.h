// What a link can carry, for the faults that put traffic on it: an inject, flood or garbage
// fault that could never fit is refused when it is added (at load, or live), naming the rate
// the link would need and the rate it has. What exceeds a bound at run time (the driver
// slowed the line down, several floods at once) is clamped and counted where it queues.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "can_frame.h"

namespace lauv::bridge {

// Worst-case bits of a frame on the wire, stuff bits and interframe space included
// (can-utils' canframelen CFL_WORSTCASE, as `lauv-hil jitter` counts bus load).
double can_frame_bits(const can::CanFrame& frame);
// Frames per second the bus carries at most, for frames like this one.
double can_frames_per_s(const can::CanFrame& frame, std::uint32_t bitrate_bit_s);

// The average size of a garbage fault's chunk (1 to 16 random bytes).
inline constexpr double kGarbageMeanChunkBytes = 8.5;

// Why `kind` sending `frame` (as written: frame_text) at rate_hz cannot fit the bus, or nothing.
std::optional<std::string> can_traffic_over_budget(const char* kind, const std::string& frame_text, const can::CanFrame& frame,
                                                   double rate_hz, std::uint32_t bitrate_bit_s);
// What a serial line carries at `baud`, 8N1.
inline double serial_line_bytes_per_s(int baud) { return baud / 10.0; }

}  // namespace lauv::bridge
