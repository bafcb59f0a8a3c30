#include "test_can_socket.h"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <linux/sockios.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/time.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <stdexcept>

namespace lauv::test {

TestCanSocket::TestCanSocket(const std::string& interface) {
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) throw std::runtime_error("no CAN sockets in this kernel (run the test under tools/with-vcan)");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(interface.c_str()));
  if (addr.can_ifindex == 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    ::close(fd_);
    throw std::runtime_error("cannot bind to " + interface);
  }
}

TestCanSocket::~TestCanSocket() {
  if (fd_ >= 0) ::close(fd_);
}

void TestCanSocket::send(const can::CanFrame& frame) {
  can_frame raw{};
  raw.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u);
  raw.len = frame.len;
  std::memcpy(raw.data, frame.data.data(), 8);
  if (::write(fd_, &raw, sizeof raw) != static_cast<ssize_t>(sizeof raw)) throw std::runtime_error("CAN write failed");
}

std::optional<can::CanFrame> TestCanSocket::receive(double timeout_s) {
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(timeout_s * 1000)) <= 0) return std::nullopt;
  can_frame raw{};
  if (::read(fd_, &raw, sizeof raw) != static_cast<ssize_t>(sizeof raw)) return std::nullopt;
  can::CanFrame f;
  f.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
  f.id = raw.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  f.len = raw.len;
  std::memcpy(f.data.data(), raw.data, 8);
  timeval stamp{};
  last_stamp_s_ = ::ioctl(fd_, SIOCGSTAMP, &stamp) == 0 ? static_cast<double>(stamp.tv_sec) + 1e-6 * static_cast<double>(stamp.tv_usec) : 0.0;
  return f;
}

void TestCanSocket::drain() {
  while (receive(0.0)) {
  }
}

std::optional<can::CanFrame> TestCanSocket::receive_id(std::uint32_t id, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    const double left = std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
    const auto f = receive(std::max(0.001, left));
    if (f && f->id == id) return f;
  }
  return std::nullopt;
}

}  // namespace lauv::test
