// A world of three LAUVs end to end: alpha on vcan0 and bravo on vcan1, each flown by its own
// `lauv-onboard-demo` (a separate process that knows only its bus and the DBC), and charlie
// with the real LAUV's serial devices on ptys; then two vehicles driven into each other on
// their own buses, whose AHRS frames show the knock.
#include <gtest/gtest.h>

#include <signal.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_run.h"
#include "candump_log.h"
#include "child_process.h"
#include "dbc.h"
#include "run_command.h"
#include "test_paths.h"
#include "test_files.h"

namespace lauv::test {
namespace {

using lauv::test::write_file;

std::string fresh_dir(const std::string& name) { return lauv::test::fresh_test_dir("lauv-e2e-world-" + name); }

// The interfaces of every frame in a can.log ("(stamp) IFACE ID#DATA T|R").
std::vector<std::string> interfaces_in(const std::string& can_log) {
  std::vector<std::string> found;
  std::istringstream in(read_file(can_log));
  for (std::string stamp, iface, rest; in >> stamp >> iface && std::getline(in, rest);)
    if (std::find(found.begin(), found.end(), iface) == found.end()) found.push_back(iface);
  return found;
}

TEST(WorldEndToEnd, TwoVehiclesOnTwoBusesFlyTheirMissionsBesideASerialOne) {
  const std::string dir = fresh_dir("missions");
  write_file(dir + "/world.yaml", fmt::format(R"(environment:
  seabed_enabled: true
  seabed_depth_m: 40.0
vehicles:
  - name: alpha
    extends: {0}/config/lauv.yaml
    can: {{interface: vcan0}}
    simulation: {{seed: 1, initial: {{position_ned_m: [0.0, 0.0, 0.0716]}}}}
  - name: bravo
    extends: {0}/config/lauv.yaml
    can: {{interface: vcan1}}
    simulation: {{seed: 2, initial: {{position_ned_m: [0.0, 200.0, 0.0716], heading_deg: 90.0}}}}
  - name: charlie
    extends: {0}/config/lauv-serial.yaml
    serial: {{tty_dir: {1}/charlie-tty}}
    simulation: {{seed: 3, initial: {{position_ned_m: [300.0, 100.0, 0.0716]}}}}
)",
                                         LAUV_SOURCE_DIR, dir));
  BridgeRunOptions three_vehicles;
  three_vehicles.world = dir + "/world.yaml";
  BridgeRun bridge(ExistingFolder{dir}, three_vehicles);
  std::vector<std::unique_ptr<ChildProcess>> onboard;
  for (const std::string bus : {"vcan0", "vcan1"})
    onboard.push_back(std::make_unique<ChildProcess>(
        std::vector<std::string>{binary_path("lauv-onboard-demo"), "--can", bus, "--dbc", source_path("can-defs/lauv.dbc"), "--quiet",
                                 "--log", dir + "/onboard-" + bus + ".csv", "--summary", dir + "/mission-" + bus + ".json"},
        dir + "/onboard-" + bus + ".out"));
  for (std::size_t i = 0; i < onboard.size(); ++i) EXPECT_EQ(onboard[i]->wait(400.0), 0) << read_file(dir + "/onboard-vcan" + std::to_string(i) + ".out");
  EXPECT_EQ(bridge.stop(), 0) << bridge.output();

  for (const std::string bus : {"vcan0", "vcan1"}) {
    const auto mission = nlohmann::json::parse(read_file(dir + "/mission-" + bus + ".json"));
    EXPECT_TRUE(mission["mission_completed"].get<bool>()) << bus;
    ASSERT_EQ(mission["legs"].size(), 2u) << bus;
    for (const auto& leg : mission["legs"]) {
      EXPECT_LE(leg["depth_error_max_m"].get<double>(), 0.3) << bus << " " << leg.dump();
      EXPECT_LE(leg["heading_error_max_deg"].get<double>(), 5.0) << bus << " " << leg.dump();
    }
    EXPECT_EQ(mission["e2e"]["bad_crc"].get<int>(), 0) << bus;
    EXPECT_EQ(mission["e2e"]["stale"].get<int>(), 0) << bus;
  }
  // Each vehicle's bus in its own can.log, nothing of the other's.
  EXPECT_EQ(interfaces_in(dir + "/run/alpha/can.log"), std::vector<std::string>{"vcan0"});
  EXPECT_EQ(interfaces_in(dir + "/run/bravo/can.log"), std::vector<std::string>{"vcan1"});
  const auto alpha = nlohmann::json::parse(read_file(dir + "/run/alpha/summary.json"));
  const auto bravo = nlohmann::json::parse(read_file(dir + "/run/bravo/summary.json"));
  EXPECT_GT(alpha["devices"]["servo_controller"]["frames_in"].get<int>(), 1000);
  EXPECT_GT(bravo["devices"]["servo_controller"]["frames_in"].get<int>(), 1000);
  EXPECT_EQ(alpha["devices"]["servo_controller"]["lost_commands"].get<int>(), 0);
  EXPECT_EQ(bravo["devices"]["servo_controller"]["lost_commands"].get<int>(), 0);
  // charlie lived in the same world: its twins on its ptys, its truth every step.
  // (The decoded log: the hex log's lines are the line's write chunks, which split a sentence
  // wherever the wakes fell.)
  EXPECT_NE(read_file(dir + "/run/charlie/serial-umodem.decoded.log").find("dev>D $CAREV,000000,INIT,"), std::string::npos);
  const auto world = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  ASSERT_EQ(world["vehicles"].size(), 3u);
  EXPECT_EQ(world["contacts_started"].get<int>(), 0);  // 200 m apart all the way
  // Both dived (the mission's 3 m), charlie (no controller) stayed afloat.
  EXPECT_LT(world["vehicles"][2]["depth_m"].get<double>(), 0.2);
}

// alpha and bravo run at each other at 5 m; each one's AHRS_Accel on its own bus shows the knock.
TEST(WorldEndToEnd, AContactShowsInBothVehiclesAhrsFrames) {
  const std::string dir = fresh_dir("contact");
  write_file(dir + "/world.yaml", fmt::format(R"(vehicles:
  - name: alpha
    extends: {0}/config/lauv.yaml
    can: {{interface: vcan0}}
    simulation: {{seed: 1, initial: {{position_ned_m: [0.0, 0.0, 5.0], surge_m_s: 1.5}}}}
  - name: bravo
    extends: {0}/config/lauv.yaml
    can: {{interface: vcan1}}
    simulation: {{seed: 2, initial: {{position_ned_m: [4.0, 0.0, 5.0], heading_deg: 180.0, surge_m_s: 1.5}}}}
)",
                                         LAUV_SOURCE_DIR));
  const CommandResult r = run_command(fmt::format("'{}' run --world {}/world.yaml --fast --duration 3 --quiet --control none --log-dir {}/run",
                                                  binary_path("lauv-hil"), dir, dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const can::Database dbc = can::Database::load_file(source_path("can-defs/lauv.dbc"));
  const can::SignalDef& accel_x = dbc.message("AHRS_Accel").signal("AccelX");
  for (const std::string vehicle : {"alpha", "bravo"}) {
    // The largest forward deceleration the accelerometer reported.
    double min_accel_x = 0.0;
    int frames = 0;
    for (const CandumpLine& l : read_candump_log(dir + "/run/" + vehicle + "/can.log")) {
      if (l.id != 0x022 || l.frame.extended) continue;  // AHRS_Accel (34)
      min_accel_x = std::min(min_accel_x, can::decode(accel_x, l.frame.data.data()));
      ++frames;
    }
    EXPECT_GE(frames, 90) << vehicle;  // 50 Hz for 3 s, less the boot
    // Cruising, the water decelerates it by well under 1 m/s^2; the knock by far more.
    EXPECT_LT(min_accel_x, -5.0) << vehicle;
    EXPECT_NE(read_file(dir + "/run/" + vehicle + "/events.jsonl").find("\"contact\""), std::string::npos) << vehicle;
  }
}

}  // namespace
}  // namespace lauv::test
