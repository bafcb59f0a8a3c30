#include "can_controller_state.h"

#include <linux/can.h>
#include <linux/can/error.h>

#include <string>

namespace lauv::bridge {

const char* to_string(CanControllerState state) {
  switch (state) {
    case CanControllerState::kErrorActive: return "ERROR-ACTIVE";
    case CanControllerState::kErrorWarning: return "ERROR-WARNING";
    case CanControllerState::kErrorPassive: return "ERROR-PASSIVE";
    case CanControllerState::kBusOff: return "BUS-OFF";
  }
  return "?";
}

std::optional<CanControllerState> parse_can_controller_state(std::string_view text) {
  for (const auto s : {CanControllerState::kErrorActive, CanControllerState::kErrorWarning, CanControllerState::kErrorPassive,
                       CanControllerState::kBusOff})
    if (text == to_string(s)) return s;
  return std::nullopt;
}

std::uint32_t can_state_error_mask() { return CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED; }

std::optional<CanControllerStateTracker::Change> CanControllerStateTracker::on_error_frame(
    std::uint32_t can_id, const std::array<std::uint8_t, 8>& data) {
  ++error_frames_;
  const std::uint32_t classes = can_id & CAN_ERR_MASK;
  std::optional<CanControllerState> next;
  std::string detail;
  // Bus-off outranks what the same frame says of the counters; a restart ends it.
  if (classes & CAN_ERR_BUSOFF) {
    next = CanControllerState::kBusOff;
    detail = "bus-off";
  } else if (classes & CAN_ERR_RESTARTED) {
    next = CanControllerState::kErrorActive;
    detail = "restarted";
  } else if (classes & CAN_ERR_CRTL) {
    const std::uint8_t status = data[1];
    const char* side = (status & (CAN_ERR_CRTL_TX_PASSIVE | CAN_ERR_CRTL_TX_WARNING)) ? "tx" : "rx";
    if (status & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
      next = CanControllerState::kErrorPassive;
      detail = std::string("controller: ") + side + " error-passive";
    } else if (status & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) {
      next = CanControllerState::kErrorWarning;
      detail = std::string("controller: ") + side + " error-warning";
    } else if (status & CAN_ERR_CRTL_ACTIVE) {
      next = CanControllerState::kErrorActive;
      detail = "controller: back to error-active";
    }
  }
  if (!next || *next == state_) return std::nullopt;
  if (*next == CanControllerState::kBusOff) ++bus_off_count_;
  Change change{state_, *next, detail};
  state_ = *next;
  return change;
}

}  // namespace lauv::bridge
