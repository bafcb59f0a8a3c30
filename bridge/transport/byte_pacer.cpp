#include "byte_pacer.h"

#include <algorithm>
#include <limits>

namespace lauv::bridge {

void BytePacer::set_baud(int baud, int bits_per_byte) {
  byte_time_s_ = baud > 0 ? static_cast<double>(bits_per_byte) / static_cast<double>(baud) : 0.0;
}

bool BytePacer::push(const std::uint8_t* bytes, std::size_t n, double t_send_s) {
  if (n == 0) return true;
  if (n > capacity_bytes_ - queued_bytes_) {
    ++counters_.blocks_dropped;
    counters_.bytes_dropped += n;
    return false;
  }
  // upper_bound: after the blocks due at the same time, before those due later.
  waiting_.emplace_hint(waiting_.upper_bound(t_send_s), t_send_s, std::vector<std::uint8_t>(bytes, bytes + n));
  queued_bytes_ += n;
  counters_.max_queued_bytes = std::max(counters_.max_queued_bytes, queued_bytes_);
  return true;
}

bool BytePacer::start_next(double t_s) {
  if (waiting_.empty()) return false;
  const auto first = waiting_.begin();
  const double departure_s = std::max(first->first, wire_free_at_s_);
  if (departure_s > t_s) return false;
  on_wire_.bytes = std::move(first->second);
  on_wire_.sent = 0;
  on_wire_.departure_s = departure_s;
  waiting_.erase(first);
  wire_busy_ = true;
  return true;
}

std::size_t BytePacer::pop_due(double t_s, std::vector<std::uint8_t>& out) {
  std::size_t n = 0;
  while (wire_busy_ || start_next(t_s)) {
    Block& b = on_wire_;
    // Byte i of the block starts at departure + i byte times.
    while (b.sent < b.bytes.size()) {
      const double departure_s = b.departure_s + static_cast<double>(b.sent) * byte_time_s_;
      if (departure_s > t_s) return n;
      out.push_back(b.bytes[b.sent]);
      wire_free_at_s_ = departure_s + byte_time_s_;  // that byte is on the wire now
      ++b.sent;
      --queued_bytes_;
      ++n;
    }
    wire_busy_ = false;
  }
  return n;
}

double BytePacer::next_departure_s() const {
  if (wire_busy_) return on_wire_.departure_s + static_cast<double>(on_wire_.sent) * byte_time_s_;
  if (waiting_.empty()) return std::numeric_limits<double>::infinity();
  return std::max(waiting_.begin()->first, wire_free_at_s_);
}

double BytePacer::next_write_s(std::size_t chunk_bytes) const {
  if (!wire_busy_ || chunk_bytes <= 1) return next_departure_s();
  const std::size_t last = std::min(on_wire_.sent + chunk_bytes - 1, on_wire_.bytes.size() - 1);
  return on_wire_.departure_s + static_cast<double>(last) * byte_time_s_;
}

void BytePacer::clear() {
  waiting_.clear();
  on_wire_.bytes.clear();
  on_wire_.sent = 0;
  wire_busy_ = false;
  queued_bytes_ = 0;
}

}  // namespace lauv::bridge
