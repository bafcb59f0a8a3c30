// The loop's one timer, armed to the earliest deadline of everything the scheduler holds
// (the next physics step, the runtimes' next departures and held input). Re-arming to the
// same deadline costs nothing; an earlier one (input whose reply is due sooner) re-arms.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <chrono>
#include <functional>

#include "runtime/bus_runtime.h"
#include "time/clock.h"

namespace lauv::bridge {

class DeadlineTimer {
 public:
  DeadlineTimer(boost::asio::io_context& io, const Clock& clock, std::function<void()> on_due)
      : timer_(io), clock_(clock), on_due_(std::move(on_due)) {}

  void arm(double t_s) {
    if (armed_ && t_s == armed_t_s_) return;
    armed_ = true;
    armed_t_s_ = t_s;
    timer_.expires_at(std::chrono::steady_clock::time_point(std::chrono::nanoseconds(clock_.deadline_ns(t_s))));
    timer_.async_wait([this](const boost::system::error_code& ec) {
      if (ec) return;  // re-armed or cancelled: the newer wait is the live one
      armed_ = false;
      on_due_();
    });
  }
  void cancel() {
    armed_ = false;
    timer_.cancel();
  }
  bool armed() const { return armed_; }

 private:
  boost::asio::steady_timer timer_;
  const Clock& clock_;
  std::function<void()> on_due_;
  bool armed_ = false;
  double armed_t_s_ = 0.0;
};

}  // namespace lauv::bridge
