// A bit-error storm on the DEPTH node while `lauv-onboard-demo` flies over vcan0: every DEPTH
// frame fails, the node goes error-passive, bus-off, recovers, fails again, and its frames
// never reach the on-board computer; the demo notices as it would on the vehicle: it stops
// the mission because its depth data is lost (exit 4), and the bridge's events show why.
#include <gtest/gtest.h>

#include <string>

#include "bridge_run.h"
#include "child_process.h"
#include "run_command.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

TEST(BusErrorMission, TheOnboardDemoNoticesADepthNodeKeptBusOffByBitErrors) {
  BridgeRunOptions options;
  options.scenario_yamls = {R"y(name: depth-bit-errors
description: every DEPTH frame fails with a bit error, 5 s after the first command
faults:
  - name: depth-storm
    kind: bus_error
    target: {device: depth}
    params: {type: bit}
    trigger: {after: first_command, plus_s: 5}
    duration_s: 60
)y"};
  BridgeRun bridge("lauv-e2e-bus-error-mission", options);
  ChildProcess onboard({binary_path("lauv-onboard-demo"), "--can", "vcan0", "--dbc", source_path("can-defs/lauv.dbc"),
                        "--quiet", "--summary", bridge.dir() + "/mission.json"},
                       bridge.dir() + "/onboard.out");
  EXPECT_EQ(onboard.wait(120.0), 4) << read_file(bridge.dir() + "/onboard.out");  // kExitSensorDataLost
  const std::string said = read_file(bridge.dir() + "/onboard.out");
  EXPECT_NE(said.find("sensor data lost for more than 2 s: DEPTH_Data"), std::string::npos) << said;
  const std::string events = bridge.run_file("events.jsonl");
  EXPECT_NE(events.find(R"("device":"DEPTH","event":"can_error_passive")"), std::string::npos) << events.substr(0, 2000);
  EXPECT_NE(events.find(R"("device":"DEPTH","event":"can_bus_off")"), std::string::npos);
  EXPECT_NE(events.find(R"("device":"DEPTH","event":"can_error_active")"), std::string::npos);  // recovered, then off again
  // can.log: the error frames (CAN_ERR_PROT_BIT | TX, in the data field).
  const std::string can_log = bridge.run_file("can.log");
  EXPECT_NE(can_log.find("20000288#0000810A"), std::string::npos) << can_log.substr(0, 500);
}

}  // namespace
}  // namespace lauv::test
