// The restbus replay's schedule (`lauv-hil replay`): which frames, at what times, in what
// order, over and over with --loop, and what it refuses, from candump -l text as users have it.
#include <gtest/gtest.h>

#include <cmath>

#include <fmt/format.h>

#include "analysis/capture.h"
#include "runtime/replay_schedule.h"
#include "runtime/replayed_actuators.h"
#include "test_paths.h"

namespace lauv::bridge {
namespace {

using test::source_path;

const can::Database& dbc() {
  static const can::Database db = can::Database::load_file(source_path("can-defs/lauv.dbc"));
  return db;
}

analysis::Capture parse(const std::string& text, bool skip_bad = false) {
  analysis::CaptureReadOptions options;
  options.keep_payloads = true;
  options.skip_bad_lines = skip_bad;
  return analysis::parse_capture(text, "test.log", options);
}

// A piece of a lauv-hil can.log: the OBC's commands (R), the twins' frames (T), one line
// without a flag (candump -l), one unknown ID, one remote request; not in time order.
const char* const kLog =
    "(1700000000.000000) vcan0 020#0102030405060708 T\n"
    "(1700000000.010000) vcan0 030#11223344556677AA T\n"
    "(1700000000.020000) vcan0 010#0000000000000001 R\n"
    "(1700000000.110000) vcan0 030#1122334455667BBB\n"
    "(1700000000.060000) vcan0 701#0100000000000000 T\n"
    "(1700000000.070000) vcan0 555#00 T\n"
    "(1700000000.080000) vcan0 030#R\n"
    "(1700000000.200000) vcan0 040#0000000000000000 T\n";

TEST(ReplaySchedule, TakesTheNamedNodesFramesAtTheirTimesFromTheLogsFirstFrame) {
  const ReplaySchedule s(parse(kLog), dbc(), ReplayRequest{{"MCU"}, false, ""});
  ASSERT_EQ(s.entries().size(), 3u);
  // In time order (the log had 0.110 before 0.060), relative to the first frame (an AHRS one).
  EXPECT_NEAR(s.entries()[0].t_s, 0.010, 1e-9);
  EXPECT_EQ(s.entries()[0].frame.id, 0x030u);
  EXPECT_EQ(s.entries()[0].frame.len, 8);
  EXPECT_EQ(s.entries()[0].frame.data[7], 0xAA);
  EXPECT_NEAR(s.entries()[1].t_s, 0.060, 1e-9);
  EXPECT_EQ(s.entries()[1].frame.id, 0x701u);
  EXPECT_NEAR(s.entries()[2].t_s, 0.110, 1e-9);
  EXPECT_EQ(s.entries()[2].frame.data[6], 0x7B);
  EXPECT_EQ(s.entries()[2].frame.data[7], 0xBB);
  // Every other frame counted once, by why.
  EXPECT_EQ(s.skipped().other_nodes, 3u);  // AHRS, OBC, SCU
  EXPECT_EQ(s.skipped().by_node.at("AHRS"), 1u);
  EXPECT_EQ(s.skipped().by_node.at("OBC"), 1u);
  EXPECT_EQ(s.skipped().by_node.at("SCU"), 1u);
  EXPECT_EQ(s.skipped().unknown_id, 1u);
  EXPECT_EQ(s.skipped().remote, 1u);
  EXPECT_EQ(s.interface(), "vcan0");
}

TEST(ReplaySchedule, HandsOutFramesInOrderAndEndsWithoutLoop) {
  ReplaySchedule s(parse(kLog), dbc(), ReplayRequest{{"MCU", "SCU"}, false, ""});
  std::vector<double> times;
  std::vector<std::uint32_t> ids;
  while (std::isfinite(s.next_time_s())) {
    times.push_back(s.next_time_s());
    ids.push_back(s.next_frame().id);
    s.pop();
  }
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x030, 0x701, 0x030, 0x040}));
  ASSERT_EQ(times.size(), 4u);
  EXPECT_NEAR(times.back(), 0.200, 1e-9);
  EXPECT_EQ(s.taken(), 4u);
  EXPECT_EQ(s.passes_started(), 1u);
}

TEST(ReplaySchedule, LoopStartsOverOneMeanIntervalAfterTheLogsSpan) {
  ReplaySchedule s(parse(kLog), dbc(), ReplayRequest{{"MCU"}, true, ""});
  // 8 frames over 0.200 s: a pass is 0.200 + 0.200 / 7 s.
  const double pass_s = 0.2 + 0.2 / 7.0;
  EXPECT_NEAR(s.pass_length_s(), pass_s, 1e-12);
  std::vector<double> times;
  for (int i = 0; i < 7; ++i) {
    times.push_back(s.next_time_s());
    s.pop();
  }
  EXPECT_NEAR(times[3], 0.010 + pass_s, 1e-9);
  EXPECT_NEAR(times[5], 0.110 + pass_s, 1e-9);
  EXPECT_NEAR(times[6], 0.010 + 2 * pass_s, 1e-9);
  EXPECT_EQ(s.passes_started(), 3u);
  EXPECT_TRUE(std::is_sorted(times.begin(), times.end()));
}

// A log with stamps 10 us apart (a merged or rewritten one): an 8-byte standard frame takes
// 135 bits, 270 us at the DBC's 500 kbit/s, so each goes when the one before has left the bus,
// across the loop's passes too.
TEST(ReplaySchedule, FramesCloserThanTheBusCarriesArePacedToTheBusAcrossLoops) {
  std::string log;
  for (int i = 0; i < 20; ++i) log += fmt::format("(1700000000.{:06d}) vcan0 030#1122334455667788\n", 10 * i);
  ReplaySchedule s(parse(log), dbc(), ReplayRequest{{"MCU"}, true, "", 500000});
  const double frame_s = 135.0 / 500000.0;
  EXPECT_EQ(s.paced_to_bus(), 19u);
  EXPECT_GE(s.pass_length_s(), 20 * frame_s - 1e-12);
  double previous = s.next_time_s();
  s.pop();
  for (int i = 1; i < 60; ++i) {  // three passes
    const double t = s.next_time_s();
    EXPECT_GE(t - previous, frame_s - 1e-12) << "frame " << i;
    previous = t;
    s.pop();
  }
  EXPECT_EQ(s.passes_started(), 4u);
}

TEST(ReplaySchedule, RefusesUnknownNodesListingTheDbcsTransmitters) {
  try {
    ReplaySchedule(parse(kLog), dbc(), ReplayRequest{{"MCU", "ESC"}, false, ""});
    FAIL() << "no error";
  } catch (const ReplayError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'ESC'"), std::string::npos) << what;
    EXPECT_NE(what.find("OBC, AHRS, MCU, SCU, DEPTH, LBL, GPS"), std::string::npos) << what;
  }
}

TEST(ReplaySchedule, RefusesTheOnBoardComputersOwnNode) {
  try {
    ReplaySchedule(parse(kLog), dbc(), ReplayRequest{{"OBC"}, false, ""});
    FAIL() << "no error";
  } catch (const ReplayError& e) {
    EXPECT_NE(std::string(e.what()).find("on-board software's own node"), std::string::npos) << e.what();
  }
}

TEST(ReplaySchedule, RefusesALogWithoutAFrameOfTheNamedNodesSayingWhatItHas) {
  try {
    ReplaySchedule(parse(kLog), dbc(), ReplayRequest{{"GPS", "LBL"}, false, ""});
    FAIL() << "no error";
  } catch (const ReplayError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("test.log: no frame of GPS, LBL on vcan0 (8 frames: AHRS 1, MCU 3, OBC 1, SCU 1 of other nodes, 1 of IDs"),
              std::string::npos)
        << what;
  }
}

TEST(ReplaySchedule, SeveralInterfacesNeedOneChosen) {
  const std::string text = std::string(kLog) + "(1700000000.300000) vcan1 030#0000000000000000 T\n";
  EXPECT_THROW(ReplaySchedule(parse(text), dbc(), ReplayRequest{{"MCU"}, false, ""}), ReplayError);
  const ReplaySchedule s(parse(text), dbc(), ReplayRequest{{"MCU"}, false, "vcan1"});
  ASSERT_EQ(s.entries().size(), 1u);
  EXPECT_NEAR(s.entries()[0].t_s, 0.0, 1e-12);  // its own first frame
  EXPECT_EQ(s.skipped().other_interface, 8u);
  EXPECT_THROW(ReplaySchedule(parse(text), dbc(), ReplayRequest{{"MCU"}, false, "can0"}), ReplayError);
}

TEST(ReplaySchedule, MalformedLinesStopTheReadOrAreCountedWithSkipBad) {
  const std::string text = std::string(kLog) + "(1700000000.300000) vcan0 030#XYZ T\n";
  try {
    parse(text);
    FAIL() << "no error";
  } catch (const analysis::CaptureError& e) {
    EXPECT_NE(std::string(e.what()).find("test.log:9:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--skip-bad"), std::string::npos) << e.what();
  }
  const ReplaySchedule s(parse(text, true), dbc(), ReplayRequest{{"MCU"}, false, ""});
  EXPECT_EQ(s.entries().size(), 3u);
  EXPECT_EQ(s.skipped().bad_lines, 1u);
}

TEST(ReplaySchedule, NodeListsSplitOnCommasWithoutEmptyNames) {
  EXPECT_EQ(split_node_list({"MCU,SCU", "MCU", "AHRS"}), (std::vector<std::string>{"MCU", "SCU", "AHRS"}));
  EXPECT_THROW(split_node_list({"MCU,,SCU"}), ReplayError);
  EXPECT_THROW(split_node_list({"MCU,"}), ReplayError);
}

TEST(ReplayedActuators, AReplayedMotorControllersShaftSpeedIsTheMotorsSetPoint) {
  const ReplayedActuators mcu(dbc(), {"MCU", "AHRS"});
  can::CanFrame status = can::make_frame(dbc().message("MCU_ThrusterStatus"));
  can::encode(dbc().message("MCU_ThrusterStatus").signal("ActualRpm"), 812.0, status.data.data());
  sim::ActuatorSetpoints setpoints;
  setpoints.fin_angles_rad.assign(4, 0.0);
  ASSERT_TRUE(mcu.apply(status, setpoints));
  EXPECT_DOUBLE_EQ(setpoints.propeller_rpm, 812.0);
  // A heartbeat, or the SCU's status while the SCU is live: nothing moves.
  EXPECT_FALSE(mcu.apply(can::make_frame(dbc().message("MCU_Heartbeat")), setpoints));
  can::CanFrame fins = can::make_frame(dbc().message("SCU_FinStatus"));
  can::encode(dbc().message("SCU_FinStatus").signal("Fin2Actual"), 0.1, fins.data.data());
  EXPECT_FALSE(mcu.apply(fins, setpoints));
  const ReplayedActuators scu(dbc(), {"SCU"});
  ASSERT_TRUE(scu.apply(fins, setpoints));
  EXPECT_NEAR(setpoints.fin_angles_rad[2], 0.1, 0.0005);
  EXPECT_DOUBLE_EQ(setpoints.propeller_rpm, 812.0);
}

}  // namespace
}  // namespace lauv::bridge
