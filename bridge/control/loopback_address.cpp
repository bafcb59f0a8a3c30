#include "loopback_address.h"

#include <algorithm>

#include <fmt/format.h>

namespace lauv::bridge {
bool is_loopback_address(const boost::asio::ip::address& address) {
  if (address.is_v4()) return (address.to_v4().to_uint() >> 24) == 127;
  const auto v6 = address.to_v6();
  if (v6.is_v4_mapped())
    return is_loopback_address(boost::asio::ip::make_address_v4(boost::asio::ip::v4_mapped, v6));
  return v6.is_loopback();
}

LoopbackAddress parse_loopback_address(const std::string& text) {
  if (text == "localhost") return {boost::asio::ip::make_address_v4("127.0.0.1"), {}};
  boost::system::error_code error;
  const auto address = boost::asio::ip::make_address(text, error);
  if (error) return {std::nullopt, fmt::format("\"{}\" is not an IP address (use 127.0.0.1 or ::1)", text)};
  if (!is_loopback_address(address))
    return {std::nullopt,
            fmt::format("the control socket listens on loopback only (127.0.0.0/8 or ::1), not on {}: it has no "
                        "authentication",
                        text)};
  return {address, {}};
}

HostPort parse_host_port(const std::string& text, int min_port) {
  HostPort out;
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    out.error = fmt::format("want HOST:PORT (e.g. 127.0.0.1:7000 or [::1]:7000), got \"{}\"", text);
    return out;
  }
  out.host = text.substr(0, colon);
  if (out.host.front() == '[') {
    if (out.host.size() < 3 || out.host.back() != ']') {
      out.error = fmt::format("\"{}\": an IPv6 address goes in brackets, like [::1]:7000", text);
      return out;
    }
    out.host = out.host.substr(1, out.host.size() - 2);
  } else if (out.host.find(':') != std::string::npos) {
    out.error = fmt::format("\"{}\": write an IPv6 address in brackets, like [::1]:7000 (the last ':' starts the port)", text);
    return out;
  }
  const std::string port_text = text.substr(colon + 1);
  const bool digits = port_text.size() <= 5 && std::all_of(port_text.begin(), port_text.end(), [](char c) { return c >= '0' && c <= '9'; });
  const int port = digits ? std::stoi(port_text) : -1;
  if (!digits || port < min_port || port > 65535) {
    out.error = fmt::format("\"{}\" is not a port ({}-65535)", port_text, min_port);
    return out;
  }
  out.port = port;
  return out;
}

}  // namespace lauv::bridge
