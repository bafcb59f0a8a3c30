// The CAN controller's state from SocketCAN error frames (linux/can/error.h), as a bench's
// can0 sends them: warning and passive from the controller class's data[1], bus-off, restart,
// the way back to error-active; frames of other classes and repeats change nothing.
#include "transport/can_controller_state.h"

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>

namespace lauv::bridge {
namespace {

std::array<std::uint8_t, 8> controller_status(std::uint8_t status) { return {0, status, 0, 0, 0, 0, 0, 0}; }

TEST(CanControllerState, WarningPassiveBusOffRestartAndBack) {
  CanControllerStateTracker t;
  EXPECT_EQ(t.state(), CanControllerState::kErrorActive);
  auto c = t.on_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, controller_status(CAN_ERR_CRTL_TX_WARNING));
  ASSERT_TRUE(c);
  EXPECT_EQ(c->from, CanControllerState::kErrorActive);
  EXPECT_EQ(c->to, CanControllerState::kErrorWarning);
  EXPECT_EQ(c->detail, "controller: tx error-warning");
  EXPECT_FALSE(t.on_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, controller_status(CAN_ERR_CRTL_TX_WARNING)));  // a repeat
  c = t.on_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, controller_status(CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_RX_WARNING));
  ASSERT_TRUE(c);
  EXPECT_EQ(c->to, CanControllerState::kErrorPassive);
  EXPECT_EQ(c->detail, "controller: rx error-passive");
  // Bus-off outranks the controller details of the same frame.
  c = t.on_error_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF | CAN_ERR_CRTL, controller_status(CAN_ERR_CRTL_TX_PASSIVE));
  ASSERT_TRUE(c);
  EXPECT_EQ(c->from, CanControllerState::kErrorPassive);
  EXPECT_EQ(c->to, CanControllerState::kBusOff);
  EXPECT_EQ(t.bus_off_count(), 1u);
  c = t.on_error_frame(CAN_ERR_FLAG | CAN_ERR_RESTARTED, {});
  ASSERT_TRUE(c);
  EXPECT_EQ(c->to, CanControllerState::kErrorActive);
  EXPECT_EQ(c->detail, "restarted");
  t.on_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, controller_status(CAN_ERR_CRTL_RX_WARNING));
  c = t.on_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, controller_status(CAN_ERR_CRTL_ACTIVE));
  ASSERT_TRUE(c);
  EXPECT_EQ(c->from, CanControllerState::kErrorWarning);
  EXPECT_EQ(c->to, CanControllerState::kErrorActive);
  EXPECT_EQ(t.error_frames(), 7u);
}

TEST(CanControllerState, OtherClassesCountButChangeNothing) {
  CanControllerStateTracker t;
  EXPECT_FALSE(t.on_error_frame(CAN_ERR_FLAG | CAN_ERR_ACK, {}));
  EXPECT_FALSE(t.on_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, controller_status(CAN_ERR_CRTL_RX_OVERFLOW)));
  EXPECT_EQ(t.state(), CanControllerState::kErrorActive);
  EXPECT_EQ(t.error_frames(), 2u);
}

TEST(CanControllerState, NamesAsIpPrintsThem) {
  for (const auto s : {CanControllerState::kErrorActive, CanControllerState::kErrorWarning, CanControllerState::kErrorPassive,
                       CanControllerState::kBusOff})
    EXPECT_EQ(parse_can_controller_state(to_string(s)), s);
  EXPECT_EQ(std::string(to_string(CanControllerState::kBusOff)), "BUS-OFF");
  EXPECT_FALSE(parse_can_controller_state("STOPPED"));
  EXPECT_EQ(can_state_error_mask(), CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED);
}

}  // namespace
}  // namespace lauv::bridge
