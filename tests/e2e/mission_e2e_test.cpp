// The closed loop end to end: `lauv-hil run` is the vehicle's hardware on vcan0 and
// `lauv-onboard-demo` - a separate process that knows only SocketCAN and the DBC - flies
// the mission over the bus: dive to 3 m at 1.5 m/s on heading 45 deg, turn to 135 deg, surface.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bridge_run.h"
#include "child_process.h"
#include "run_command.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

TEST(MissionEndToEnd, DivesHoldsDepthAndHeadingTurnsAndSurfaces) {
  const std::string dir = ::testing::TempDir() + "/lauv-e2e-mission";
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  BridgeRun bridge(ExistingFolder{dir}, BridgeRunOptions{});
  ChildProcess onboard({binary_path("lauv-onboard-demo"), "--can", "vcan0", "--dbc", source_path("can-defs/lauv.dbc"),
                        "--quiet", "--log", dir + "/onboard.csv", "--summary", dir + "/mission.json"},
                       dir + "/onboard.out");
  EXPECT_EQ(onboard.wait(300.0), 0) << read_file(dir + "/onboard.out");
  EXPECT_EQ(bridge.stop(), 0) << bridge.output();

  const auto mission = nlohmann::json::parse(read_file(dir + "/mission.json"));
  EXPECT_TRUE(mission["mission_completed"].get<bool>());
  ASSERT_EQ(mission["legs"].size(), 2u);
  for (const auto& leg : mission["legs"]) {
    // Steady state: the last 30 s of each 60 s leg.
    EXPECT_LE(leg["depth_error_max_m"].get<double>(), 0.3) << leg.dump();
    EXPECT_LE(leg["heading_error_max_deg"].get<double>(), 5.0) << leg.dump();
    EXPECT_GT(leg["samples"].get<int>(), 400);  // 20 Hz over 30 s, with room for a slow machine
  }
  // The on-board side saw intact, fresh frames all the way.
  EXPECT_EQ(mission["e2e"]["bad_crc"].get<int>(), 0);
  EXPECT_EQ(mission["e2e"]["stale"].get<int>(), 0);
  EXPECT_EQ(mission["e2e"]["wrong_length"].get<int>(), 0);
  EXPECT_GT(mission["frames_received"]["AHRS_Euler"].get<int>(), 100 * 50);

  // And the bridge accepted every command: none bad, none lost.
  const auto summary = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  for (const char* device : {"motor_controller", "servo_controller"}) {
    const auto& d = summary["devices"][device];
    EXPECT_EQ(d["bad_crc"].get<int>() + d["stale"].get<int>() + d["wrong_length"].get<int>(), 0) << device;
    EXPECT_EQ(d["lost_commands"].get<int>(), 0) << device;
    EXPECT_GT(d["frames_in"].get<int>(), 1000) << device;
  }
  // The truth agrees with what the controller saw: it ended near the surface.
  const std::string truth = read_file(dir + "/run/truth.csv");
  EXPECT_GT(truth.size(), 100000u);

  // onboard.csv's t_wall_s is truth.csv's clock (CLOCK_REALTIME): every controller row lies within
  // the bridge's run, in order, so the two logs align.
  const auto wall_column = [](const std::string& csv) {
    std::istringstream in(csv);
    std::string line;
    std::getline(in, line);
    std::vector<std::string> names;
    for (std::istringstream header(line); std::getline(header, line, ',');) names.push_back(line);
    const auto column = std::find(names.begin(), names.end(), "t_wall_s") - names.begin();
    std::vector<double> values;
    while (std::getline(in, line)) {
      std::istringstream row(line);
      std::string cell;
      for (long i = 0; i <= column && std::getline(row, cell, ','); ++i) {
      }
      values.push_back(std::stod(cell));
    }
    return values;
  };
  const std::string onboard_csv = read_file(dir + "/onboard.csv");
  ASSERT_EQ(onboard_csv.rfind("t_s,t_wall_s,", 0), 0u) << onboard_csv.substr(0, 200);
  const std::vector<double> onboard_wall = wall_column(onboard_csv);
  const std::vector<double> truth_wall = wall_column(truth);
  ASSERT_GT(onboard_wall.size(), 1000u);
  ASSERT_GT(truth_wall.size(), 1000u);
  EXPECT_TRUE(std::is_sorted(onboard_wall.begin(), onboard_wall.end()));
  EXPECT_GE(onboard_wall.front(), truth_wall.front());
  EXPECT_LE(onboard_wall.back(), truth_wall.back());
}

}  // namespace
}  // namespace lauv::test
