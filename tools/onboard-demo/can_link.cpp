#include "can_link.h"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "config/data_paths.h"

namespace lauv::onboard {

namespace {

std::string hint_for(int error_number, const std::string& interface_name) {
  switch (error_number) {
    case EAFNOSUPPORT:
    case EPROTONOSUPPORT:
      return fmt::format(" (this kernel has no SocketCAN: load can and can-raw, or run under {})",
                         lauv::bridge::tool_command("with-vcan"));
    case ENODEV:
    case ENXIO:
      return fmt::format(" (create it: ip link add dev {0} type vcan && ip link set up {0}; or run under "
                         "{1} -i {0})",
                         interface_name, lauv::bridge::tool_command("with-vcan"));
    case ENETDOWN:
      return fmt::format(" (bring it up: ip link set up {})", interface_name);
    default: return "";
  }
}

}  // namespace

void CanLink::fail(const std::string& what, int error_number) const {
  throw CanLinkError(fmt::format("CAN interface {}: {}: {}{}", interface_name_, what, std::strerror(error_number),
                                 hint_for(error_number, interface_name_)));
}

CanLink::CanLink(const std::string& interface_name) : interface_name_(interface_name) {
  if (interface_name.empty() || interface_name.size() >= IFNAMSIZ)
    throw CanLinkError(fmt::format("CAN interface '{}': not a valid interface name", interface_name));
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) fail("cannot open a raw CAN socket", errno);
  try {
    ifreq request{};
    std::memcpy(request.ifr_name, interface_name.c_str(), interface_name.size() + 1);
    if (::ioctl(fd_, SIOCGIFINDEX, &request) < 0) fail("no such interface", errno);
    const int interface_index = request.ifr_ifindex;
    if (::ioctl(fd_, SIOCGIFFLAGS, &request) < 0) fail("cannot read the interface flags", errno);
    if (!(request.ifr_flags & IFF_UP)) fail("interface is down", ENETDOWN);

    // Count the frames the kernel drops for us: a silent gap would look like lost frames.
    const int enable = 1;
    if (::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &enable, sizeof enable) < 0)
      fail("cannot enable SO_RXQ_OVFL", errno);

    sockaddr_can address{};
    address.can_family = AF_CAN;
    address.can_ifindex = interface_index;
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) < 0)
      fail("cannot bind the CAN socket", errno);
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

CanLink::~CanLink() {
  if (fd_ >= 0) ::close(fd_);
}

std::optional<can::CanFrame> CanLink::receive() {
  for (;;) {
    can_frame raw{};
    iovec io{&raw, sizeof raw};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr message{};
    message.msg_iov = &io;
    message.msg_iovlen = 1;
    message.msg_control = control;
    message.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &message, 0);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return std::nullopt;
      if (errno == EINTR) continue;
      fail("receive failed", errno);
    }
    for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL)
        std::memcpy(&receive_queue_drops_, CMSG_DATA(c), sizeof receive_queue_drops_);
    }
    if (n != static_cast<ssize_t>(sizeof raw)) continue;  // not a classic CAN frame
    if (raw.can_id & CAN_ERR_FLAG) continue;
    can::CanFrame frame;
    frame.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
    frame.remote = (raw.can_id & CAN_RTR_FLAG) != 0;
    frame.id = raw.can_id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    frame.len = raw.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : raw.len;
    std::memcpy(frame.data.data(), raw.data, frame.len);
    return frame;
  }
}

bool CanLink::wait_readable(int timeout_ms) {
  pollfd entry{fd_, POLLIN, 0};
  const int ready = ::poll(&entry, 1, timeout_ms);
  if (ready < 0) {
    if (errno == EINTR) return false;
    fail("poll failed", errno);
  }
  return ready > 0;
}

bool CanLink::send(const can::CanFrame& frame) {
  can_frame raw{};
  raw.can_id = frame.extended ? (frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG : frame.id & CAN_SFF_MASK;
  if (frame.remote) raw.can_id |= CAN_RTR_FLAG;
  raw.len = frame.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : frame.len;
  std::memcpy(raw.data, frame.data.data(), raw.len);
  for (;;) {
    const ssize_t n = ::write(fd_, &raw, sizeof raw);
    if (n == static_cast<ssize_t>(sizeof raw)) return true;
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EWOULDBLOCK)) return false;
    if (n < 0) fail("send failed", errno);
    fail("short write of a CAN frame", EIO);
  }
}

}  // namespace lauv::onboard
