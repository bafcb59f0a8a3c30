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

}  // namespace lauv::bridge
