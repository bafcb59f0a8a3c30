// What the kernel says of a CAN interface (`ip -details -json link show dev IFACE`): its
// kind (can, vcan, slcan ...), bit rate and controller state. The bridge reads it once at
// start so that a bench whose can0 runs at another bit rate than the DBC's BS_, or a
// controller that is already bus-off, is said at once instead of looking like silence.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace lauv::bridge {

struct CanInterfaceInfo {
  std::string kind;          // linkinfo.info_kind: "can" (a real controller), "vcan", "vxcan", ...
  long bitrate_bit_s = 0;    // info_data.bittiming.bitrate; 0: none (vcan, or not configured)
  std::string state;         // info_data.state: ERROR-ACTIVE, ERROR-WARNING, ERROR-PASSIVE, BUS-OFF, STOPPED
  long restart_ms = 0;       // info_data.restart_ms: 0 = no automatic restart after bus-off
};

// Parses the JSON `ip -details -json link show` prints; nullopt when it is not that.
std::optional<CanInterfaceInfo> parse_ip_link_json(const std::string& json_text);
// Runs `ip` for the interface (a name of [A-Za-z0-9_.-], at most 15 characters, else
// nullopt); nullopt when ip is missing or says nothing usable.
std::optional<CanInterfaceInfo> read_can_interface_info(const std::string& interface);

// What deserves a warning: a real controller at another bit rate than the DBC's, or not
// ERROR-ACTIVE, or without restart-ms (it stays bus-off). Empty: nothing to say.
std::vector<std::string> can_interface_warnings(const CanInterfaceInfo& info, long dbc_bitrate_bit_s,
                                                const std::string& interface);

}  // namespace lauv::bridge
