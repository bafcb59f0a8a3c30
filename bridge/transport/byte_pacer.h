// Paces bytes at a serial line's baud rate, as a UART would send them: 10 bit times per
// byte (8N1), one after the other, never before the device started sending them.
// Virtual time in, virtual departure times out; the link writes what is due.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

namespace lauv::bridge {

class BytePacer {
 public:
  explicit BytePacer(int baud = 115200, int bits_per_byte = 10) { set_baud(baud, bits_per_byte); }
  void set_baud(int baud, int bits_per_byte = 10);
  double byte_time_s() const { return byte_time_s_; }

  // The line starts sending `bytes` at t_send_s, or when the line is free. Blocks are sent
  // whole and in the order of their start times: one due earlier than a block still waiting
  // (a delayed reply) goes first; a block already on the wire is never interrupted.
  void push(const std::uint8_t* bytes, std::size_t n, double t_send_s);
  // Moves the bytes whose transmission has started by t_s into out; returns how many.
  std::size_t pop_due(double t_s, std::vector<std::uint8_t>& out);
  // When the next queued byte starts (infinity when idle).
  double next_departure_s() const;
  bool empty() const { return queue_.empty(); }
  std::size_t queued() const { return queue_.size(); }
  void clear() { queue_.clear(); }  // (a byte on the wire still finishes)

 private:
  struct QueuedByte {
    double departure_s;
    std::uint8_t value;
    double block_start_s;  // when its block asked to start
    bool first_of_block;
  };
  std::deque<QueuedByte> queue_;
  double byte_time_s_ = 0.0;
  double line_free_at_s_ = 0.0;  // when the last queued byte has left
  double wire_free_at_s_ = 0.0;  // when the last byte already handed to the line has left
};

}  // namespace lauv::bridge
