// A raw SocketCAN socket on Boost.Asio: kernel receive filters, kernel receive timestamps
// (SO_TIMESTAMP), non-blocking sends, and survival of the interface going down, going
// away and coming back (the link closes and reopens itself every reopen_interval_s).
#pragma once

#include <linux/can.h>
#include <sys/socket.h>

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "can_frame.h"
#include "transport/can_controller_state.h"

namespace lauv::bridge {

struct ReceivedCanFrame {
  can::CanFrame frame;
  double wall_time_s = 0.0;  // CLOCK_REALTIME, from the kernel when it gave one
};

struct CanLinkCounters {
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_frames = 0;
  std::uint64_t tx_dropped = 0;     // queue full or link down: the frame never reached the bus
  std::uint64_t rx_errors = 0;      // CAN FD or truncated frames (error frames: controller())
  // Frames the kernel dropped because its receive queue was full (SO_RXQ_OVFL): a flood
  // beyond the receive budget overflows there, and is counted here.
  std::uint64_t rx_kernel_overflow = 0;
  std::uint64_t rx_budget_deferrals = 0;  // steps whose budget left frames in the kernel queue
  std::uint64_t link_losses = 0;
  std::uint64_t reopens = 0;
};

class SocketCanLink {
 public:
  using FrameHandler = std::function<void(const ReceivedCanFrame&)>;
  using LinkHandler = std::function<void(bool up, const std::string& why)>;
  using BatchHandler = std::function<void()>;  // after each batch of received frames
  using StateHandler = std::function<void(const CanControllerStateTracker::Change&)>;

  SocketCanLink(boost::asio::io_context& io, std::string interface, std::vector<can_filter> filters);
  ~SocketCanLink();
  SocketCanLink(const SocketCanLink&) = delete;
  SocketCanLink& operator=(const SocketCanLink&) = delete;

  // Opens the socket; returns an error message naming the interface, or nothing.
  std::optional<std::string> open();
  // Starts the link; on loss it reports down, retries, and reports up again.
  void start(FrameHandler on_frame, LinkHandler on_link, BatchHandler on_batch = {});
  // Frames are received as they arrive (the socket is watched on the loop), at most
  // receive_budget_frames a step; beyond it they wait in the kernel's receive queue until
  // the next begin_step(), or overflow it (counted).
  static constexpr std::size_t kDefaultReceiveBudgetFrames = 256;
  std::size_t receive_budget_frames = kDefaultReceiveBudgetFrames;
  void begin_step();
  // Returns false when the frame was dropped (counted).
  bool send(const can::CanFrame& frame);
  // The same for many frames in as few sendmmsg() calls as the socket allows; sent[i] says
  // whether frames[i] went.
  void send_many(const std::vector<can::CanFrame>& frames, std::vector<std::uint8_t>& sent);
  void close();
  // Called when an error frame reports a new controller state (can_controller_state.h).
  void on_controller_state(StateHandler handler) { on_state_ = std::move(handler); }
  CanControllerStateTracker& controller() { return controller_; }
  const CanControllerStateTracker& controller() const { return controller_; }

  bool up() const { return descriptor_.has_value(); }
  const std::string& interface() const { return interface_; }
  const CanLinkCounters& counters() const { return counters_; }
  double reopen_interval_s = 0.5;
  // After a wake that received frames, the socket is watched again this much later (a
  // flood's frames come in bursts of recvmmsg, not one wake each).
  double holdoff_s = 0.001;

 private:
  // Receives up to the budget left; true when the queue is empty (EAGAIN), false when the
  // budget ran out first (or the link was lost).
  bool drain();
  void watch();  // waits for the socket to be readable, then drains (within the budget)
  void take(const can_frame& raw, const mmsghdr& header);
  void lose(const std::string& why);
  void schedule_reopen();

  boost::asio::io_context& io_;
  std::string interface_;
  std::vector<can_filter> filters_;
  std::optional<boost::asio::posix::stream_descriptor> descriptor_;
  boost::asio::steady_timer reopen_timer_;
  boost::asio::steady_timer holdoff_timer_;
  FrameHandler on_frame_;
  LinkHandler on_link_;
  BatchHandler on_batch_;
  StateHandler on_state_;
  CanControllerStateTracker controller_;  // the interface's, across reopens
  CanLinkCounters counters_;
  bool stopping_ = false;
  std::size_t budget_left_ = kDefaultReceiveBudgetFrames;
  bool watching_ = false;
  bool deferred_this_step_ = false;
  std::uint64_t generation_ = 0;  // a socket closed under a pending wait is not read again
  std::uint64_t overflow_base_ = 0;  // dropped by earlier sockets (before a reopen)
  std::uint32_t overflow_now_ = 0;   // this socket's count, from the last cmsg
};

// True when this kernel can open CAN sockets at all (false on kernels without CAN).
bool kernel_has_can();

}  // namespace lauv::bridge
