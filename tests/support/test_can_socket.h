// A raw CAN socket for end-to-end tests: the test plays the on-board computer's part.
#pragma once

#include <optional>
#include <string>

#include "can_frame.h"

namespace lauv::test {

class TestCanSocket {
 public:
  explicit TestCanSocket(const std::string& interface);  // throws when there is no such interface
  ~TestCanSocket();
  TestCanSocket(const TestCanSocket&) = delete;
  TestCanSocket& operator=(const TestCanSocket&) = delete;
  void send(const can::CanFrame& frame);
  std::optional<can::CanFrame> receive(double timeout_s);
  // Discards what is queued: the next receive sees frames sent from now on.
  void drain();
  // Receives until a frame with this ID arrives (or the timeout).
  std::optional<can::CanFrame> receive_id(std::uint32_t id, double timeout_s);
  // CLOCK_REALTIME at which the kernel received the last frame (0 when it gave none): a
  // loaded test process reads late, the stamp is still right.
  double last_stamp_s() const { return last_stamp_s_; }

 private:
  int fd_ = -1;
  double last_stamp_s_ = 0.0;
};

}  // namespace lauv::test
