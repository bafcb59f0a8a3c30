#include "byte_pacer.h"

#include <algorithm>
#include <limits>

namespace lauv::bridge {

void BytePacer::set_baud(int baud, int bits_per_byte) {
  byte_time_s_ = baud > 0 ? static_cast<double>(bits_per_byte) / static_cast<double>(baud) : 0.0;
}

void BytePacer::push(const std::uint8_t* bytes, std::size_t n, double t_send_s) {
  if (n == 0) return;
  // Where it goes: before the first waiting block that asked to start later (never inside a
  // block, never before the front block, whose first byte may be on the wire already).
  std::size_t at = queue_.size();
  for (std::size_t i = 1; i < queue_.size(); ++i) {
    if (queue_[i].first_of_block && queue_[i].block_start_s > t_send_s) {
      at = i;
      break;
    }
  }
  if (!queue_.empty() && queue_.front().first_of_block && queue_.front().block_start_s > t_send_s)
    at = 0;  // nothing of it has left yet: the new block is due first
  std::vector<QueuedByte> block(n);
  for (std::size_t i = 0; i < n; ++i) block[i] = {0.0, bytes[i], t_send_s, i == 0};
  queue_.insert(queue_.begin() + static_cast<std::ptrdiff_t>(at), block.begin(), block.end());
  // Departures from the insertion point on: each block at its start or when the line is free.
  double free_at = at == 0 ? wire_free_at_s_ : queue_[at - 1].departure_s + byte_time_s_;
  for (std::size_t i = at; i < queue_.size(); ++i) {
    queue_[i].departure_s = queue_[i].first_of_block ? std::max(queue_[i].block_start_s, free_at) : free_at;
    free_at = queue_[i].departure_s + byte_time_s_;
  }
  line_free_at_s_ = free_at;
}

std::size_t BytePacer::pop_due(double t_s, std::vector<std::uint8_t>& out) {
  std::size_t n = 0;
  while (!queue_.empty() && queue_.front().departure_s <= t_s) {
    out.push_back(queue_.front().value);
    wire_free_at_s_ = queue_.front().departure_s + byte_time_s_;  // that byte is on the wire now
    queue_.pop_front();
    ++n;
  }
  return n;
}

double BytePacer::next_departure_s() const {
  return queue_.empty() ? std::numeric_limits<double>::infinity() : queue_.front().departure_s;
}

}  // namespace lauv::bridge
