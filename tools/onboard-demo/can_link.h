// A raw SocketCAN socket bound to one interface: non-blocking, classic CAN frames only.
// Errors name the interface and say what to do about them.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "can_frame.h"

namespace lauv::onboard {

class CanLinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CanLink {
 public:
  explicit CanLink(const std::string& interface_name);  // throws CanLinkError
  ~CanLink();
  CanLink(const CanLink&) = delete;
  CanLink& operator=(const CanLink&) = delete;

  // The next received frame, or nothing when none is waiting. Error frames and CAN FD
  // frames are not passed on. Throws CanLinkError on a socket error (interface gone, down).
  std::optional<can::CanFrame> receive();
  // Waits up to timeout_ms for a frame to arrive (false: timed out or interrupted by a signal).
  bool wait_readable(int timeout_ms);
  // Queues one frame. False when the kernel's transmit queue is full (the frame is dropped);
  // throws CanLinkError on any other error.
  bool send(const can::CanFrame& frame);

  const std::string& interface_name() const { return interface_name_; }
  // Frames the kernel dropped because this socket's receive queue was full (SO_RXQ_OVFL).
  std::uint32_t receive_queue_drops() const { return receive_queue_drops_; }

 private:
  [[noreturn]] void fail(const std::string& what, int error_number) const;

  std::string interface_name_;
  int fd_ = -1;
  std::uint32_t receive_queue_drops_ = 0;
};

}  // namespace lauv::onboard
