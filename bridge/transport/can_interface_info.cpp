#include "can_interface_info.h"

#include <cctype>
#include <cstdio>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace lauv::bridge {

std::optional<CanInterfaceInfo> parse_ip_link_json(const std::string& json_text) {
  const nlohmann::json j = nlohmann::json::parse(json_text, nullptr, false);
  if (j.is_discarded() || !j.is_array() || j.empty() || !j[0].is_object()) return std::nullopt;
  CanInterfaceInfo info;
  const auto& link = j[0];
  if (!link.contains("linkinfo") || !link["linkinfo"].is_object()) return info;  // no kind: not CAN at all
  const auto& linkinfo = link["linkinfo"];
  if (linkinfo.contains("info_kind") && linkinfo["info_kind"].is_string()) info.kind = linkinfo["info_kind"].get<std::string>();
  if (linkinfo.contains("info_data") && linkinfo["info_data"].is_object()) {
    const auto& data = linkinfo["info_data"];
    if (data.contains("state") && data["state"].is_string()) info.state = data["state"].get<std::string>();
    if (data.contains("restart_ms") && data["restart_ms"].is_number_integer()) info.restart_ms = data["restart_ms"].get<long>();
    if (data.contains("bittiming") && data["bittiming"].is_object() && data["bittiming"].contains("bitrate") &&
        data["bittiming"]["bitrate"].is_number_integer())
      info.bitrate_bit_s = data["bittiming"]["bitrate"].get<long>();
  }
  return info;
}

std::optional<CanInterfaceInfo> read_can_interface_info(const std::string& interface) {
  // The name goes into a command line: only what Linux allows in an interface name we use.
  if (interface.empty() || interface.size() > 15) return std::nullopt;
  for (char c : interface)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-')) return std::nullopt;
  const std::string command = fmt::format("ip -details -json link show dev {} 2>/dev/null", interface);
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
  if (!pipe) return std::nullopt;
  std::string text;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe.get())) > 0 && text.size() < (1u << 20);) text.append(buffer, n);
  return parse_ip_link_json(text);
}

std::vector<std::string> can_interface_warnings(const CanInterfaceInfo& info, long dbc_bitrate_bit_s, const std::string& interface) {
  std::vector<std::string> warnings;
  if (info.kind != "can") return warnings;  // vcan, vxcan: no bit timing, no controller
  if (info.bitrate_bit_s == 0) {
    warnings.push_back(fmt::format("{} has no bit rate set (ip link set {} type can bitrate {} restart-ms 100)", interface,
                                   interface, dbc_bitrate_bit_s > 0 ? dbc_bitrate_bit_s : 500000));
  } else if (dbc_bitrate_bit_s > 0 && info.bitrate_bit_s != dbc_bitrate_bit_s) {
    warnings.push_back(fmt::format("{} runs at {} bit/s but the DBC says {} bit/s: no node on this bus will understand the other",
                                   interface, info.bitrate_bit_s, dbc_bitrate_bit_s));
  }
  if (!info.state.empty() && info.state != "ERROR-ACTIVE")
    warnings.push_back(fmt::format("{}'s controller is {} (ip -details -statistics link show {})", interface, info.state, interface));
  if (info.restart_ms == 0)
    warnings.push_back(fmt::format("{} has restart-ms 0: after a bus-off it stays off until `ip link set {} type can restart`",
                                   interface, interface));
  return warnings;
}

}  // namespace lauv::bridge
