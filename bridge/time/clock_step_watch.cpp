#include "clock_step_watch.h"

#include <sys/timerfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <limits>

namespace lauv::bridge {

ClockStepWatch::ClockStepWatch(boost::asio::io_context& io) : descriptor_(io) {}

ClockStepWatch::~ClockStepWatch() { stop(); }

std::optional<std::string> ClockStepWatch::start(std::function<void()> on_step) {
  const int fd = ::timerfd_create(CLOCK_REALTIME, TFD_NONBLOCK | TFD_CLOEXEC);
  if (fd < 0) return std::string("cannot watch CLOCK_REALTIME for steps (timerfd_create): ") + std::strerror(errno);
  descriptor_.assign(fd);
  on_step_ = std::move(on_step);
  if (!arm()) {
    const std::string error = std::string("cannot watch CLOCK_REALTIME for steps (timerfd_settime): ") + std::strerror(errno);
    stop();
    return error;
  }
  wait();
  return std::nullopt;
}

void ClockStepWatch::stop() {
  boost::system::error_code ignored;
  if (descriptor_.is_open()) descriptor_.close(ignored);
}

// An absolute expiry far away: the timer never fires, it only gets cancelled by a step.
bool ClockStepWatch::arm() {
  itimerspec spec{};
  spec.it_value.tv_sec = std::numeric_limits<time_t>::max() / 2;
  return ::timerfd_settime(descriptor_.native_handle(), TFD_TIMER_ABSTIME | TFD_TIMER_CANCEL_ON_SET, &spec, nullptr) == 0;
}

void ClockStepWatch::wait() {
  descriptor_.async_wait(boost::asio::posix::descriptor_base::wait_read, [this](const boost::system::error_code& ec) {
    if (ec) return;  // closed
    std::uint64_t expirations = 0;
    const ssize_t n = ::read(descriptor_.native_handle(), &expirations, sizeof expirations);
    if (n < 0 && errno == ECANCELED) {
      ++steps_;
      if (!arm()) return;  // cannot re-arm: no more notices (steps stay counted up to here)
      if (on_step_) on_step_();
    }
    wait();
  });
}

}  // namespace lauv::bridge
