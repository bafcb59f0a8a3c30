#include "pacer.h"

#include <ctime>

namespace lauv::bridge {

std::int64_t Pacer::monotonic_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

double Pacer::realtime_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

void Pacer::start() { start_ns_ = monotonic_now_ns(); }

void Pacer::pause() {
  if (paused_) return;
  paused_ = true;
  paused_at_ns_ = monotonic_now_ns();
}

void Pacer::resume() {
  if (!paused_) return;
  paused_ = false;
  start_ns_ += monotonic_now_ns() - paused_at_ns_;
}

}  // namespace lauv::bridge
