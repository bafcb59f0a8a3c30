#include "byte_pacer.h"

#include <algorithm>
#include <limits>

namespace lauv::bridge {

void BytePacer::set_baud(int baud, int bits_per_byte) {
  byte_time_s_ = baud > 0 ? static_cast<double>(bits_per_byte) / static_cast<double>(baud) : 0.0;
}

void BytePacer::push(const std::uint8_t* bytes, std::size_t n, double t_send_s) {
  double t = std::max(t_send_s, line_free_at_s_);
  for (std::size_t i = 0; i < n; ++i) {
    queue_.push_back({t, bytes[i]});
    t += byte_time_s_;
  }
  line_free_at_s_ = t;
}

std::size_t BytePacer::pop_due(double t_s, std::vector<std::uint8_t>& out) {
  std::size_t n = 0;
  while (!queue_.empty() && queue_.front().departure_s <= t_s) {
    out.push_back(queue_.front().value);
    queue_.pop_front();
    ++n;
  }
  return n;
}

double BytePacer::next_departure_s() const {
  return queue_.empty() ? std::numeric_limits<double>::infinity() : queue_.front().departure_s;
}

}  // namespace lauv::bridge
