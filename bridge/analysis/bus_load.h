// Bus load of a capture at a given bitrate, the way can-utils' canbusload estimates it by
// default (canframelen.c, CFL_WORSTCASE): every frame costs its worst-case bits on the wire,
// stuff bits and the 3-bit interframe space included:
//   11-bit ID: (34 + 8n - 1) / 4 + 34 + 8n + 13 = 55 + 10n bits
//   29-bit ID: (54 + 8n - 1) / 4 + 54 + 8n + 13 = 80 + 10n bits
// with n the data bytes (integer division; 0 for a remote frame, which carries no data field).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "analysis/capture.h"

namespace lauv::bridge::analysis {

std::uint32_t worst_case_frame_bits(bool extended, std::uint8_t data_bytes);

struct BusLoad {
  std::string interface;
  std::uint64_t frames = 0;
  std::uint64_t bits = 0;          // sum of worst_case_frame_bits
  double duration_s = 0.0;         // last - first frame of the whole capture
  double average_load = 0.0;       // bits / (bitrate * duration); 0 when duration is 0
  double max_window_load = 0.0;    // max over 1-s windows (bits in window / bitrate)
  double max_window_start_s = 0.0; // start of that window, from the capture's first frame
};

// frames: time order. Windows are [t0 + k s, t0 + (k + 1) s) from the capture's first frame t0;
// a partial last window counts as if the bus were idle for the rest of it.
std::vector<BusLoad> compute_bus_load(const Capture& capture, const std::vector<CaptureFrame>& frames_in_time_order,
                                      std::uint32_t bitrate_bit_s);

}  // namespace lauv::bridge::analysis
