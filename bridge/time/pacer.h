// The one clock: virtual time, paced to CLOCK_MONOTONIC in real-time mode. Virtual time t
// is due at the wall instant start + t (absolute deadlines: the pace never drifts, however
// late one wake-up was); fast mode never waits. Nobody else reads the OS clock for pacing.
#pragma once

#include <cstdint>

namespace lauv::bridge {

class Pacer {
 public:
  explicit Pacer(bool realtime) : realtime_(realtime) {}
  void start();

  bool realtime() const { return realtime_; }
  // CLOCK_MONOTONIC nanoseconds at which virtual time t_s is due.
  std::int64_t deadline_ns(double t_s) const { return start_ns_ + static_cast<std::int64_t>(t_s * 1e9); }
  // How late now is for virtual time t_s (negative: early).
  double lateness_s(double t_s) const { return static_cast<double>(monotonic_now_ns() - deadline_ns(t_s)) * 1e-9; }
  // Virtual time elapsed on the wall since start (for the real-time factor).
  double wall_elapsed_s() const { return static_cast<double>(monotonic_now_ns() - start_ns_) * 1e-9; }

  // Pause: virtual time stands still; on resume every later deadline moves by the pause.
  void pause();
  void resume();
  bool paused() const { return paused_; }

  static std::int64_t monotonic_now_ns();
  static double realtime_now_s();  // CLOCK_REALTIME, for log timestamps

 private:
  bool realtime_;
  std::int64_t start_ns_ = 0;
  bool paused_ = false;
  std::int64_t paused_at_ns_ = 0;
};

}  // namespace lauv::bridge
