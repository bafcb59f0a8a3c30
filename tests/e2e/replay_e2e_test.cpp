// Restbus replay end to end on vcan0: a demo mission is flown and recorded (lauv-hil run +
// lauv-onboard-demo), then flown again with `lauv-hil replay that/can.log --nodes MCU`: the
// motor controller's frames on the bus are the recorded ones (IDs, data, times), its twin is
// off, and the on-board demo still completes the mission - the replayed shaft speed drives
// the simulated propeller, so the live AHRS and depth sensor see the vehicle move.
#include <gtest/gtest.h>

#include <signal.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bridge_run.h"
#include "candump_log.h"
#include "child_process.h"
#include "run_command.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

struct LoggedFrame {
  double stamp_s = 0.0;
  unsigned id = 0;
  std::string data;  // hex, as written
  std::string flag;  // "T", "R"
};

std::vector<LoggedFrame> read_can_log(const std::string& path) {
  std::vector<LoggedFrame> frames;
  for (const CandumpLine& l : read_candump_log(path)) frames.push_back(LoggedFrame{l.t_s, l.id, l.data_hex, l.flag});
  return frames;
}

constexpr unsigned kThrusterStatus = 0x030, kMcuHeartbeat = 0x701;
bool is_mcu(const LoggedFrame& f) { return f.id == kThrusterStatus || f.id == kMcuHeartbeat; }

// The mission, shortened (two 20-s legs): what the on-board demo flies in both runs.
std::vector<std::string> onboard_demo(const std::string& dir) {
  return {binary_path("lauv-onboard-demo"), "--can", "vcan0", "--dbc", source_path("can-defs/lauv.dbc"), "--quiet",
          "--leg-duration", "20", "--log", dir + "/onboard.csv", "--summary", dir + "/mission.json"};
}

TEST(ReplayEndToEnd, ReplayedMotorControllerFramesAreTheRecordedOnesAndTheMissionStillCompletes) {
  const std::string dir = ::testing::TempDir() + "/lauv-e2e-replay";
  run_command("rm -rf " + dir + " && mkdir -p " + dir + "/recorded " + dir + "/replayed");
  {
    BridgeRunOptions record;
    record.extra = {"--control", "none"};
    BridgeRun bridge(ExistingFolder{dir + "/recorded"}, record);
    ChildProcess onboard(onboard_demo(dir + "/recorded"), dir + "/recorded/onboard.out");
    ASSERT_EQ(onboard.wait(240.0), 0) << read_file(dir + "/recorded/onboard.out");
    ASSERT_EQ(bridge.stop(), 0) << bridge.output();
  }
  const std::string recorded_log = dir + "/recorded/run/can.log";
  {
    BridgeRunOptions replay;
    replay.command = {"replay", recorded_log, "--nodes", "MCU"};
    replay.extra = {"--control", "none"};
    replay.quiet = false;  // it says what it replays
    BridgeRun bridge(ExistingFolder{dir + "/replayed"}, replay);
    ChildProcess onboard(onboard_demo(dir + "/replayed"), dir + "/replayed/onboard.out");
    EXPECT_EQ(onboard.wait(240.0), 0) << read_file(dir + "/replayed/onboard.out");
    EXPECT_EQ(bridge.stop(), 0) << bridge.output();
  }
  const std::string bridge_out = read_file(dir + "/replayed/bridge.out");
  EXPECT_NE(bridge_out.find("lauv-hil: replaying "), std::string::npos) << bridge_out;
  EXPECT_NE(bridge_out.find("twins off: can/mcu"), std::string::npos) << bridge_out;

  // The mission completed with the replayed motor controller, whose frames the demo took intact.
  const auto mission = nlohmann::json::parse(read_file(dir + "/replayed/mission.json"));
  EXPECT_TRUE(mission["mission_completed"].get<bool>()) << mission.dump();
  EXPECT_GT(mission["frames_received"]["MCU_ThrusterStatus"].get<int>(), 100) << mission.dump();
  const auto& mcu_e2e = mission["e2e"]["per_message"]["MCU_ThrusterStatus"];
  EXPECT_EQ(mcu_e2e["bad_crc"].get<int>() + mcu_e2e["stale"].get<int>() + mcu_e2e["wrong_length"].get<int>(), 0) << mcu_e2e.dump();

  // The run: no motor controller twin; every replayed frame counted and on the bus.
  const auto summary = nlohmann::json::parse(read_file(dir + "/replayed/run/summary.json"));
  EXPECT_FALSE(summary["devices"].contains("motor_controller")) << summary["devices"].dump();
  EXPECT_TRUE(summary["devices"].contains("servo_controller")) << summary["devices"].dump();
  const auto& replay = summary["replay"];
  ASSERT_TRUE(replay.is_object()) << summary.dump();
  EXPECT_EQ(replay["nodes"], nlohmann::json::array({"MCU"}));
  EXPECT_GT(replay["actuator_updates"].get<int>(), 100) << replay.dump();
  EXPECT_GT(replay["skipped"]["by_node"]["AHRS"].get<int>(), 1000) << replay.dump();
  EXPECT_GT(replay["skipped"]["by_node"]["OBC"].get<int>(), 1000) << replay.dump();
  EXPECT_EQ(replay["not_sent"].get<int>(), 0) << replay.dump();

  // On the bus (the replay's can.log): the MCU frames are exactly the recorded ones, in order,
  // sent (T), as many as the summary says, at the recorded times since each log's first frame.
  const std::vector<LoggedFrame> recorded = read_can_log(recorded_log);
  const std::vector<LoggedFrame> replayed = read_can_log(dir + "/replayed/run/can.log");
  ASSERT_FALSE(recorded.empty());
  ASSERT_FALSE(replayed.empty());
  std::vector<LoggedFrame> recorded_mcu, replayed_mcu;
  for (const auto& f : recorded)
    if (is_mcu(f)) recorded_mcu.push_back(f);
  for (const auto& f : replayed)
    if (is_mcu(f)) replayed_mcu.push_back(f);
  EXPECT_EQ(replayed_mcu.size(), replay["replayed_frames"].get<std::size_t>());
  ASSERT_GT(replayed_mcu.size(), 300u);  // 10 Hz status + 1 Hz heartbeat over a minute
  ASSERT_LE(replayed_mcu.size(), recorded_mcu.size());
  double worst_offset_s = 0.0, worst_period_error_s = 0.0;
  for (std::size_t i = 0; i < replayed_mcu.size(); ++i) {
    ASSERT_EQ(replayed_mcu[i].id, recorded_mcu[i].id) << "frame " << i;
    ASSERT_EQ(replayed_mcu[i].data, recorded_mcu[i].data) << "frame " << i;
    ASSERT_EQ(replayed_mcu[i].flag, "T") << "frame " << i;
    const double replayed_t = replayed_mcu[i].stamp_s - replayed.front().stamp_s;
    const double recorded_t = recorded_mcu[i].stamp_s - recorded.front().stamp_s;
    worst_offset_s = std::max(worst_offset_s, std::abs(replayed_t - recorded_t));
    if (i > 0)
      worst_period_error_s =
          std::max(worst_period_error_s, std::abs((replayed_mcu[i].stamp_s - replayed_mcu[i - 1].stamp_s) -
                                                  (recorded_mcu[i].stamp_s - recorded_mcu[i - 1].stamp_s)));
  }
  // Pass/fail: the frames follow the recorded times (a wrong origin or time scale is seconds off
  // over the mission). How closely is the scheduler's business on a loaded machine (64 ms seen
  // beside a nice-19 build): reported below and in the README, not asserted.
  EXPECT_LT(worst_offset_s, 1.0);
  std::fprintf(stderr, "replayed %zu MCU frames: worst offset %.2f ms, worst period error %.2f ms, %d late (> 2 ms)\n",
               replayed_mcu.size(), worst_offset_s * 1e3, worst_period_error_s * 1e3, replay["late"].get<int>());
}

}  // namespace
}  // namespace lauv::test
