// Errors on the modelled bus (ISO 11898-1 fault confinement): a failed attempt takes the bus
// up to the error, the error frame and the intermission, then the frame contends again; the
// counters move 8 / 1 / -1; 16 errors make a sender error-passive, 32 bus-off, and it is back
// after 128 sequences of 11 recessive bits.
#include <gtest/gtest.h>

#include <functional>

#include "bus/can_bus_model.h"
#include "frame_bits.h"

namespace lauv::bridge {
namespace {

constexpr double kRate = 500000.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

can::CanFrame frame(std::uint32_t id, std::uint8_t len = 8) {
  can::CanFrame f;
  f.id = id;
  f.len = len;
  f.data.fill(0x55);
  return f;
}

// Fails the first `n` attempts of node `node` with `type`.
CanBusModel::ErrorSource fail_first(int node, int n, can::BusErrorType type, int& attempts) {
  return [node, n, type, &attempts](const can::CanFrame&, int sender, double) -> std::optional<can::BusErrorType> {
    if (sender != node || attempts >= n) return std::nullopt;
    ++attempts;
    return type;
  };
}

TEST(CanBusErrors, ACrcErrorHoldsTheBusToTheAckDelimiterAndTheErrorFrameThenTheFrameGoesAgain) {
  CanBusModel bus(kRate);
  const int ahrs = bus.add_node("AHRS");
  int attempts = 0;
  bus.set_error_source(fail_first(ahrs, 1, can::BusErrorType::kCrc, attempts));
  const can::CanFrame f = frame(0x020);
  ASSERT_TRUE(bus.release(ahrs, f, 1.0, 5));
  std::vector<CanTransmission> out;
  bus.advance(kInf, kInf, out);
  ASSERT_EQ(out.size(), 2u);
  const int before = can::bits_before_error(f, true);
  EXPECT_EQ(before, can::wire_bits(f).total_bits - 10);  // all but EOF and intermission
  ASSERT_TRUE(out[0].error);
  EXPECT_EQ(*out[0].error, can::BusErrorType::kCrc);
  EXPECT_EQ(out[0].bits, before + 14 + 3);  // 6-bit flag, 8-bit delimiter, intermission
  EXPECT_NEAR(out[0].t_eof_s, 1.0 + (before + 14) / kRate, 1e-12);
  EXPECT_EQ(out[0].tec, 8);
  EXPECT_EQ(out[0].tag, 5u);
  EXPECT_FALSE(out[1].error);
  EXPECT_EQ(out[1].tag, 5u);  // the same frame, sent again
  EXPECT_DOUBLE_EQ(out[1].t_start_s, 1.0 + out[0].bits / kRate);
  EXPECT_DOUBLE_EQ(out[1].t_release_s, 1.0);  // its response time includes the failed attempt
  EXPECT_EQ(bus.node_status(ahrs).tec, 7);
  EXPECT_EQ(bus.counters().error_frames, 1u);
  EXPECT_EQ(bus.counters().frames, 1u);
}

TEST(CanBusErrors, ABitErrorIsFlaggedInTheDataFieldWithTheOtherNodesFlagsAfterIt) {
  CanBusModel bus(kRate);
  const int mcu = bus.add_node("MCU");
  int attempts = 0;
  bus.set_error_source(fail_first(mcu, 1, can::BusErrorType::kBit, attempts));
  const can::CanFrame f = frame(0x010);
  bus.release(mcu, f, 0.0);
  std::vector<CanTransmission> out;
  bus.advance(kInf, kInf, out);
  ASSERT_EQ(out.size(), 2u);
  const int before = can::bits_before_error(f, false);
  EXPECT_GE(before, 19);  // SOF, arbitration and control fields, with their stuff bits
  EXPECT_LT(before, 19 + can::wire_bits(f).stuff_bits + 1);
  EXPECT_EQ(out[0].bits, before + 20 + 3);  // 6 + 6 superposed flag bits, 8-bit delimiter
}

TEST(CanBusErrors, SixteenErrorsMakeTheSenderErrorPassiveThirtyTwoBusOffAndItRecoversAfter128x11Bits) {
  CanBusModel bus(kRate);
  const int depth = bus.add_node("DEPTH");
  const int mcu = bus.add_node("MCU");
  int attempts = 0;
  bus.set_error_source(fail_first(depth, 32, can::BusErrorType::kStuff, attempts));
  bus.release(depth, frame(0x030), 0.0, 1);
  std::vector<CanTransmission> out;
  bus.advance(kInf, kInf, out);
  std::vector<CanNodeEvent> events;
  bus.take_events(events);
  ASSERT_EQ(attempts, 32);
  ASSERT_EQ(out.size(), 33u);  // 32 failed attempts, then the frame
  ASSERT_EQ(events.size(), 3u);
  // TEC 128 after the 16th error: error-passive; from then on it waits 8 bits after each attempt.
  EXPECT_EQ(events[0].to, CanNodeState::kErrorPassive);
  EXPECT_EQ(events[0].tec, 128);
  EXPECT_DOUBLE_EQ(events[0].t_s, out[15].t_eof_s);
  EXPECT_DOUBLE_EQ(out[16].t_start_s, out[15].t_start_s + (out[15].bits + 8) / kRate);
  EXPECT_DOUBLE_EQ(out[15].t_start_s, out[14].t_start_s + out[14].bits / kRate);  // still active: no wait
  // TEC 256 after the 32nd: bus-off.
  EXPECT_EQ(events[1].to, CanNodeState::kBusOff);
  EXPECT_EQ(events[1].tec, 256);
  EXPECT_DOUBLE_EQ(events[1].t_s, out[31].t_eof_s);
  // The bus stays idle: 128 x 11 recessive bit times after the error delimiter (the
  // intermission is recessive too) it is back.
  EXPECT_EQ(events[2].from, CanNodeState::kBusOff);
  EXPECT_EQ(events[2].to, CanNodeState::kErrorActive);
  EXPECT_NEAR(events[2].t_s, out[31].t_eof_s + 128 * 11 / kRate, 1e-12);
  EXPECT_FALSE(out[32].error);
  EXPECT_NEAR(out[32].t_start_s, events[2].t_s, 1e-12);
  const CanNodeStatus s = bus.node_status(depth);
  EXPECT_EQ(s.state, CanNodeState::kErrorActive);
  EXPECT_EQ(s.tec, 0);
  EXPECT_EQ(s.tx_errors, 32u);
  EXPECT_EQ(s.bus_off_count, 1u);
  // The other node received 32 error flags and one good frame: REC 32 - 1.
  EXPECT_EQ(bus.node_status(mcu).rec, 31);
}

TEST(CanBusErrors, ABusOffNodeSendsNothingWhileTheOthersDoAndTheirFramesSlowItsRecovery) {
  CanBusModel bus(kRate);
  const int gps = bus.add_node("GPS");
  const int mcu = bus.add_node("MCU");
  int attempts = 0;
  bus.set_error_source(fail_first(gps, 32, can::BusErrorType::kCrc, attempts));
  bus.release(gps, frame(0x040), 0.0, 1);
  // The MCU sends a frame every 0.5 ms for 20 ms.
  for (int k = 0; k < 40; ++k) bus.release(mcu, frame(0x010), 0.0005 * k, 100 + static_cast<std::uint64_t>(k));
  std::vector<CanTransmission> out;
  bus.advance(kInf, kInf, out);
  std::vector<CanNodeEvent> events;
  bus.take_events(events);
  double off_s = -1.0, back_s = -1.0, off_free_s = -1.0;
  for (const auto& e : events) {
    if (e.node == gps && e.to == CanNodeState::kBusOff) off_s = e.t_s;
    if (e.node == gps && e.from == CanNodeState::kBusOff) back_s = e.t_s;
  }
  ASSERT_GT(off_s, 0.0);
  ASSERT_GT(back_s, off_s);
  for (const auto& t : out)
    if (t.node == gps && t.error && t.t_eof_s == off_s) off_free_s = t.t_eof_s;
  for (const auto& t : out) {
    if (t.node == gps) {
      EXPECT_FALSE(t.t_start_s > off_s && t.t_start_s < back_s) << t.t_start_s;  // silent while off
    }
  }
  // Each MCU frame counts once, not as its length in bits: later than on an idle bus (from the
  // end of the error delimiter).
  EXPECT_GT(back_s, off_free_s + 128 * 11 / kRate + 1e-4);
  std::size_t sent = 0;
  for (const auto& t : out) sent += !t.error;
  EXPECT_EQ(sent, 41u);  // every frame got through in the end
}

// An outside frame long after a node went bus-off on an idle bus: the node was back 128 x 11
// bit times after its error delimiter, not when the frame came (nor earlier).
TEST(CanBusErrors, ANodeBackWithinIdleTimeBeforeAnOutsideFrameRecoversAtItsOwnTime) {
  CanBusModel bus(kRate);
  const int lbl = bus.add_node("LBL");
  int attempts = 0;
  bus.set_error_source(fail_first(lbl, 32, can::BusErrorType::kCrc, attempts));
  bus.release(lbl, frame(0x060), 0.0, 1);
  std::vector<CanTransmission> out;
  bus.advance(kInf, 0.0095, out);  // the 32 attempts (~7.9 ms); nothing known beyond 9.5 ms
  ASSERT_EQ(attempts, 32);
  ASSERT_EQ(bus.node_status(lbl).state, CanNodeState::kBusOff);  // (back only at ~10.7 ms)
  const double off_s = out.back().t_eof_s;
  bus.outside_frame(frame(0x010), 0.05);  // the on-board computer's, 50 ms later
  bus.advance(kInf, kInf, out);
  std::vector<CanNodeEvent> events;
  bus.take_events(events);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().from, CanNodeState::kBusOff);
  EXPECT_NEAR(events.back().t_s, off_s + 128 * 11 / kRate, 1e-12);
  EXPECT_NEAR(out.back().t_start_s, events.back().t_s, 1e-12);  // the frame goes at once (the bus is idle then)
  EXPECT_FALSE(out.back().error);
}

TEST(CanBusErrors, AFullQueueRefusesTheFrameAndCountsIt) {
  CanBusModel bus(kRate);
  const int lbl = bus.add_node("LBL", CanQueuePolicy::kPriority, 32);
  for (std::size_t i = 0; i < 32; ++i) EXPECT_TRUE(bus.release(lbl, frame(0x050), 0.0));
  EXPECT_FALSE(bus.release(lbl, frame(0x050), 0.0));
  EXPECT_EQ(bus.node_status(lbl).queue_full_drops, 1u);
  EXPECT_EQ(bus.node_status(lbl).queued, 32u);
}

TEST(CanBusErrors, ErrorFramesReadAsSocketCanReportsThem) {
  const can::CanFrame crc = can::bus_error_frame(can::BusErrorType::kCrc, 136, 0);
  EXPECT_TRUE(crc.error);
  EXPECT_EQ(crc.id, 0x288u);  // CAN_ERR_PROT | CAN_ERR_BUSERROR | CAN_ERR_CNT
  EXPECT_EQ(crc.data[3], 0x08);  // CAN_ERR_PROT_LOC_CRC_SEQ
  EXPECT_EQ(crc.data[6], 136);
  const can::CanFrame bit = can::bus_error_frame(can::BusErrorType::kBit, 8, 0);
  EXPECT_EQ(bit.data[2], 0x81);  // CAN_ERR_PROT_BIT | CAN_ERR_PROT_TX
  EXPECT_EQ(can::controller_state_frame(can::ControllerStateFrame::kBusOff, 256, 3).id, 0x240u);
  EXPECT_EQ(can::controller_state_frame(can::ControllerStateFrame::kErrorPassive, 128, 0).data[1], 0x20);
}

}  // namespace
}  // namespace lauv::bridge
