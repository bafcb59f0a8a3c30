#include "clock.h"

#include <ctime>

namespace lauv::bridge {

std::int64_t Clock::monotonic_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

double Clock::realtime_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

void Clock::start() {
  start_ns_ = monotonic_now_ns();
  first_start_ns_ = start_ns_;
  resync();
}

double Clock::resync() {
  if (!realtime_) return 0.0;
  const double before_s = wall_at_zero_s_;
  wall_at_zero_s_ = realtime_now_s() - wall_elapsed_s() / speedup_;
  return wall_at_zero_s_ - before_s;
}

double Clock::wall_elapsed_s() const {
  // While paused virtual time stands at the pause.
  const std::int64_t now_ns = paused_ ? paused_at_ns_ : monotonic_now_ns();
  return static_cast<double>(now_ns - start_ns_) * 1e-9 * speedup_;
}

void Clock::pause() {
  if (paused_) return;
  paused_ = true;
  paused_at_ns_ = monotonic_now_ns();
}

void Clock::resume() {
  if (!paused_) return;
  paused_ = false;
  start_ns_ += monotonic_now_ns() - paused_at_ns_;
  resync();
}

}  // namespace lauv::bridge
