// The CAN controller's error state as SocketCAN reports it in error frames (linux/can/error.h):
// ERROR-ACTIVE, ERROR-WARNING (an error counter at 96), ERROR-PASSIVE (at 128), BUS-OFF (the
// transmit counter past 255: the controller is off the bus until restart-ms or `ip link set
// can0 type can restart`). The link subscribes to the state-changing error classes only
// (CAN_RAW_ERR_FILTER: controller problems, bus-off, restarted), so a bus full of bus errors
// (no ACK) cannot crowd out the commands. vcan has no controller: its state stays
// ERROR-ACTIVE unless error frames are put on it (cansend vcan0 20000040#...).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace lauv::bridge {

enum class CanControllerState { kErrorActive, kErrorWarning, kErrorPassive, kBusOff };
// As `ip -details link show` prints it: "ERROR-ACTIVE", "ERROR-WARNING", "ERROR-PASSIVE", "BUS-OFF".
const char* to_string(CanControllerState state);
// The inverse, for the state read at start (can_interface_info.h); none for others ("STOPPED").
std::optional<CanControllerState> parse_can_controller_state(std::string_view text);

// The error classes the link subscribes to (CAN_RAW_ERR_FILTER).
std::uint32_t can_state_error_mask();

class CanControllerStateTracker {
 public:
  struct Change {
    CanControllerState from;
    CanControllerState to;
    std::string detail;  // "controller: tx error-passive", "bus-off", "restarted"
  };
  // One error frame (can_id with CAN_ERR_FLAG and its class bits, data[0..7] its details):
  // the change of state it reports, if any.
  std::optional<Change> on_error_frame(std::uint32_t can_id, const std::array<std::uint8_t, 8>& data);
  void set(CanControllerState state) { state_ = state; }

  CanControllerState state() const { return state_; }
  std::uint64_t error_frames() const { return error_frames_; }
  std::uint64_t bus_off_count() const { return bus_off_count_; }

 private:
  CanControllerState state_ = CanControllerState::kErrorActive;
  std::uint64_t error_frames_ = 0;
  std::uint64_t bus_off_count_ = 0;
};

}  // namespace lauv::bridge
