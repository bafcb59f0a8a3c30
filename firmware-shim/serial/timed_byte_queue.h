// Bytes a serial device has decided to send, each block at its own virtual time (replies
// after the device's latency, echoes), on the one TimedQueue: an echo and the reply it
// precedes keep their order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "serial_twin.h"
#include "timed_queue.h"

namespace lauv::shim {

class TimedByteQueue {
 public:
  // decoded: the reply's decoded line, reported when the block goes out (empty: none).
  // line_echo: bytes the line itself returns (an RS-485 transceiver's echo), not the device's.
  void push(std::vector<std::uint8_t> bytes, double t_send_s, std::string decoded = {}, bool line_echo = false) {
    blocks_.push(t_send_s, Block{std::move(bytes), std::move(decoded), line_echo});
  }

  // Writes every block due before t_end_s; returns the number of bytes written.
  std::size_t emit_due(double t_end_s, TwinOutput& out, DecodedSink* decoded = nullptr) {
    std::size_t bytes = 0;
    blocks_.pop_before(t_end_s, [&](double t_send_s, Block block) {
      if (decoded != nullptr && !block.decoded.empty()) decoded->decoded(t_send_s, false, block.decoded);
      if (block.line_echo) {
        out.write_line_echo(block.bytes.data(), block.bytes.size(), t_send_s);
      } else {
        out.write(block.bytes, t_send_s);
      }
      bytes += block.bytes.size();
    });
    return bytes;
  }

  void clear() { blocks_.clear(); }
  bool empty() const { return blocks_.empty(); }
  double next_time_s() const { return blocks_.next_time_s(); }

 private:
  struct Block {
    std::vector<std::uint8_t> bytes;
    std::string decoded;
    bool line_echo = false;
  };
  TimedQueue<Block> blocks_;
};

}  // namespace lauv::shim
