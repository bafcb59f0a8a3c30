#include "loopback_address.h"

#include <fmt/format.h>

namespace lauv::bridge {
namespace {

bool is_loopback(const boost::asio::ip::address& address) {
  if (address.is_v4()) return (address.to_v4().to_uint() >> 24) == 127;
  const auto v6 = address.to_v6();
  if (v6.is_v4_mapped())
    return is_loopback(boost::asio::ip::make_address_v4(boost::asio::ip::v4_mapped, v6));
  return v6.is_loopback();
}

}  // namespace

LoopbackAddress parse_loopback_address(const std::string& text) {
  if (text == "localhost") return {boost::asio::ip::make_address_v4("127.0.0.1"), {}};
  boost::system::error_code error;
  const auto address = boost::asio::ip::make_address(text, error);
  if (error) return {std::nullopt, fmt::format("\"{}\" is not an IP address (use 127.0.0.1 or ::1)", text)};
  if (!is_loopback(address))
    return {std::nullopt,
            fmt::format("the control socket listens on loopback only (127.0.0.0/8 or ::1), not on {}: it has no "
                        "authentication",
                        text)};
  return {address, {}};
}

}  // namespace lauv::bridge
