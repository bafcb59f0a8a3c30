// The one clock. Everything in the bridge runs on virtual time t (seconds since the run
// started); the Clock says what t is now, when a virtual time is due, and what wall-clock
// stamp a log line carries:
//  - real time: t is paced to CLOCK_MONOTONIC (virtual time t is due at the wall instant
//    start + t + pauses; absolute deadlines, so the pace never drifts however late one
//    wake-up was); stamps are CLOCK_REALTIME.
//  - fast mode: t is whatever the scheduler reached (it never waits); stamps are the fixed
//    epoch + t, so the same scenario and seed give byte-identical logs.
// Nobody else reads the OS clock for pacing or stamps.
#pragma once

#include <cstdint>

namespace lauv::bridge {

// Fast mode stamps its logs with this epoch + virtual time (2023-11-14T22:13:20Z).
inline constexpr double kFastModeEpoch_s = 1700000000.0;

class Clock {
 public:
  // speedup: virtual seconds per wall second in real time (--speedup; 1: the vehicle's pace).
  explicit Clock(bool realtime, double speedup = 1.0) : realtime_(realtime), speedup_(speedup) {}
  void start();

  bool realtime() const { return realtime_; }
  double speedup() const { return speedup_; }
  // Virtual now: the wall's virtual time (real time) or the scheduler's (fast mode).
  double now_s() const { return realtime_ ? wall_elapsed_s() : fast_now_s_; }
  // Fast mode: the scheduler moves virtual time forward (never back).
  void advance_to(double t_s) {
    if (t_s > fast_now_s_) fast_now_s_ = t_s;
  }
  // The wall stamp of now, and of a virtual time (real time: CLOCK_REALTIME of the instant
  // it is due; fast mode: the epoch + t).
  double wall_now_s() const { return realtime_ ? realtime_now_s() : kFastModeEpoch_s + fast_now_s_; }
  // (No clock read: from the offset taken at the last resync().)
  double wall_at_s(double t_s) const { return realtime_ ? wall_at_zero_s_ + t_s / speedup_ : kFastModeEpoch_s + t_s; }
  // The virtual time of a CLOCK_REALTIME stamp (a kernel receive timestamp): real time only;
  // fast mode answers virtual now. No clock read: a flood's frames cost none (on some
  // kernels, User-Mode Linux's, a clock read is a system call).
  double virtual_of_wall_s(double wall_s) const { return realtime_ ? (wall_s - wall_at_zero_s_) * speedup_ : fast_now_s_; }
  // Takes the CLOCK_REALTIME of virtual time 0 anew (the runner does it once a step, and at
  // once when CLOCK_REALTIME is set: ClockStepWatch). Returns how far it moved: NTP's slew,
  // microseconds a step; a clock step, its size.
  double resync();

  // Has virtual time t_s come? Real time: its wall instant has passed; fast mode: the
  // scheduler has moved the clock to it.
  bool reached(double t_s) const { return realtime_ ? monotonic_now_ns() >= deadline_ns(t_s) : fast_now_s_ >= t_s; }
  // CLOCK_MONOTONIC nanoseconds at which virtual time t_s is due.
  std::int64_t deadline_ns(double t_s) const { return start_ns_ + static_cast<std::int64_t>(t_s / speedup_ * 1e9); }
  // How late now is for virtual time t_s (negative: early).
  double lateness_s(double t_s) const { return static_cast<double>(monotonic_now_ns() - deadline_ns(t_s)) * 1e-9; }
  // Virtual time elapsed on the wall since start (paused time excluded; x speedup).
  double wall_elapsed_s() const;
  // Wall seconds since start (for the real-time factor).
  double real_elapsed_s() const { return static_cast<double>(monotonic_now_ns() - first_start_ns_) * 1e-9; }

  // Pause: virtual time stands still; on resume every later deadline moves by the pause.
  void pause();
  void resume();
  bool paused() const { return paused_; }

  static std::int64_t monotonic_now_ns();
  static double realtime_now_s();  // CLOCK_REALTIME

 private:
  bool realtime_;
  double speedup_;
  std::int64_t start_ns_ = 0;
  std::int64_t first_start_ns_ = 0;
  double fast_now_s_ = 0.0;
  double wall_at_zero_s_ = 0.0;
  bool paused_ = false;
  std::int64_t paused_at_ns_ = 0;
};

}  // namespace lauv::bridge
