// The control socket's TCP side listens on loopback only: whoever reaches it can pause the
// vehicle and inject faults, and it has no authentication.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio/ip/address.hpp>
#include <optional>
#include <string>

namespace lauv::bridge {

// 127.0.0.0/8, ::1, ::ffff:127.x.y.z, or "localhost" (127.0.0.1); otherwise the error says why.
struct LoopbackAddress {
  std::optional<boost::asio::ip::address> address;
  std::string error;
};

LoopbackAddress parse_loopback_address(const std::string& text);
// 127.0.0.0/8, ::1 or ::ffff:127.x.y.z.
bool is_loopback_address(const boost::asio::ip::address& address);

// "HOST:PORT" as --control-tcp and `ctl --tcp` take it: 127.0.0.1:7000, localhost:7000,
// [::1]:7000 (an IPv6 address in brackets, as in URLs). The port is decimal, 0..65535
// (min_port 1 where 0, "any free port", makes no sense). The host is not checked here.
struct HostPort {
  std::string host;
  int port = 0;
  std::string error;  // empty when it parsed
};
HostPort parse_host_port(const std::string& text, int min_port = 0);

}  // namespace lauv::bridge
