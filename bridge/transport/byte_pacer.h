// Paces bytes at a serial line's baud rate, as a UART would send them: 10 bit times per
// byte (8N1), one after the other, never before the device started sending them.
// Virtual time in, virtual departure times out; the link writes what is due.
//
// The queue is bounded like a real transmit path (kDefaultCapacityBytes, the size of
// Linux's serial transmit buffer): a block that does not fit is dropped whole and counted,
// as a device's write to a full UART buffer fails. Push is O(log n) in the blocks waiting,
// pop O(1) per byte: no byte's departure is stored, only the block on the wire's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <vector>

namespace lauv::bridge {

struct BytePacerCounters {
  std::uint64_t blocks_dropped = 0;  // did not fit in the queue (the device's write failed)
  std::uint64_t bytes_dropped = 0;
  std::size_t max_queued_bytes = 0;  // high-water mark
};

class BytePacer {
 public:
  static constexpr std::size_t kDefaultCapacityBytes = 4096;

  explicit BytePacer(int baud = 115200, int bits_per_byte = 10, std::size_t capacity_bytes = kDefaultCapacityBytes) {
    set_baud(baud, bits_per_byte);
    capacity_bytes_ = capacity_bytes;
  }
  void set_baud(int baud, int bits_per_byte = 10);
  double byte_time_s() const { return byte_time_s_; }
  std::size_t capacity_bytes() const { return capacity_bytes_; }

  // The line starts sending `bytes` at t_send_s, or when the line is free. Blocks are sent
  // whole and in the order of their start times (equal times: in push order): one due
  // earlier than a block still waiting (a delayed reply) goes first; a block already on the
  // wire is never interrupted. Returns false (counted) when the block does not fit.
  bool push(const std::uint8_t* bytes, std::size_t n, double t_send_s);
  // Moves the bytes whose transmission has started by t_s into out; returns how many.
  std::size_t pop_due(double t_s, std::vector<std::uint8_t>& out);
  // When the next queued byte starts (infinity when idle).
  double next_departure_s() const;
  // When the bridge next writes to the line: a new block's first byte at its departure, then
  // chunk_bytes at a time (a UART FIFO's worth: the driver reads in such chunks anyway), so a
  // reply costs a few wakes, not one per byte.
  double next_write_s(std::size_t chunk_bytes) const;
  bool empty() const { return queued_bytes_ == 0; }
  std::size_t queued() const { return queued_bytes_; }
  void clear();  // (a byte on the wire still finishes)
  const BytePacerCounters& counters() const { return counters_; }

 private:
  struct Block {
    std::vector<std::uint8_t> bytes;
    std::size_t sent = 0;  // bytes already handed to the line
    double departure_s = 0.0;  // of its first byte (the block on the wire only)
  };
  // Takes the first waiting block onto the wire if it has started by t_s.
  bool start_next(double t_s);

  std::multimap<double, std::vector<std::uint8_t>> waiting_;  // by start time; equal keys keep push order
  Block on_wire_;
  bool wire_busy_ = false;  // on_wire_ has bytes left
  std::size_t queued_bytes_ = 0;
  std::size_t capacity_bytes_ = kDefaultCapacityBytes;
  double byte_time_s_ = 0.0;
  double wire_free_at_s_ = 0.0;  // when the last byte already handed to the line has left
  BytePacerCounters counters_;
};

}  // namespace lauv::bridge
