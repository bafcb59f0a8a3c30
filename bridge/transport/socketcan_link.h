// A raw SocketCAN socket on Boost.Asio: kernel receive filters, kernel receive timestamps
// (SO_TIMESTAMP), non-blocking sends, and survival of the interface going down, going
// away and coming back (the link closes and reopens itself every reopen_interval_s).
#pragma once

#include <linux/can.h>
#include <sys/socket.h>

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <cstdint>
#include <deque>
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
  std::uint64_t tx_dropped = 0;     // retry queue full, refused or link down: the frame never reached the bus
  // The interface's transmit queue full (ENOBUFS, EAGAIN): frames wait in the link's retry
  // queue and go in order when it takes frames again. tx_retried: sent from there;
  // tx_retry_overflow: refused because kMaxRetryFrames already waited (also in tx_dropped).
  std::uint64_t tx_retried = 0;
  std::uint64_t tx_retry_overflow = 0;
  std::uint64_t rx_errors = 0;      // CAN FD or truncated frames (error frames: controller())
  // Frames the kernel dropped because its receive queue was full (SO_RXQ_OVFL): a flood
  // beyond the receive budget overflows there, and is counted here.
  std::uint64_t rx_kernel_overflow = 0;
  std::uint64_t rx_budget_deferrals = 0;  // steps whose budget left frames in the kernel queue
  std::uint64_t link_losses = 0;
  std::uint64_t reopens = 0;
  // With stamp_own_frames: the bus's copies of this host's frames (their kernel stamps), and
  // frames of remote nodes on the IDs we send (heard by the copies' socket, ignored).
  std::uint64_t tx_echoes = 0;
  std::uint64_t rx_others_on_own_ids = 0;
};

class SocketCanLink {
 public:
  using FrameHandler = std::function<void(const ReceivedCanFrame&)>;
  using LinkHandler = std::function<void(bool up, const std::string& why)>;
  using BatchHandler = std::function<void()>;  // after each batch of received frames
  using StateHandler = std::function<void(const CanControllerStateTracker::Change&)>;
  using SentLaterHandler = std::function<void(const can::CanFrame&)>;  // a frame of the retry queue went
  // The bus's copy of a frame this socket sent, stamped by the kernel when it went (the same
  // stamp candump's copy carries).
  using EchoHandler = std::function<void(const can::CanFrame&, double wall_time_s)>;
  // The retry queue's bound reached: called at the first frame dropped, once until it drains.
  using RetryOverflowHandler = std::function<void(std::size_t dropped)>;
  // Frames that waited in the retry queue and were dropped after all (the socket closed, or
  // refused for another reason): the first `frames` of the queue, in its order.
  using DroppedLaterHandler = std::function<void(std::size_t frames)>;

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
  // At the end of a run: takes what the kernel still holds for the socket (the copies of the
  // last frames sent, frames received in the last instant), whatever the step's budget.
  void take_remaining();
  // One frame at once, outside the retry queue (a refusal drops it); false when dropped
  // (counted). The runtime sends with send_many.
  bool send(const can::CanFrame& frame);
  // The same for many frames in as few sendmmsg() calls as the socket allows; sent[i] says
  // what became of frames[i]: kSent, kDropped, or kQueued (the interface's transmit queue is
  // full: it waits in the retry queue, behind any frame already there, and goes, in order,
  // when the queue takes frames again: on_sent_later then reports it).
  static constexpr std::uint8_t kDropped = 0, kSent = 1, kQueued = 2;
  void send_many(const std::vector<can::CanFrame>& frames, std::vector<std::uint8_t>& sent);
  // The retry queue's bound: a transmit queue that stays full (bus-off, no ACK) cannot take
  // the bridge's memory; beyond it frames are dropped, counted and reported.
  static constexpr std::size_t kMaxRetryFrames = 256;
  // ENOBUFS comes from the device's queue, which poll() does not see: retried this often.
  double retry_interval_s = 0.001;
  void on_sent_later(SentLaterHandler handler) { on_sent_later_ = std::move(handler); }
  void on_retry_overflow(RetryOverflowHandler handler) { on_retry_overflow_ = std::move(handler); }
  void on_dropped_later(DroppedLaterHandler handler) { on_dropped_later_ = std::move(handler); }
  std::size_t retry_waiting() const { return retry_.size(); }
  // Before open(): a second socket hears the bus's copies of the frames this host sends with
  // these IDs (standard), as candump's socket does: each goes to on_echo with its kernel stamp.
  void stamp_own_frames(std::vector<std::uint32_t> ids, EchoHandler on_echo) {
    own_ids_ = std::move(ids);
    on_echo_ = std::move(on_echo);
  }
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
  void watch_echoes();
  void drain_echoes();
  static constexpr int kMaxEchoBatchesPerWake = 64;  // 2048 copies: a wake's work stays bounded
  void lose(const std::string& why);
  void queue_for_retry(const std::vector<can::CanFrame>& frames, std::size_t from, std::vector<std::uint8_t>& sent);
  void arm_retry(bool wait_writable);
  void retry();
  void schedule_reopen();

  boost::asio::io_context& io_;
  std::string interface_;
  std::vector<can_filter> filters_;
  std::optional<boost::asio::posix::stream_descriptor> descriptor_;
  std::optional<boost::asio::posix::stream_descriptor> echo_descriptor_;  // with stamp_own_frames
  boost::asio::steady_timer reopen_timer_;
  boost::asio::steady_timer holdoff_timer_;
  FrameHandler on_frame_;
  LinkHandler on_link_;
  BatchHandler on_batch_;
  StateHandler on_state_;
  SentLaterHandler on_sent_later_;
  EchoHandler on_echo_;
  std::vector<std::uint32_t> own_ids_;
  RetryOverflowHandler on_retry_overflow_;
  DroppedLaterHandler on_dropped_later_;
  std::deque<can::CanFrame> retry_;
  boost::asio::steady_timer retry_timer_;
  bool retry_armed_ = false;
  bool retry_overflowing_ = false;  // dropped since the retry queue was last empty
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
