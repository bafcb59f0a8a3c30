// Fault injection seen from outside, on a real SocketCAN bus (vcan through tools/with-vcan):
// `lauv-hil run --scenario ...` as a separate process; the test is the on-board computer
// with a raw CAN socket and checks what each fault does to the frames on the wire, in the
// windows the bridge's events log says each fault was active.
#include <gtest/gtest.h>

#include <cstdio>

#include <signal.h>
#include <time.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_facts.h"
#include "bridge_run.h"
#include "child_process.h"
#include "dbc.h"
#include "e2e.h"
#include "run_command.h"
#include "pty_driver.h"
#include "run_logs.h"
#include "test_can_socket.h"
#include "test_paths.h"
#include "test_files.h"

namespace lauv::test {
namespace {

const can::Database& dbc() {
  static const can::Database db = can::Database::load_file(source_path("can-defs/lauv.dbc"));
  return db;
}

std::string fresh_dir(const std::string& name) { return lauv::test::fresh_test_dir("lauv-e2e-faults-" + name); }

// lauv-hil run on vcan0 with one scenario file, ending by itself after duration_s.
BridgeRunOptions timed_scenario(const std::string& scenario_file, const std::string& duration_s) {
  BridgeRunOptions run;
  run.scenarios = {scenario_file};
  run.extra = {"--duration", duration_s};
  return run;
}

using lauv::test::write_file;

struct Seen {
  double t_wall_s;
  can::CanFrame frame;
};

std::vector<Seen> of_id(const std::vector<Seen>& all, std::uint32_t id, double from_s, double to_s) {
  std::vector<Seen> out;
  for (const auto& s : all)
    if (s.frame.id == id && s.t_wall_s >= from_s && s.t_wall_s <= to_s) out.push_back(s);
  return out;
}

double decode(const can::CanFrame& f, const std::string& message, const std::string& signal) {
  return can::decode(dbc().message(message).signal(signal), f.data.data());
}

constexpr const char* kWireScenario = R"(name: wire-faults
description: one window per fault kind, for the end-to-end test
faults:
  - {name: euler-drop, kind: drop, target: {message: AHRS_Euler}, params: {probability: 0.5}, trigger: {at_s: 3}, duration_s: 4}
  - {name: accel-reorder, kind: reorder, target: {message: AHRS_Accel}, trigger: {at_s: 3}, duration_s: 4}
  - {name: depth-jitter, kind: delay, target: {message: DEPTH_Data}, params: {delay_s: 0.3, jitter_s: 0.25, keep_order: false}, trigger: {at_s: 3}, duration_s: 4}
  - {name: mcu-dup, kind: duplicate, target: {message: MCU_ThrusterStatus}, trigger: {at_s: 8}, duration_s: 2}
  - {name: scu-crc, kind: corrupt, target: {message: SCU_FinStatus}, params: {mode: crc}, trigger: {at_s: 8}, duration_s: 2}
  - {name: rates-dlc, kind: corrupt, target: {message: AHRS_Rates}, params: {mode: dlc, dlc: 6}, trigger: {at_s: 8}, duration_s: 2}
  - {name: hello, kind: inject, params: {frame: "123#DEADBEEF"}, trigger: {at_s: 11}}
  - {name: babble, kind: flood, params: {frame: "7FE#01", rate_hz: 200}, trigger: {at_s: 11}, duration_s: 1}
  - {name: gps-silent, kind: silence, target: {device: gps}, trigger: {at_s: 13}, duration_s: 2}
  - {name: depth-dropout, kind: dropout, target: {device: depth_sensor}, trigger: {at_s: 13}, duration_s: 2}
  - {name: rates-counter, kind: counter, target: {message: AHRS_Rates}, params: {mode: freeze}, trigger: {at_s: 13}, duration_s: 2}
  - {name: yaw-bias, kind: bias, target: {device: ahrs, field: heading_deg}, params: {value: 30}, trigger: {at_s: 13}, duration_s: 2}
  - {name: bus-off, kind: bus_off, trigger: {at_s: 16}, duration_s: 1.5}
  - {name: scu-reboot, kind: reboot, target: {device: servo_controller}, trigger: {at_s: 19}}
)";

// The frames seen on the wire during the run of kWireScenario, and the faults' windows.
struct Wire {
  const std::vector<Seen>& seen;
  const std::map<std::string, FaultWindow>& w;
  std::vector<Seen> inside(const std::string& fault, std::uint32_t id) const {
    const FaultWindow& on_off = w.at(fault);
    return of_id(seen, id, on_off.on_wall_s + 0.05, on_off.last_off_wall_s - 0.05);
  }
  double span(const std::string& fault) const { return w.at(fault).last_off_wall_s - w.at(fault).on_wall_s - 0.1; }
  // Healthy traffic before the first fault.
  std::vector<Seen> healthy(std::uint32_t id) const {
    const double before_s = w.at("euler-drop").on_wall_s;
    return of_id(seen, id, before_s - 1.5, before_s - 0.03);
  }
};

// What the faults on single messages did: drop, reorder, delay, duplicate, corrupt.
void expect_the_message_faults(const Wire& wire) {
  const auto& w = wire.w;
  const auto inside = [&](const std::string& fault, std::uint32_t id) { return wire.inside(fault, id); };
  const auto span = [&](const std::string& fault) { return wire.span(fault); };
  const auto healthy = [&](std::uint32_t id) { return wire.healthy(id); };
  // drop 0.5: AHRS_Euler (50 Hz) arrives about half the time.
  const double euler_ratio = static_cast<double>(inside("euler-drop", 0x020).size()) / (span("euler-drop") / 0.02);
  EXPECT_NEAR(euler_ratio, 0.5, 0.15);
  // reorder: the E2E counters of AHRS_Accel go backwards once per swapped pair.
  const auto accel = inside("accel-reorder", 0x022);
  int backwards = 0;
  for (std::size_t i = 1; i < accel.size(); ++i)
    backwards += ((decode(accel[i].frame, "AHRS_Accel", "Counter") - decode(accel[i - 1].frame, "AHRS_Accel", "Counter") + 16) >= 24 ||
                  decode(accel[i].frame, "AHRS_Accel", "Counter") < decode(accel[i - 1].frame, "AHRS_Accel", "Counter"))
                     ? 1
                     : 0;
  EXPECT_GT(backwards, static_cast<int>(accel.size()) / 4) << accel.size();
  // delay 0.3 s + U(0, 0.25 s), order not kept: nothing for 0.3 s after the onset, then
  // DEPTH_Data (10 Hz) out of order (its counters go backwards); before, always in order.
  auto out_of_order = [](const std::vector<Seen>& frames) {
    int n = 0;
    for (std::size_t i = 1; i < frames.size(); ++i) {
      const int step = (static_cast<int>(decode(frames[i].frame, "DEPTH_Data", "Counter")) -
                        static_cast<int>(decode(frames[i - 1].frame, "DEPTH_Data", "Counter")) + 16) % 16;
      n += step > 8 ? 1 : 0;
    }
    return n;
  };
  const auto depth_delayed = inside("depth-jitter", 0x050);
  ASSERT_GT(depth_delayed.size(), 20u);
  EXPECT_GE(depth_delayed.front().t_wall_s - w.at("depth-jitter").on_wall_s, 0.25);
  EXPECT_GE(out_of_order(depth_delayed), 3);
  EXPECT_EQ(out_of_order(healthy(0x050)), 0);
  // duplicate: every MCU status twice, byte for byte.
  const auto mcu = inside("mcu-dup", 0x030);
  EXPECT_NEAR(static_cast<double>(mcu.size()), 2.0 * span("mcu-dup") / 0.1, 3.0);
  // corrupt crc: every SCU_FinStatus inside fails its CRC; before, none does.
  const auto& fin_status = dbc().message("SCU_FinStatus");
  int bad_inside = 0, bad_before = 0;
  const auto fins = inside("scu-crc", 0x040);
  for (const auto& s : fins) bad_inside += can::frame_crc(fin_status, s.frame) != s.frame.data[7] ? 1 : 0;
  for (const auto& s : healthy(0x040)) bad_before += can::frame_crc(fin_status, s.frame) != s.frame.data[7] ? 1 : 0;
  EXPECT_GT(fins.size(), 20u);
  EXPECT_EQ(bad_inside, static_cast<int>(fins.size()));
  EXPECT_EQ(bad_before, 0);
  // corrupt dlc: AHRS_Rates comes with 6 bytes.
  for (const auto& s : inside("rates-dlc", 0x021)) EXPECT_EQ(s.frame.len, 6);
}

// Inject and flood, then what the faults on nodes and the bus did: silence, dropout, counter,
// bias, bus off, reboot.
void expect_the_node_and_bus_faults(const Wire& wire) {
  const auto& seen = wire.seen;
  const auto& w = wire.w;
  const auto inside = [&](const std::string& fault, std::uint32_t id) { return wire.inside(fault, id); };
  const auto healthy = [&](std::uint32_t id) { return wire.healthy(id); };
  // inject once, flood at 200 Hz for 1 s.
  const auto hello = of_id(seen, 0x123, 0, 1e300);
  ASSERT_EQ(hello.size(), 1u);
  EXPECT_EQ(hello[0].frame.len, 4);
  EXPECT_EQ(hello[0].frame.data[0], 0xDE);
  EXPECT_EQ(hello[0].frame.data[3], 0xEF);
  EXPECT_NEAR(static_cast<double>(of_id(seen, 0x7FE, 0, 1e300).size()), 200.0, 3.0);
  // silence: nothing from the GPS node; dropout: no DEPTH_Data, but its heartbeat goes on.
  for (std::uint32_t id : {0x070u, 0x071u, 0x706u}) EXPECT_TRUE(inside("gps-silent", id).empty()) << id;
  EXPECT_TRUE(inside("depth-dropout", 0x050).empty());
  EXPECT_GE(of_id(seen, 0x704, w.at("depth-dropout").on_wall_s, w.at("depth-dropout").last_off_wall_s).size(), 1u);
  // counter freeze: one AHRS_Rates counter value all along (the receiver sees repeats).
  const auto rates = inside("rates-counter", 0x021);
  ASSERT_GT(rates.size(), 50u);
  for (const auto& s : rates) EXPECT_EQ(decode(s.frame, "AHRS_Rates", "Counter"), decode(rates[0].frame, "AHRS_Rates", "Counter"));
  // bias on the heading the AHRS samples: +30 deg in AHRS_Euler.Yaw, as the device reports it.
  const auto yaw_in = inside("yaw-bias", 0x020);
  const auto yaw_before = healthy(0x020);
  ASSERT_FALSE(yaw_in.empty());
  ASSERT_FALSE(yaw_before.empty());
  EXPECT_NEAR((decode(yaw_in.back().frame, "AHRS_Euler", "Yaw") - decode(yaw_before.back().frame, "AHRS_Euler", "Yaw")) * 180.0 /
                  std::numbers::pi,
              30.0, 2.0);
  // bus off: not one frame from the bridge.
  EXPECT_EQ(of_id(seen, 0x020, w.at("bus-off").on_wall_s + 0.03, w.at("bus-off").last_off_wall_s - 0.03).size(), 0u);
  int any_in_bus_off = 0;
  for (const auto& s : seen) any_in_bus_off += s.t_wall_s > w.at("bus-off").on_wall_s + 0.03 && s.t_wall_s < w.at("bus-off").last_off_wall_s - 0.03;
  EXPECT_EQ(any_in_bus_off, 0);
  EXPECT_GT(of_id(seen, 0x020, w.at("bus-off").last_off_wall_s + 0.1, w.at("bus-off").last_off_wall_s + 1.0).size(), 30u);  // and back
  // reboot: the servo controller's uptime starts again and its status pauses for the boot phase.
  const double reboot_s = w.at("scu-reboot").on_wall_s;
  const auto hb_after = of_id(seen, 0x702, reboot_s, reboot_s + 2.5);
  ASSERT_FALSE(hb_after.empty());
  EXPECT_LE(decode(hb_after.front().frame, "SCU_Heartbeat", "Uptime"), 1.0);
  EXPECT_TRUE(of_id(seen, 0x040, reboot_s + 0.05, reboot_s + 0.9).empty());
}

TEST(FaultEndToEnd, EveryBusFaultKindShowsOnTheWire) {
  const std::string dir = fresh_dir("wire");
  write_file(dir + "/wire.yaml", kWireScenario);
  TestCanSocket bus("vcan0");
  BridgeRun bridge(ExistingFolder{dir}, timed_scenario(dir + "/wire.yaml", "21.5"));
  std::vector<Seen> seen;
  const double give_up_s = wall_now_s() + 40.0;
  while (bridge.running() && wall_now_s() < give_up_s) {
    if (auto f = bus.receive(0.05)) seen.push_back({bus.last_stamp_s() > 0 ? bus.last_stamp_s() : wall_now_s(), *f});
  }
  ASSERT_EQ(bridge.wait(5.0), 0) << read_file(dir + "/bridge.out");
  const auto w = fault_windows(dir + "/run/events.jsonl");
  ASSERT_EQ(w.size(), 14u) << read_file(dir + "/run/events.jsonl");
  const Wire wire{seen, w};
  ASSERT_NO_FATAL_FAILURE(expect_the_message_faults(wire));
  ASSERT_NO_FATAL_FAILURE(expect_the_node_and_bus_faults(wire));

  // faults.log marks what the faults did, in candump syntax first.
  const std::string marks = read_file(dir + "/run/faults.log");
  for (const char* action : {" tx dropped ", " tx delayed ", " tx duplicated ", " tx corrupted ", " tx injected ", " tx silenced ",
                             " tx dropout ", " tx altered ", " tx bus_off ", " tx reordered "})
    EXPECT_NE(marks.find(action), std::string::npos) << action;
  EXPECT_NE(marks.find(") vcan0 123#DEADBEEF tx injected fault=7:hello"), std::string::npos);
}

can::CanFrame thruster_command(double rpm, std::uint8_t counter) {
  const auto& m = dbc().message("OBC_ThrusterCmd");
  can::CanFrame f = can::make_frame(m);
  can::encode(m.signal("RpmSetpoint"), rpm, f.data.data());
  can::encode(m.signal("Enable"), 1, f.data.data());
  can::seal(m, f, counter);
  return f;
}

// Commands at 20 Hz for 4 s through a bridge with the given extra arguments; its summary.
nlohmann::json command_run(const std::string& name, const std::string& scenario_yaml) {
  const std::string dir = fresh_dir(name);
  BridgeRunOptions run;
  if (!scenario_yaml.empty()) run.scenario_yamls = {scenario_yaml};
  TestCanSocket bus("vcan0");
  BridgeRun bridge(ExistingFolder{dir}, run);
  // The motor controller is past its boot (its heartbeat says Operational): commands count.
  EXPECT_TRUE(wait_for_operational(bus, dbc().message("MCU_Heartbeat").id)) << read_file(dir + "/bridge.out");
  for (int i = 0; i < 80; ++i) {
    bus.send(thruster_command(800, static_cast<std::uint8_t>(i % 16)));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the driver's command rate (20 Hz)
  }
  return bridge.stop_and_summary();
}

TEST(FaultEndToEnd, CommandFaultsDropAndDelayWhatTheDevicesReceive) {
  // Every 2nd command lost on its way to the motor controller: it counts the counter gaps.
  const auto dropped = command_run("cmd-drop",
                                   "faults:\n  - {kind: drop, target: {message: OBC_ThrusterCmd, direction: from_onboard}, "
                                   "params: {every_nth: 2}}\n");
  // (Commands that arrive while it still boots are delivered but ignored.)
  const auto& mcu = dropped["devices"]["motor_controller"];
  EXPECT_NEAR(mcu["frames_in"].get<double>() + mcu["ignored_while_booting"].get<double>(), 40.0, 1.0) << mcu.dump();
  EXPECT_NEAR(mcu["lost_commands"].get<double>(), 40.0, 2.0) << mcu.dump();
  // A 25 ms delay shows in the command-to-step latency the bridge measures (a command takes
  // effect at the first step at or after its delayed arrival: +25..35 ms at a 10 ms step).
  const auto healthy = command_run("cmd-healthy", "");
  const auto delayed = command_run("cmd-delay",
                                   "faults:\n  - {kind: delay, target: {device: motor_controller, direction: from_onboard}, "
                                   "params: {delay_s: 0.025}}\n");
  // Medians (the histogram's buckets are 26 % wide) and means (a slow start adds outliers).
  const auto& h = healthy["timing"]["command_to_step"];
  const auto& d = delayed["timing"]["command_to_step"];
  EXPECT_LE(h["p50_s"].get<double>(), 0.02) << h.dump();
  EXPECT_GE(d["p50_s"].get<double>(), 0.025) << d.dump();
  EXPECT_LE(d["p50_s"].get<double>(), 0.06) << d.dump();
  EXPECT_GE(d["mean_s"].get<double>() - h["mean_s"].get<double>(), 0.015) << h.dump() << d.dump();
  EXPECT_EQ(delayed["devices"]["motor_controller"]["lost_commands"].get<int>(), 0);
}

TEST(FaultEndToEnd, SameScenarioAndSeedGiveByteIdenticalLogsInFastMode) {
  const std::string scenario = source_path("config/scenarios/flaky-can-node.yaml");
  auto run = [&](const std::string& name, const std::string& seed) {
    const std::string dir = fresh_dir(name);
    const auto r = run_command(fmt::format("{} run --config {} --can vcan0 --fast --duration 120 --quiet --seed {} --control none "
                                           "--scenario {} --log-dir {}/run",
                                           binary_path("lauv-hil"), source_path("config/lauv.yaml"), seed, scenario, dir));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return dir + "/run";
  };
  const std::string a = run("seed-a", "7"), b = run("seed-b", "7"), c = run("seed-c", "8");
  for (const char* log : {"/can.log", "/truth.csv", "/events.jsonl", "/faults.log"}) {
    const std::string text = read_file(a + log);
    EXPECT_GT(text.size(), 1000u) << log;
    EXPECT_EQ(text, read_file(b + log)) << log << " differs between two runs with seed 7";
  }
  EXPECT_NE(read_file(a + "/faults.log"), read_file(c + "/faults.log")) << "another seed, other random faults";
}

}  // namespace
}  // namespace lauv::test

namespace lauv::test {
namespace {

// The demo mission with config/scenarios/fin-jam.yaml: the jam at 10 s drives the first leg's
// depth error out of its tolerance; clearing the fault live through `lauv-hil ctl` gives the
// controller its fin back and the second leg is in tolerance again. The bridge keeps real time.
TEST(FaultEndToEnd, FinJamBreaksTheMissionAndClearingItRestoresControl) {
  const std::string dir = fresh_dir("fin-jam");
  BridgeRunOptions run;
  run.scenarios = {source_path("config/scenarios/fin-jam.yaml")};
  BridgeRun bridge(ExistingFolder{dir}, run);
  ChildProcess onboard({binary_path("lauv-onboard-demo"), "--can", "vcan0", "--dbc", source_path("can-defs/lauv.dbc"), "--quiet",
                        "--leg-duration", "45", "--summary", dir + "/mission.json"},
                       dir + "/onboard.out");
  // Leg 1 runs from the end of the boot (~2 s) to ~47 s: clear the jam a little before its end.
  const std::string socket = dir + "/run/control.sock";
  // In the daemon's virtual time (a loaded host may lag the wall clock).
  ASSERT_TRUE(wait_for_sim_time(dir + "/run", 40.0, 120.0)) << read_file(dir + "/bridge.out");
  const auto faults = run_command(fmt::format("{} ctl --socket {} --json faults", binary_path("lauv-hil"), socket));
  ASSERT_EQ(faults.exit_code, 0) << faults.err;
  EXPECT_NE(faults.out.find("\"state\":\"active\""), std::string::npos) << faults.out;
  const auto cleared = run_command(fmt::format("{} ctl --socket {} clear-fault 1", binary_path("lauv-hil"), socket));
  ASSERT_EQ(cleared.exit_code, 0) << cleared.err;
  EXPECT_EQ(onboard.wait(200.0), 0) << read_file(dir + "/onboard.out");
  EXPECT_EQ(bridge.stop(), 0) << bridge.output();

  const auto mission = nlohmann::json::parse(read_file(dir + "/mission.json"));
  ASSERT_EQ(mission["legs"].size(), 2u) << mission.dump();
  EXPECT_GT(mission["legs"][0]["depth_error_max_m"].get<double>(), 0.3) << mission["legs"][0].dump();
  EXPECT_LE(mission["legs"][1]["depth_error_max_m"].get<double>(), 0.3) << mission["legs"][1].dump();
  EXPECT_LE(mission["legs"][1]["heading_error_max_deg"].get<double>(), 5.0) << mission["legs"][1].dump();
  const auto summary = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  // The run kept stepping through the fault and the live control. How late its steps were is a
  // scheduling fact of the machine (reported, see `lauv-hil jitter`); only a stall fails the test.
  std::printf("fin-jam run: step lateness p99 %.3f s, max %.3f s\n",
              summary["timing"]["step_lateness"]["p99_s"].get<double>(), summary["max_step_lateness_s"].get<double>());
  EXPECT_LT(summary["max_step_lateness_s"].get<double>(), 2.0) << summary["timing"].dump();
  EXPECT_EQ(summary["faults"][0]["state"], "cleared");
  const std::string events = read_file(dir + "/run/events.jsonl");
  EXPECT_NE(events.find("\"event\":\"fault_on\",\"detail\":\"1:port-fin-jam kind=fin_stuck fin=1"), std::string::npos) << events;
  EXPECT_NE(events.find("\"event\":\"fault_cleared\""), std::string::npos);
}

}  // namespace
}  // namespace lauv::test

namespace lauv::test {
namespace {

// Device and physics faults as the devices report them: the motor reversed and dead under a
// steady command, the GPS without a fix, a drifting depth, a frozen AHRS, a leak that sinks
// the vehicle.
TEST(FaultEndToEnd, DeviceAndPhysicsFaultsShowInWhatTheDevicesReport) {
  const std::string dir = fresh_dir("physics");
  write_file(dir + "/p.yaml", R"(faults:
  - {name: gps-no-fix, kind: gps_no_fix, target: {device: gps}, trigger: {at_s: 7}, duration_s: 2.5}
  - {name: depth-drift, kind: drift, target: {device: depth_sensor, field: depth_m}, params: {rate: 1.0}, trigger: {at_s: 2}, duration_s: 4}
  - {name: motor-reversed, kind: thruster_reversed, trigger: {at_s: 4}, duration_s: 3}
  - {name: motor-dead, kind: thruster_dead, trigger: {at_s: 9}, duration_s: 3}
  - {name: ahrs-frozen, kind: frozen, target: {device: ahrs}, trigger: {at_s: 9}, duration_s: 2}
  - {name: leak, kind: leak, params: {rate_N_s: 100, max_N: 200, position_m: [0, 0, 0]}, trigger: {at_s: 12}}
)");
  TestCanSocket bus("vcan0");
  BridgeRun bridge(ExistingFolder{dir}, timed_scenario(dir + "/p.yaml", "16"));
  std::vector<Seen> seen;
  std::uint8_t counter = 0;
  double next_command_s = 0.0;
  const double give_up_s = wall_now_s() + 40.0;
  while (bridge.running() && wall_now_s() < give_up_s) {
    if (wall_now_s() >= next_command_s) {
      bus.send(thruster_command(1000, counter++));
      next_command_s = wall_now_s() + 0.1;
    }
    if (auto f = bus.receive(0.02)) seen.push_back({bus.last_stamp_s() > 0 ? bus.last_stamp_s() : wall_now_s(), *f});
  }
  ASSERT_EQ(bridge.wait(5.0), 0) << read_file(dir + "/bridge.out");
  const auto w = fault_windows(dir + "/run/events.jsonl");
  auto last_in = [&](const std::string& fault, std::uint32_t id) {
    const auto frames = of_id(seen, id, w.at(fault).on_wall_s + 0.05, w.at(fault).last_off_wall_s - 0.05);
    EXPECT_FALSE(frames.empty()) << fault;
    return frames.empty() ? can::CanFrame{} : frames.back().frame;
  };
  auto last_before = [&](const std::string& fault, std::uint32_t id) {
    const auto frames = of_id(seen, id, 0, w.at(fault).on_wall_s - 0.05);
    EXPECT_FALSE(frames.empty()) << fault;
    return frames.empty() ? can::CanFrame{} : frames.back().frame;
  };
  // Reversed: the motor turns the other way at the commanded speed (its status says so).
  EXPECT_GT(decode(last_before("motor-reversed", 0x030), "MCU_ThrusterStatus", "ActualRpm"), 800.0);
  EXPECT_LT(decode(last_in("motor-reversed", 0x030), "MCU_ThrusterStatus", "ActualRpm"), -800.0);
  // Dead: it spins down (0.3 s lag) and stays still though commanded.
  EXPECT_LT(std::abs(decode(last_in("motor-dead", 0x030), "MCU_ThrusterStatus", "ActualRpm")), 50.0);
  // No fix: FixType 0 and no satellites while the fault lasts, a fix before.
  EXPECT_GT(decode(last_before("gps-no-fix", 0x070), "GPS_FixLatitude", "FixType"), 0.0);
  EXPECT_EQ(decode(last_in("gps-no-fix", 0x070), "GPS_FixLatitude", "FixType"), 0.0);
  EXPECT_EQ(decode(last_in("gps-no-fix", 0x070), "GPS_FixLatitude", "Satellites"), 0.0);
  // Drift 1 m/s for 4 s: the reported depth runs away from the truth (the vehicle floats).
  EXPECT_GT(decode(last_in("depth-drift", 0x050), "DEPTH_Data", "Depth") - decode(last_before("depth-drift", 0x050), "DEPTH_Data", "Depth"),
            3.0);
  // Frozen: the AHRS repeats one attitude (every signal but the counter and CRC) while it lasts.
  const auto frozen = of_id(seen, 0x020, w.at("ahrs-frozen").on_wall_s + 0.05, w.at("ahrs-frozen").last_off_wall_s - 0.05);
  ASSERT_GT(frozen.size(), 50u);
  for (const auto& s : frozen)
    for (const char* signal : {"Roll", "Pitch", "Yaw"})
      EXPECT_EQ(decode(s.frame, "AHRS_Euler", signal), decode(frozen.front().frame, "AHRS_Euler", signal)) << signal;
  // Leak: 200 N of water sinks the vehicle the depth sensor reports.
  const auto depth_end = of_id(seen, 0x050, w.at("leak").on_wall_s + 3.5, 1e300);
  ASSERT_FALSE(depth_end.empty());
  EXPECT_GT(decode(depth_end.back().frame, "DEPTH_Data", "Depth") - decode(last_before("leak", 0x050), "DEPTH_Data", "Depth"), 0.3);
}

}  // namespace
}  // namespace lauv::test
