#include "socketcan_link.h"

#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>

#include <fmt/format.h>

#include "config/data_paths.h"

namespace lauv::bridge {

namespace {
double realtime_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

std::string errno_text(const char* what, const std::string& iface) {
  return fmt::format("{} on {}: {}", what, iface, std::strerror(errno));
}

// A classic frame as the socket gave it, in our terms.
can::CanFrame frame_of(const can_frame& raw) {
  can::CanFrame f;
  f.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
  f.remote = (raw.can_id & CAN_RTR_FLAG) != 0;
  f.id = raw.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  f.len = std::min<std::uint8_t>(raw.len, 8);
  std::memcpy(f.data.data(), raw.data, f.len);
  return f;
}

// The kernel's SO_TIMESTAMP of a received message (CLOCK_REALTIME), if it gave one.
std::optional<double> kernel_stamp_s(msghdr msg) {
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMP) {
      timeval tv{};
      std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
      return static_cast<double>(tv.tv_sec) + static_cast<double>(tv.tv_usec) * 1e-6;
    }
  }
  return std::nullopt;
}
}  // namespace

bool kernel_has_can() {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

SocketCanLink::SocketCanLink(boost::asio::io_context& io, std::string interface, std::vector<can_filter> filters)
    : io_(io),
      interface_(std::move(interface)),
      filters_(std::move(filters)),
      reopen_timer_(io),
      holdoff_timer_(io),
      retry_timer_(io) {}

SocketCanLink::~SocketCanLink() {
  stopping_ = true;
  close();
}

std::optional<std::string> SocketCanLink::open() {
  if (interface_.empty() || interface_.size() >= IFNAMSIZ) return fmt::format("bad CAN interface name '{}'", interface_);
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int socket_errno = errno;  // before tool_command()'s file reads
    return fmt::format("cannot open a CAN socket ({}): this kernel has no SocketCAN; run under {}", std::strerror(socket_errno),
                       tool_command("with-vcan"));
  }
  auto fail = [&](const char* what) {
    std::string message = errno_text(what, interface_);
    ::close(fd);
    return message;
  };
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface_.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) return fail("no such CAN interface");
  const int ifindex = ifr.ifr_ifindex;
  if (::ioctl(fd, SIOCGIFFLAGS, &ifr) < 0) return fail("cannot read the interface flags");
  if (!(ifr.ifr_flags & IFF_UP)) {
    ::close(fd);
    return fmt::format("CAN interface {} is down", interface_);
  }
  if (!filters_.empty() &&
      ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters_.data(), static_cast<socklen_t>(filters_.size() * sizeof(can_filter))) < 0)
    return fail("cannot set CAN filters");
  // The controller's state changes as error frames (never a data frame: no filter passes them).
  const can_err_mask_t error_mask = can_state_error_mask();
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &error_mask, sizeof error_mask) < 0)
    return fail("cannot set the CAN error filter");
  const int on = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0) return fail("cannot enable SO_TIMESTAMP");
  if (::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) return fail("cannot enable SO_RXQ_OVFL");
  const int rcvbuf = 1 << 20;  // ride out bursts while a step computes
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) return fail("cannot bind");
  if (on_echo_) {
    // A second socket hears the bus's copies of our frames as candump's does (the same kernel
    // stamp); its queue and its drops are its own, so the receive socket's budget and its
    // overflow count stay the bus's input alone.
    const int echo_fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (echo_fd < 0) return fail("cannot open the socket for the copies of its own frames");
    std::vector<can_filter> own;
    for (const std::uint32_t id : own_ids_) own.push_back({id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
    const can_err_mask_t no_errors = 0;
    const bool ok = (own.empty() || ::setsockopt(echo_fd, SOL_CAN_RAW, CAN_RAW_FILTER, own.data(),
                                                 static_cast<socklen_t>(own.size() * sizeof(can_filter))) == 0) &&
                    ::setsockopt(echo_fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &no_errors, sizeof no_errors) == 0 &&
                    ::setsockopt(echo_fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) == 0 &&
                    ::bind(echo_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    ::setsockopt(echo_fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    if (!ok) {
      ::close(echo_fd);
      return fail("cannot set up the socket for the copies of its own frames");
    }
    echo_descriptor_.emplace(io_, echo_fd);
  }
  descriptor_.emplace(io_, fd);
  return std::nullopt;
}

void SocketCanLink::start(FrameHandler on_frame, LinkHandler on_link, BatchHandler on_batch) {
  on_frame_ = std::move(on_frame);
  on_link_ = std::move(on_link);
  on_batch_ = std::move(on_batch);
  if (!up()) {
    schedule_reopen();
  } else {
    watch();
    watch_echoes();
  }
}

void SocketCanLink::close() {
  reopen_timer_.cancel();
  holdoff_timer_.cancel();
  retry_timer_.cancel();
  retry_armed_ = false;
  counters_.tx_dropped += retry_.size();  // waiting for a socket that is gone: never sent
  const std::size_t never_sent = retry_.size();
  retry_.clear();
  if (never_sent > 0 && on_dropped_later_) on_dropped_later_(never_sent);
  retry_overflowing_ = false;
  ++generation_;
  watching_ = false;
  overflow_base_ += overflow_now_;
  overflow_now_ = 0;
  if (descriptor_) {
    boost::system::error_code ignored;
    descriptor_->close(ignored);
    descriptor_.reset();
  }
  if (echo_descriptor_) {
    boost::system::error_code ignored;
    echo_descriptor_->close(ignored);
    echo_descriptor_.reset();
  }
}

void SocketCanLink::begin_step() {
  // A new step's budget: what waited in the kernel's queue comes first, then the socket is
  // watched again. The queue's errors (interface down) show here too.
  budget_left_ = receive_budget_frames;
  deferred_this_step_ = false;
  if (!descriptor_) return;
  if (!drain() && descriptor_ && !deferred_this_step_) {
    deferred_this_step_ = true;
    ++counters_.rx_budget_deferrals;
  }
  watch();
}

void SocketCanLink::take_remaining() {
  if (!descriptor_) return;
  budget_left_ = receive_budget_frames;
  drain();
  drain_echoes();
}

void SocketCanLink::watch() {
  // Input on arrival: one wake per burst (recvmmsg takes what is there), none while the
  // step's budget is spent (a flood waits in the kernel's queue, not in our loop).
  if (!descriptor_ || watching_ || stopping_ || budget_left_ == 0) return;
  watching_ = true;
  descriptor_->async_wait(boost::asio::posix::descriptor_base::wait_read,
                          [this, generation = generation_](const boost::system::error_code& ec) {
                            watching_ = false;
                            if (ec || generation != generation_ || !descriptor_) return;
                            if (!drain() && descriptor_ && !deferred_this_step_) {
                              deferred_this_step_ = true;
                              ++counters_.rx_budget_deferrals;
                            }
                            // Moderation, as a NIC's: after a wake that took frames the socket is
                            // watched again only after holdoff_s, so a flood costs a wake per
                            // burst, not per frame. A frame's time is its kernel stamp, so the
                            // wait moves nothing: it still acts at its arrival.
                            if (holdoff_s <= 0.0) {
                              watch();
                              return;
                            }
                            holdoff_timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>(holdoff_s)));
                            holdoff_timer_.async_wait([this, generation](const boost::system::error_code& e) {
                              if (!e && generation == generation_) watch();
                            });
                          });
}

namespace {
// One recvmmsg() takes up to this many frames (one system call instead of one per frame).
constexpr unsigned kBatchFrames = 32;
struct ReceiveBatch {
  std::array<can_frame, kBatchFrames> frames{};
  std::array<iovec, kBatchFrames> iov{};
  struct alignas(cmsghdr) Control {
    char bytes[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(std::uint32_t))];
  };
  std::array<Control, kBatchFrames> control{};
  std::array<mmsghdr, kBatchFrames> headers{};
  void prepare(unsigned n) {
    for (unsigned i = 0; i < n; ++i) {
      iov[i] = {&frames[i], sizeof(can_frame)};
      headers[i] = {};
      headers[i].msg_hdr.msg_iov = &iov[i];
      headers[i].msg_hdr.msg_iovlen = 1;
      headers[i].msg_hdr.msg_control = control[i].bytes;
      headers[i].msg_hdr.msg_controllen = sizeof control[i].bytes;
    }
  }
};
}  // namespace

bool SocketCanLink::drain() {
  static thread_local ReceiveBatch batch;
  bool received_any = false;
  auto done = [&](bool empty) {
    if (received_any && on_batch_) on_batch_();
    return empty;
  };
  while (descriptor_) {
    if (budget_left_ == 0) return done(false);
    const unsigned want = static_cast<unsigned>(std::min<std::size_t>(budget_left_, kBatchFrames));
    batch.prepare(want);
    const int got = ::recvmmsg(descriptor_->native_handle(), batch.headers.data(), want, MSG_DONTWAIT, nullptr);
    if (got < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return done(true);
      if (errno == EINTR) continue;
      lose(std::strerror(errno));
      return done(false);
    }
    budget_left_ -= static_cast<std::size_t>(got);
    for (int i = 0; i < got; ++i) {
      received_any = true;
      take(batch.frames[static_cast<unsigned>(i)], batch.headers[static_cast<unsigned>(i)]);
    }
    if (static_cast<unsigned>(got) < want) return done(true);  // the queue is empty
  }
  return done(false);
}

void SocketCanLink::take(const can_frame& raw, const mmsghdr& header) {
  ReceivedCanFrame rx;
  msghdr msg = header.msg_hdr;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
      // The socket's running count of drops when this frame was queued.
      std::memcpy(&overflow_now_, CMSG_DATA(c), sizeof overflow_now_);
      counters_.rx_kernel_overflow = overflow_base_ + overflow_now_;
    }
  }
  const auto stamp_s = kernel_stamp_s(header.msg_hdr);
  rx.wall_time_s = stamp_s ? *stamp_s : realtime_now_s();  // no clock read per stamped frame
  if (header.msg_len < sizeof raw) {
    ++counters_.rx_errors;  // a CAN FD or truncated frame: not ours to interpret
    return;
  }
  if (raw.can_id & CAN_ERR_FLAG) {
    std::array<std::uint8_t, 8> details{};
    std::memcpy(details.data(), raw.data, details.size());
    const auto change = controller_.on_error_frame(raw.can_id, details);
    if (change && on_state_) on_state_(*change);
    return;
  }
  rx.frame = frame_of(raw);
  ++counters_.rx_frames;
  if (on_frame_) on_frame_(rx);
}

bool SocketCanLink::send(const can::CanFrame& frame) {
  if (!descriptor_) {
    ++counters_.tx_dropped;
    return false;
  }
  can_frame raw{};
  raw.can_id = frame.id | (frame.error ? CAN_ERR_FLAG : frame.extended ? CAN_EFF_FLAG : 0u) | (frame.remote ? CAN_RTR_FLAG : 0u);
  raw.len = frame.len;
  std::memcpy(raw.data, frame.data.data(), frame.len);
  const ssize_t n = ::write(descriptor_->native_handle(), &raw, sizeof raw);
  if (n == static_cast<ssize_t>(sizeof raw)) {
    ++counters_.tx_frames;
    return true;
  }
  ++counters_.tx_dropped;
  if (n < 0 && (errno == ENETDOWN || errno == ENODEV || errno == ENXIO)) lose(std::strerror(errno));
  return false;
}

namespace {
void to_raw(const can::CanFrame& f, can_frame& raw) {
  raw = can_frame{};
  raw.can_id = f.id | (f.error ? CAN_ERR_FLAG : f.extended ? CAN_EFF_FLAG : 0u) | (f.remote ? CAN_RTR_FLAG : 0u);
  raw.len = f.len;
  std::memcpy(raw.data, f.data.data(), f.len);
}

bool transmit_queue_full(int error_number) { return error_number == ENOBUFS || error_number == EAGAIN || error_number == EWOULDBLOCK; }
bool link_gone(int error_number) { return error_number == ENETDOWN || error_number == ENODEV || error_number == ENXIO; }
}  // namespace

void SocketCanLink::send_many(const std::vector<can::CanFrame>& frames, std::vector<std::uint8_t>& sent) {
  sent.assign(frames.size(), kDropped);
  if (!descriptor_) {
    counters_.tx_dropped += frames.size();
    return;
  }
  // Frames already waiting go first: these wait behind them, in order.
  if (!retry_.empty()) return queue_for_retry(frames, 0, sent);
  static thread_local std::vector<can_frame> raw;
  static thread_local std::vector<iovec> iov;
  static thread_local std::vector<mmsghdr> headers;
  raw.resize(frames.size());
  iov.resize(frames.size());
  headers.assign(frames.size(), mmsghdr{});
  for (std::size_t i = 0; i < frames.size(); ++i) {
    to_raw(frames[i], raw[i]);
    iov[i] = {&raw[i], sizeof(can_frame)};
    headers[i].msg_hdr.msg_iov = &iov[i];
    headers[i].msg_hdr.msg_iovlen = 1;
  }
  std::size_t at = 0;
  while (at < frames.size()) {
    if (!descriptor_) {
      counters_.tx_dropped += frames.size() - at;
      return;
    }
    const int n = ::sendmmsg(descriptor_->native_handle(), headers.data() + at, static_cast<unsigned>(frames.size() - at),
                             MSG_DONTWAIT);
    if (n > 0) {
      for (int k = 0; k < n; ++k) sent[at + static_cast<std::size_t>(k)] = kSent;
      counters_.tx_frames += static_cast<std::uint64_t>(n);
      at += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && transmit_queue_full(errno)) {
      const bool writable_wait = errno != ENOBUFS;  // EAGAIN: the socket's own buffer, which poll() sees
      queue_for_retry(frames, at, sent);
      arm_retry(writable_wait);
      return;
    }
    // Refused for another reason (or the link is gone): this frame is dropped and counted.
    ++counters_.tx_dropped;
    if (n < 0 && link_gone(errno)) lose(std::strerror(errno));
    ++at;
  }
}

void SocketCanLink::queue_for_retry(const std::vector<can::CanFrame>& frames, std::size_t from, std::vector<std::uint8_t>& sent) {
  std::size_t dropped = 0;
  for (std::size_t i = from; i < frames.size(); ++i) {
    if (retry_.size() >= kMaxRetryFrames) {
      ++dropped;
      continue;
    }
    retry_.push_back(frames[i]);
    sent[i] = kQueued;
  }
  counters_.tx_dropped += dropped;
  counters_.tx_retry_overflow += dropped;
  if (dropped > 0 && !retry_overflowing_) {
    retry_overflowing_ = true;
    if (on_retry_overflow_) on_retry_overflow_(dropped);
  }
}

void SocketCanLink::arm_retry(bool wait_writable) {
  if (retry_armed_ || !descriptor_ || retry_.empty()) return;
  retry_armed_ = true;
  const std::uint64_t generation = generation_;
  if (wait_writable) {
    descriptor_->async_wait(boost::asio::posix::descriptor_base::wait_write,
                            [this, generation](const boost::system::error_code& ec) {
                              if (ec || generation != generation_) return;
                              retry_armed_ = false;
                              retry();
                            });
    return;
  }
  retry_timer_.expires_after(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(retry_interval_s)));
  retry_timer_.async_wait([this, generation](const boost::system::error_code& ec) {
    if (ec || generation != generation_) return;
    retry_armed_ = false;
    retry();
  });
}

// On the loop: the waiting frames, oldest first, as many as the interface takes now.
void SocketCanLink::retry() {
  constexpr std::size_t kRetryBatch = 32;
  std::array<can_frame, kRetryBatch> raw{};
  std::array<iovec, kRetryBatch> iov{};
  std::array<mmsghdr, kRetryBatch> headers{};
  while (!retry_.empty() && descriptor_) {
    const std::size_t count = std::min(retry_.size(), kRetryBatch);
    for (std::size_t i = 0; i < count; ++i) {
      to_raw(retry_[i], raw[i]);
      iov[i] = {&raw[i], sizeof(can_frame)};
      headers[i] = mmsghdr{};
      headers[i].msg_hdr.msg_iov = &iov[i];
      headers[i].msg_hdr.msg_iovlen = 1;
    }
    const int n = ::sendmmsg(descriptor_->native_handle(), headers.data(), static_cast<unsigned>(count), MSG_DONTWAIT);
    if (n > 0) {
      for (int k = 0; k < n; ++k) {
        const can::CanFrame frame = retry_.front();
        retry_.pop_front();
        ++counters_.tx_frames;
        ++counters_.tx_retried;
        if (on_sent_later_) on_sent_later_(frame);
      }
      if (retry_.empty()) retry_overflowing_ = false;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && transmit_queue_full(errno)) {
      arm_retry(errno != ENOBUFS);
      return;
    }
    ++counters_.tx_dropped;  // refused for another reason: dropped, the next one tried
    retry_.pop_front();
    if (on_dropped_later_) on_dropped_later_(1);
    if (n < 0 && link_gone(errno)) lose(std::strerror(errno));
  }
}

void SocketCanLink::lose(const std::string& why) {
  if (!descriptor_) return;
  ++counters_.link_losses;
  close();
  if (on_link_) on_link_(false, why);
  schedule_reopen();
}

void SocketCanLink::schedule_reopen() {
  if (stopping_) return;
  reopen_timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(reopen_interval_s)));
  reopen_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || stopping_) return;
    if (const auto error = open()) {
      schedule_reopen();
      return;
    }
    ++counters_.reopens;
    if (on_link_) on_link_(true, "reopened");
    watch();
    watch_echoes();
  });
}

void SocketCanLink::watch_echoes() {
  if (!echo_descriptor_ || stopping_) return;
  echo_descriptor_->async_wait(boost::asio::posix::descriptor_base::wait_read,
                               [this, generation = generation_](const boost::system::error_code& ec) {
                                 if (ec || generation != generation_ || !echo_descriptor_) return;
                                 drain_echoes();
                                 watch_echoes();
                               });
}

// The copies of the frames this host sent (MSG_DONTROUTE: made on this host; another
// process here sending on our IDs is told apart by the runtime's matching) to on_echo.
void SocketCanLink::drain_echoes() {
  static thread_local ReceiveBatch batch;
  for (int calls = 0; echo_descriptor_ && calls < kMaxEchoBatchesPerWake; ++calls) {
    batch.prepare(kBatchFrames);
    const int got = ::recvmmsg(echo_descriptor_->native_handle(), batch.headers.data(), kBatchFrames, MSG_DONTWAIT, nullptr);
    if (got <= 0) return;
    for (int i = 0; i < got; ++i) {
      const mmsghdr& header = batch.headers[static_cast<unsigned>(i)];
      const can_frame& raw = batch.frames[static_cast<unsigned>(i)];
      if (header.msg_len < sizeof raw) continue;
      if ((header.msg_hdr.msg_flags & MSG_DONTROUTE) == 0) {  // a remote node on one of our IDs
        ++counters_.rx_others_on_own_ids;
        continue;
      }
      ++counters_.tx_echoes;
      const auto stamp_s = kernel_stamp_s(header.msg_hdr);
      if (on_echo_) on_echo_(frame_of(raw), stamp_s ? *stamp_s : realtime_now_s());
    }
    if (static_cast<unsigned>(got) < kBatchFrames) return;
  }
}

}  // namespace lauv::bridge
