#include "analysis/bus_load.h"

#include <algorithm>
#include <stdexcept>

namespace lauv::bridge::analysis {

std::uint32_t worst_case_frame_bits(bool extended, std::uint8_t data_bytes) {
  const std::uint32_t data_bits = 8u * std::min<std::uint32_t>(data_bytes, 8u);
  const std::uint32_t stuffed_region_bits = (extended ? 54u : 34u) + data_bits;  // SOF .. CRC, the bits stuffing covers
  return (stuffed_region_bits - 1) / 4 + stuffed_region_bits + 13u;             // + CRC delimiter, ACK, EOF, IFS
}

std::vector<BusLoad> compute_bus_load(const Capture& capture, const std::vector<CaptureFrame>& frames, std::uint32_t bitrate_bit_s) {
  if (bitrate_bit_s == 0) throw std::invalid_argument("the bitrate must be positive");
  std::vector<BusLoad> loads(capture.interfaces.size());
  for (std::size_t i = 0; i < loads.size(); ++i) loads[i].interface = capture.interfaces[i];
  if (frames.empty()) return loads;

  constexpr std::int64_t kWindowNs = 1'000'000'000;
  const std::int64_t t0 = frames.front().time_ns;
  const double bitrate = static_cast<double>(bitrate_bit_s);
  std::vector<std::int64_t> window(loads.size(), -1);
  std::vector<std::uint64_t> window_bits(loads.size(), 0);
  auto close_window = [&](std::size_t i) {
    const double load = static_cast<double>(window_bits[i]) / bitrate;
    if (load > loads[i].max_window_load) {
      loads[i].max_window_load = load;
      loads[i].max_window_start_s = static_cast<double>(window[i]);
    }
  };
  for (const CaptureFrame& f : frames) {
    const std::size_t i = f.interface_index;
    const std::uint32_t bits = worst_case_frame_bits(f.extended, f.data_length);
    ++loads[i].frames;
    loads[i].bits += bits;
    const std::int64_t k = (f.time_ns - t0) / kWindowNs;
    if (k != window[i]) {
      if (window[i] >= 0) close_window(i);
      window[i] = k;
      window_bits[i] = 0;
    }
    window_bits[i] += bits;
  }
  const double duration_s = static_cast<double>(frames.back().time_ns - t0) * 1e-9;
  for (std::size_t i = 0; i < loads.size(); ++i) {
    if (window[i] >= 0) close_window(i);
    loads[i].duration_s = duration_s;
    loads[i].average_load = duration_s > 0.0 ? static_cast<double>(loads[i].bits) / (bitrate * duration_s) : 0.0;
  }
  return loads;
}

}  // namespace lauv::bridge::analysis
