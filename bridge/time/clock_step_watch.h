// Notices CLOCK_REALTIME being set (date -s, an NTP step, a PTP servo's jump) the moment it
// happens: a timerfd armed on CLOCK_REALTIME with TFD_TIMER_CANCEL_ON_SET is cancelled by the
// kernel on every discontinuous change. The loop runs on CLOCK_MONOTONIC and never notices a
// step by itself; what does follow CLOCK_REALTIME is the mapping of kernel receive stamps to
// virtual time and the logs' wall stamps, so the runner takes the new offset at once.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace lauv::bridge {

class ClockStepWatch {
 public:
  explicit ClockStepWatch(boost::asio::io_context& io);
  ~ClockStepWatch();
  ClockStepWatch(const ClockStepWatch&) = delete;
  ClockStepWatch& operator=(const ClockStepWatch&) = delete;

  // Starts watching; on_step runs in the io_context after each step. An error (no timerfd
  // here) is returned, and then nothing is watched.
  std::optional<std::string> start(std::function<void()> on_step);
  void stop();
  std::uint64_t steps() const { return steps_; }

 private:
  bool arm();
  void wait();

  boost::asio::posix::stream_descriptor descriptor_;
  std::function<void()> on_step_;
  std::uint64_t steps_ = 0;
};

}  // namespace lauv::bridge
