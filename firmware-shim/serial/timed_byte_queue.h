// Bytes a serial device has decided to send, each block at its own virtual time (replies
// after the device's latency, echoes). Stable by time: an echo and the reply it precedes
// keep their order. Shared by the polled twins so each does not keep its own copy.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "serial_twin.h"

namespace lauv::shim {

class TimedByteQueue {
 public:
  // decoded: the reply's decoded line, reported when the block goes out (empty: none).
  // line_echo: bytes the line itself returns (an RS-485 transceiver's echo), not the device's.
  void push(std::vector<std::uint8_t> bytes, double t_send_s, std::string decoded = {}, bool line_echo = false) {
    const auto at = std::upper_bound(blocks_.begin(), blocks_.end(), t_send_s,
                                     [](double t, const Block& b) { return t < b.t_send_s; });
    blocks_.insert(at, Block{t_send_s, std::move(bytes), std::move(decoded), line_echo});
  }

  // Writes every block due before t_end_s; returns the number of bytes written.
  std::size_t emit_due(double t_end_s, ByteSink& out, DecodedSink* decoded = nullptr) {
    std::size_t due = 0, bytes = 0;
    while (due < blocks_.size() && blocks_[due].t_send_s < t_end_s) {
      if (decoded != nullptr && !blocks_[due].decoded.empty())
        decoded->decoded(blocks_[due].t_send_s, false, blocks_[due].decoded);
      if (blocks_[due].line_echo) {
        out.write_line_echo(blocks_[due].bytes.data(), blocks_[due].bytes.size(), blocks_[due].t_send_s);
      } else {
        out.write(blocks_[due].bytes, blocks_[due].t_send_s);
      }
      bytes += blocks_[due].bytes.size();
      ++due;
    }
    blocks_.erase(blocks_.begin(), blocks_.begin() + static_cast<std::ptrdiff_t>(due));
    return bytes;
  }

  void clear() { blocks_.clear(); }
  bool empty() const { return blocks_.empty(); }

 private:
  struct Block {
    double t_send_s;
    std::vector<std::uint8_t> bytes;
    std::string decoded;
    bool line_echo = false;
  };
  std::vector<Block> blocks_;
};

}  // namespace lauv::shim
