// The bus model in virtual time: exact frame times, arbitration by ID across nodes, a FIFO
// node's priority inversion, nothing overlapping on the wire, outside frames holding the bus.
#include "bus/can_bus_model.h"

#include <gtest/gtest.h>

#include <random>

#include "frame_bits.h"

namespace lauv::bridge {
namespace {

constexpr double kRate = 500000.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

can::CanFrame frame(std::uint32_t id, std::uint8_t len = 8, std::uint8_t fill = 0x55) {
  can::CanFrame f;
  f.id = id;
  f.len = len;
  f.data.fill(fill);
  return f;
}

std::vector<CanTransmission> run_all(CanBusModel& bus) {
  std::vector<CanTransmission> out;
  bus.advance(kInf, kInf, out);
  return out;
}

TEST(CanBusModel, AFrameOnAnIdleBusTakesItsExactTime) {
  CanBusModel bus(kRate);
  const int mcu = bus.add_node("MCU");
  bus.release(mcu, frame(0x010), 1.0, 7);
  const auto out = run_all(bus);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].tag, 7u);
  EXPECT_EQ(out[0].bits, 114);  // 0x010 with 55 x 8: can::wire_bits
  EXPECT_DOUBLE_EQ(out[0].t_start_s, 1.0);
  EXPECT_NEAR(out[0].t_eof_s - out[0].t_start_s, 111 / kRate, 1e-12);  // the receivers have it before the intermission
  EXPECT_EQ(bus.counters().bits, 114u);
}

TEST(CanBusModel, TheLowestIdOfAllNodesWinsWhenTheBusFallsIdle) {
  CanBusModel bus(kRate);
  const int ahrs = bus.add_node("AHRS"), depth = bus.add_node("DEPTH"), mcu = bus.add_node("MCU");
  bus.release(mcu, frame(0x040), 0.0);  // on the wire at once: the bus was idle
  bus.release(depth, frame(0x300), 0.0001);
  bus.release(ahrs, frame(0x200), 0.0002);  // later, but a lower ID than DEPTH's: wins the next slot
  const auto out = run_all(bus);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].frame.id, 0x040u);
  EXPECT_EQ(out[1].frame.id, 0x200u);
  EXPECT_EQ(out[2].frame.id, 0x300u);
  // Back to back: each starts when the one before has finished its intermission.
  EXPECT_NEAR(out[1].t_start_s, out[0].t_start_s + out[0].bits / kRate, 1e-12);
  EXPECT_NEAR(out[2].t_start_s, out[1].t_start_s + out[1].bits / kRate, 1e-12);
  EXPECT_EQ(out[2].node, depth);
}

TEST(CanBusModel, AFifoNodeShowsPriorityInversion) {
  // The MCU queues a low-priority status, then an urgent frame; the SCU has a middle one.
  const auto order = [](CanQueuePolicy mcu_policy) {
    CanBusModel bus(kRate);
    const int blocker = bus.add_node("GPS");
    const int mcu = bus.add_node("MCU", mcu_policy), scu = bus.add_node("SCU");
    bus.release(blocker, frame(0x500), 0.0);  // holds the bus while the others queue
    bus.release(mcu, frame(0x300), 0.00001);
    bus.release(mcu, frame(0x050), 0.00002);
    bus.release(scu, frame(0x100), 0.00003);
    std::vector<std::uint32_t> ids;
    for (const auto& t : run_all(bus)) ids.push_back(t.frame.id);
    return ids;
  };
  EXPECT_EQ(order(CanQueuePolicy::kPriority), (std::vector<std::uint32_t>{0x500, 0x050, 0x100, 0x300}));
  // FIFO: 0x050 waits behind its own node's 0x300, which loses to the SCU's 0x100.
  EXPECT_EQ(order(CanQueuePolicy::kFifo), (std::vector<std::uint32_t>{0x500, 0x100, 0x300, 0x050}));
}

TEST(CanBusModel, NothingOverlapsAndTheBusNeverIdlesWhileAFrameWaits) {
  CanBusModel bus(kRate);
  std::vector<int> nodes;
  for (const char* n : {"MCU", "SCU", "AHRS", "DEPTH", "GPS", "LBL"}) nodes.push_back(bus.add_node(n));
  std::mt19937 random(3);
  std::uniform_real_distribution<double> gap(0.0, 0.0005);  // ~80 % load
  double t = 0.0;
  std::vector<CanTransmission> out;
  for (int k = 0; k < 20000; ++k) {
    t += gap(random);
    can::CanFrame f = frame(random() & 0x7FFu, static_cast<std::uint8_t>(random() % 9), static_cast<std::uint8_t>(random()));
    bus.release(nodes[random() % nodes.size()], f, t);
    bus.advance(t, t, out);  // in real time: what is due now, decided with every release so far
  }
  bus.advance(kInf, kInf, out);
  ASSERT_EQ(out.size(), 20000u);
  EXPECT_EQ(bus.waiting(), 0u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto& x = out[i];
    ASSERT_GE(x.t_start_s, x.t_release_s);
    ASSERT_NEAR(x.t_eof_s - x.t_start_s, (x.bits - can::kIntermissionBits) / kRate, 1e-12);
    ASSERT_EQ(x.bits, can::wire_bits(x.frame).total_bits);
    if (i == 0) continue;
    const double free_s = out[i - 1].t_start_s + out[i - 1].bits / kRate;
    ASSERT_GE(x.t_start_s, free_s - 1e-12) << i;
    // Work-conserving: a frame that waited started the moment the bus was free.
    if (x.t_start_s > x.t_release_s + 1e-12) {
      ASSERT_NEAR(x.t_start_s, free_s, 1e-12) << i;
    }
  }
}

TEST(CanBusModel, ArbitrationWaitsForEveryReleaseThatCouldStillWin) {
  CanBusModel bus(kRate);
  const int a = bus.add_node("A"), b = bus.add_node("B");
  bus.release(a, frame(0x400), 0.0);
  std::vector<CanTransmission> out;
  bus.advance(0.0, 0.0, out);  // a release at 0 may still come: nothing decided
  EXPECT_TRUE(out.empty());
  EXPECT_DOUBLE_EQ(bus.next_deadline_s(), 0.0);
  bus.release(b, frame(0x001), 0.0);
  bus.advance(0.001, 0.001, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].frame.id, 0x001u);  // released at the same instant: the lower ID
}

TEST(CanBusModel, AnOutsideFrameHoldsTheBusUpToItsStamp) {
  CanBusModel bus(kRate);
  const int ahrs = bus.add_node("AHRS");
  const double obc_eof_s = 0.010;
  const double obc_start_s = obc_eof_s - (can::wire_bits(frame(0x010)).total_bits - 3) / kRate;
  bus.release(ahrs, frame(0x100), obc_start_s + 0.00001);  // placed before the outside frame is seen
  std::vector<CanTransmission> out;
  bus.advance(obc_start_s + 0.00002, obc_start_s + 0.00002, out);
  EXPECT_TRUE(out.empty());
  bus.outside_frame(frame(0x010), obc_eof_s);  // the OBC's command: it had the bus then
  bus.advance(kInf, kInf, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].t_start_s, obc_eof_s + 3 / kRate, 1e-12);  // behind it, after its intermission
  EXPECT_EQ(bus.counters().requeued_behind_outside, 1u);
  EXPECT_EQ(bus.counters().outside_frames, 1u);
}

TEST(CanBusModel, AFrameReleasedBeforeAnOutsideOneButHandedInAfterItStillGoesFirst) {
  // After a late wake the twins' frames of the stalled time reach the model after the
  // on-board computer's frames of a later time: they are placed at their own times, not
  // behind the outside frame; one that would start inside it waits for its end.
  CanBusModel bus(kRate);
  const int ahrs = bus.add_node("AHRS");
  const double obc_eof_s = 0.034;
  const double obc_start_s = obc_eof_s - (can::wire_bits(frame(0x010)).total_bits - 3) / kRate;
  bus.outside_frame(frame(0x010), obc_eof_s);
  bus.release(ahrs, frame(0x020), 0.000);
  bus.release(ahrs, frame(0x021), obc_start_s + 0.00001);  // would start inside it
  const auto out = run_all(bus);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_DOUBLE_EQ(out[0].t_start_s, 0.0);
  EXPECT_NEAR(out[1].t_start_s, obc_eof_s + 3 / kRate, 1e-12);
  EXPECT_EQ(bus.counters().outside_overlaps, 0u);
}

}  // namespace
}  // namespace lauv::bridge
