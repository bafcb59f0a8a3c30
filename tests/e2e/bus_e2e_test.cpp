// End-to-end on a real SocketCAN bus (vcan, through tools/with-vcan): `lauv-hil run` as a
// separate process; the test and can-utils play the on-board computer.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <chrono>
#include <cmath>
#include <fstream>
#include <atomic>
#include <functional>
#include <optional>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_facts.h"
#include "bridge_run.h"
#include "candump_log.h"
#include "child_process.h"
#include "dbc.h"
#include "e2e.h"
#include "run_command.h"
#include "test_can_socket.h"
#include "test_paths.h"
#include "test_files.h"

namespace lauv::test {
namespace {

const can::Database& dbc() {
  static const can::Database db = can::Database::load_file(source_path("can-defs/lauv.dbc"));
  return db;
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// lauv-hil run on vcan0 in the background (config/lauv.yaml), stopped with SIGTERM at the end of the test.
BridgeRunOptions can_run(std::vector<std::string> extra = {}) {
  BridgeRunOptions o;
  o.extra = std::move(extra);
  return o;
}

can::CanFrame thruster_command(double rpm, bool enable, std::uint8_t counter) {
  const auto& m = dbc().message("OBC_ThrusterCmd");
  can::CanFrame f = can::make_frame(m);
  can::encode(m.signal("RpmSetpoint"), rpm, f.data.data());
  can::encode(m.signal("Enable"), enable ? 1 : 0, f.data.data());
  can::seal(m, f, counter);
  return f;
}

double decode(const can::CanFrame& f, const std::string& message, const std::string& signal) {
  return can::decode(dbc().message(message).signal(signal), f.data.data());
}

// The fact a test waits for instead of sleeping through the boot: the node's heartbeat says
// Operational (boot_time_s is virtual time; a loaded host may take longer to get there).
void expect_operational(TestCanSocket& bus, const std::string& heartbeat, const BridgeRun& bridge) {
  ASSERT_TRUE(wait_for_operational(bus, dbc().message(heartbeat).id)) << heartbeat << " never said Operational\n"
                                                                      << bridge.output();
}

// The on-board computer's command loop: OBC_ThrusterCmd at 10 Hz from its own thread until
// stopped, so the test can wait for facts (a status, a settled speed) while commands flow,
// however late this process gets to read.
class CommandLoop {
 public:
  CommandLoop(double rpm, std::uint8_t first_counter) : bus_("vcan0"), thread_([this, rpm, first_counter] {
    for (std::uint8_t counter = first_counter; !stop_; ++counter) {
      bus_.send(thruster_command(rpm, true, counter));
      ++sent_;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }) {}
  ~CommandLoop() { stop(); }
  // Stops the loop; returns how many commands it sent.
  int stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    return sent_;
  }

 private:
  TestCanSocket bus_;
  std::atomic<bool> stop_{false};
  std::atomic<int> sent_{0};
  std::thread thread_;
};

// Receives MCU_ThrusterStatus frames until one satisfies pred (or the generous timeout); how
// many status frames came before it (those that did not) goes to *skipped.
std::optional<can::CanFrame> status_where(TestCanSocket& bus, const std::function<bool(const can::CanFrame&)>& pred,
                                          int* skipped = nullptr, double timeout_s = kFactTimeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  const std::uint32_t id = dbc().message("MCU_ThrusterStatus").id;
  int n = 0;
  while (std::chrono::steady_clock::now() < end) {
    const auto f = bus.receive_id(id, std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count());
    if (!f) break;
    if (pred(*f)) {
      if (skipped) *skipped = n;
      return f;
    }
    ++n;
  }
  if (skipped) *skipped = n;
  return std::nullopt;
}

// Frames with this ID in the run's can.log: what the bridge has taken in so far (it never
// sends an OBC ID itself).
std::size_t frames_logged(const BridgeRun& bridge, std::uint32_t id) {
  const auto lines = read_candump_log(bridge.run_dir() + "/can.log");
  return static_cast<std::size_t>(std::count_if(lines.begin(), lines.end(), [&](const CandumpLine& l) { return l.id == id; }));
}

TEST(BusEndToEnd, EveryPeriodicMessageAtItsDbcCycleTime) {
  BridgeRun bridge("lauv-e2e-periods", can_run());
  {
    TestCanSocket bus("vcan0");
    for (const char* hb : {"MCU_Heartbeat", "SCU_Heartbeat", "AHRS_Heartbeat", "DEPTH_Heartbeat", "LBL_Heartbeat", "GPS_Heartbeat"})
      expect_operational(bus, hb, bridge);  // every node past its boot phase
  }
  const std::string capture = bridge.dir() + "/candump.log";
  // candump from can-utils, a real peer: 10 s of traffic.
  const auto r = run_command(fmt::format("timeout 10 candump -L vcan0 > {}; true", capture));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  bridge.stop_and_summary();
  std::map<std::uint32_t, std::vector<double>> times;
  for (const CandumpLine& l : read_candump_log(capture)) times[l.id].push_back(l.t_s);
  int checked = 0;
  for (const auto& m : dbc().messages()) {
    if (!m.cycle_time_ms || m.transmitter == "OBC") continue;
    const auto& ts = times[m.id];
    ASSERT_GE(ts.size(), 5u) << m.name;
    // The period over the 10-s capture from candump's receive times, robust to a loaded
    // host's late frames and catch-up bursts: the median over i of (t[i+h] - t[i]) / h with
    // h half the frames (each pair spans half the capture; bursts at an edge touch few pairs).
    const double nominal_s = *m.cycle_time_ms / 1000.0;
    const std::size_t h = (ts.size() - 1) / 2;
    std::vector<double> spans;
    for (std::size_t i = 0; i + h < ts.size(); ++i) spans.push_back((ts[i + h] - ts[i]) / static_cast<double>(h));
    std::nth_element(spans.begin(), spans.begin() + static_cast<std::ptrdiff_t>(spans.size() / 2), spans.end());
    EXPECT_NEAR(spans[spans.size() / 2], nominal_s, 0.1 * nominal_s) << m.name;
    ++checked;
  }
  EXPECT_EQ(checked, 15);  // AHRS 4, MCU 1, SCU 1, DEPTH 1, GPS 2, six heartbeats
}

TEST(BusEndToEnd, ThrusterCommandChangesTheReportedRpmWithinOneStatusPeriod) {
  BridgeRun bridge("lauv-e2e-thruster", can_run());
  TestCanSocket bus("vcan0");
  expect_operational(bus, "MCU_Heartbeat", bridge);
  const auto& status = dbc().message("MCU_ThrusterStatus");
  bus.drain();
  auto before = bus.receive_id(status.id, kFactTimeout_s);
  ASSERT_TRUE(before);
  EXPECT_EQ(decode(*before, status.name, "ActualRpm"), 0.0);
  bus.drain();
  bus.send(thruster_command(1000, true, 0));
  // Within one status period: the first status the motor controller reports after taking the
  // command in already shows the motor spinning up (0.3 s lag). Judged by frames, not by this
  // process's wall clock: one status may already have been on its way (queued in an earlier
  // step, sent when due) when the command arrived, so the spin-up shows in the first or the
  // second status after the command. A loaded host delays both alike.
  int zero_rpm_statuses = -1;
  auto after = status_where(
      bus, [&](const can::CanFrame& f) { return decode(f, status.name, "ActualRpm") > 0.0; }, &zero_rpm_statuses);
  ASSERT_TRUE(after) << "no status with the motor spinning";
  EXPECT_LE(zero_rpm_statuses, 1) << "statuses still at 0 rpm after the command";
  // With commands at 10 Hz it settles at the set-point (the fact waited for while they flow),
  // and the watchdog stays quiet.
  CommandLoop commands(1000, 1);
  after = status_where(bus, [&](const can::CanFrame& f) { return std::abs(decode(f, status.name, "ActualRpm") - 1000.0) <= 30.0; });
  ASSERT_TRUE(after) << "never settled at 1000 rpm";
  EXPECT_EQ(decode(*after, status.name, "FaultWatchdog"), 0.0);
  const int sent = 1 + commands.stop();
  // Every command was taken in before the stop (the last may still be in the kernel's queue).
  EXPECT_TRUE(wait_until([&] { return frames_logged(bridge, 0x010) >= static_cast<std::size_t>(sent); }))
      << frames_logged(bridge, 0x010) << " of " << sent;
  const auto summary = bridge.stop_and_summary();
  EXPECT_EQ(summary["devices"]["motor_controller"]["frames_in"].get<int>(), sent);
}

TEST(BusEndToEnd, MalformedFramesFromCansendAreCountedAndIgnored) {
  BridgeRun bridge("lauv-e2e-malformed", can_run());
  {
    TestCanSocket boot("vcan0");
    expect_operational(boot, "MCU_Heartbeat", bridge);
  }
  can::CanFrame good = thruster_command(700, true, 3);
  can::CanFrame bad_crc = thruster_command(1500, true, 4);
  bad_crc.data[7] ^= 0xFF;
  auto as_cansend = [](const can::CanFrame& f, int len) {
    std::string s = fmt::format("{:03X}#", f.id);
    for (int i = 0; i < len; ++i) s += fmt::format("{:02X}", f.data[static_cast<size_t>(i)]);
    return s;
  };
  // cansend from can-utils: a good command, a bad CRC, a short frame, an unknown OBC ID.
  for (const std::string& frame : {as_cansend(good, 8), as_cansend(bad_crc, 8), as_cansend(bad_crc, 5), std::string("01F#0102")}) {
    ASSERT_EQ(run_command("cansend vcan0 " + frame).exit_code, 0);
  }
  // The fact: all four frames taken in (each is logged as it is received).
  EXPECT_TRUE(wait_until([&] { return frames_logged(bridge, 0x010) + frames_logged(bridge, 0x01F) >= 4; }));
  TestCanSocket bus("vcan0");
  bus.drain();
  const auto status = bus.receive_id(dbc().message("MCU_ThrusterStatus").id, kFactTimeout_s);
  const auto summary = bridge.stop_and_summary();
  const auto& mcu = summary["devices"]["motor_controller"];
  EXPECT_EQ(mcu["frames_in"].get<int>(), 1);
  EXPECT_EQ(mcu["bad_crc"].get<int>(), 1);
  EXPECT_EQ(mcu["wrong_length"].get<int>(), 1);
  EXPECT_EQ(summary["bus"]["unknown_from_obc"].get<int>(), 1);
  const std::string events = read_file(bridge.dir() + "/run/events.jsonl");
  EXPECT_NE(events.find("bad_crc"), std::string::npos);
  EXPECT_NE(events.find("unknown ID 0x01F"), std::string::npos);
  // The motor heads for 700 rpm, never 1500 (the watchdog has stopped it again by now).
  ASSERT_TRUE(status);
  EXPECT_LT(decode(*status, "MCU_ThrusterStatus", "ActualRpm"), 701.0);
}

TEST(BusEndToEnd, StoppingTheCommandsTripsTheThrusterWatchdog) {
  BridgeRun bridge("lauv-e2e-watchdog", can_run());
  TestCanSocket bus("vcan0");
  expect_operational(bus, "MCU_Heartbeat", bridge);
  const auto& status = dbc().message("MCU_ThrusterStatus");
  auto commands = std::make_unique<CommandLoop>(1200, 0);
  // While commands arrive at 10 Hz: spinning up, no watchdog.
  auto s = status_where(bus, [&](const can::CanFrame& f) { return decode(f, status.name, "ActualRpm") > 300.0; });
  ASSERT_TRUE(s) << "the motor never spun up";
  EXPECT_EQ(decode(*s, status.name, "FaultWatchdog"), 0.0);
  commands.reset();
  // Silence: the watchdog trips (0.5 s of virtual time without a command) ...
  s = status_where(bus, [&](const can::CanFrame& f) { return decode(f, status.name, "FaultWatchdog") == 1.0; });
  ASSERT_TRUE(s) << "the watchdog never tripped";
  const double rpm_then = decode(*s, status.name, "ActualRpm");
  // ... and the motor ramps to zero (0.3 s lag).
  EXPECT_TRUE(status_where(bus, [&](const can::CanFrame& f) { return decode(f, status.name, "ActualRpm") < 0.2 * rpm_then; }))
      << "the motor kept turning at " << rpm_then << " rpm";
  bridge.stop_and_summary();
  const std::string events = read_file(bridge.run_dir() + "/events.jsonl");
  EXPECT_NE(events.find("\"watchdog\""), std::string::npos);
}

TEST(BusEndToEnd, SurvivesTheInterfaceGoingDownAndUp) {
  BridgeRun bridge("lauv-e2e-linkdown", can_run());
  {
    TestCanSocket boot("vcan0");
    ASSERT_TRUE(boot.receive_id(dbc().message("AHRS_Euler").id, kFactTimeout_s)) << bridge.output();
  }
  ASSERT_EQ(run_command("ip link set vcan0 down").exit_code, 0);
  const std::string events_path = bridge.run_dir() + "/events.jsonl";
  EXPECT_TRUE(wait_for_text(events_path, "link_down")) << read_file(events_path);
  ASSERT_EQ(run_command("ip link set vcan0 up").exit_code, 0);
  EXPECT_TRUE(wait_for_text(events_path, "link_up")) << read_file(events_path);
  ASSERT_TRUE(bridge.running()) << bridge.output();
  TestCanSocket bus("vcan0");
  bus.drain();
  EXPECT_TRUE(bus.receive_id(dbc().message("AHRS_Euler").id, kFactTimeout_s));  // frames flow again
  const auto summary = bridge.stop_and_summary();
  EXPECT_GE(summary["bus"]["link_losses"].get<int>(), 1);
  EXPECT_GE(summary["bus"]["reopens"].get<int>(), 1);
  const std::string events = read_file(bridge.dir() + "/run/events.jsonl");
  EXPECT_NE(events.find("link_down"), std::string::npos);
  EXPECT_NE(events.find("link_up"), std::string::npos);
}

// The system clock set forward and back (date -s, an NTP step) while commands flow: the loop
// runs on CLOCK_MONOTONIC, so every later command still moves the motor; only the logs' wall
// stamps follow the step, which is counted. The kernel stamps frames with CLOCK_REALTIME: a
// command in the instant after the step must not land an hour away on the timeline. Sets the
// clock, so only inside User-Mode Linux (its own clock), never on a host.
TEST(BusEndToEnd, TheThrusterFollowsItsCommandsAcrossStepsOfTheSystemClock) {
  if (std::getenv("LAUV_IN_UML") == nullptr) GTEST_SKIP() << "sets CLOCK_REALTIME: inside User-Mode Linux only";
  BridgeRun bridge("lauv-e2e-clock-step", can_run());
  TestCanSocket bus("vcan0");
  expect_operational(bus, "MCU_Heartbeat", bridge);
  const auto& status = dbc().message("MCU_ThrusterStatus");
  std::uint8_t counter = 0;
  auto settles_at = [&](double rpm) {
    CommandLoop commands(rpm, counter);
    const auto settled = status_where(bus, [&](const can::CanFrame& f) { return std::abs(decode(f, status.name, "ActualRpm") - rpm) <= 30.0; });
    counter = static_cast<std::uint8_t>(counter + commands.stop());
    return settled.has_value();
  };
  ASSERT_TRUE(settles_at(1000.0));
  int steps = 0;
  for (const auto& [jump_s, rpm] : {std::pair{3600.0, 400.0}, std::pair{-3600.0, 700.0}}) {
    timespec now{};
    clock_gettime(CLOCK_REALTIME, &now);
    now.tv_sec += static_cast<time_t>(jump_s);
    ASSERT_EQ(clock_settime(CLOCK_REALTIME, &now), 0) << std::strerror(errno);
    ++steps;
    // A burst right after the step: some commands arrive before the bridge has seen it.
    for (int i = 0; i < 20; ++i) {
      bus.send(thruster_command(rpm, true, counter++));
      sleep_s(0.0005);
    }
    EXPECT_TRUE(settles_at(rpm)) << "the motor did not follow " << rpm << " rpm after a clock step of " << jump_s << " s";
  }
  const auto summary = bridge.stop_and_summary();
  EXPECT_EQ(summary["clock_steps"], steps);
  const std::string events = read_file(bridge.run_dir() + "/events.jsonl");
  std::size_t logged = 0;
  for (auto at = events.find(R"("event":"clock_step")"); at != std::string::npos; at = events.find(R"("event":"clock_step")", at + 1)) ++logged;
  EXPECT_EQ(logged, static_cast<std::size_t>(steps));
  EXPECT_EQ(summary["devices"]["motor_controller"]["lost_commands"].get<int>(), 0);
}

TEST(BusEndToEnd, NoCommandLostWhileCangenFloodsTheBus) {
  BridgeRun bridge("lauv-e2e-flood", can_run());
  TestCanSocket bus("vcan0");
  expect_operational(bus, "MCU_Heartbeat", bridge);
  // cangen with no gap: tens of thousands of unrelated frames per second.
  ChildProcess flood({"cangen", "vcan0", "-g", "0", "-I", "5A5", "-L", "8", "-D", "i"}, bridge.dir() + "/cangen.out");
  ASSERT_TRUE(bus.receive_id(0x5A5, kFactTimeout_s)) << "cangen never flooded";  // the flood is on
  for (int i = 0; i < 100; ++i) {
    bus.send(thruster_command(900, true, static_cast<std::uint8_t>(i % 16)));
    sleep_s(0.02);  // the driver's command rate (50 Hz)
  }
  // Every command taken in (logged on receipt) while the flood still runs.
  EXPECT_TRUE(wait_until([&] { return frames_logged(bridge, 0x010) >= 100; })) << frames_logged(bridge, 0x010);
  flood.stop(SIGINT);
  const auto summary = bridge.stop_and_summary();
  EXPECT_EQ(summary["devices"]["motor_controller"]["frames_in"].get<int>(), 100);
  EXPECT_EQ(summary["devices"]["motor_controller"]["lost_commands"].get<int>(), 0);
}

TEST(BusEndToEnd, OneRunMixesCanAndSerialDevices) {
  // The GPS on its serial line (NMEA on a pty), everything else on the CAN bus.
  const std::string tty = ::testing::TempDir() + "/lauv-e2e-mixed-tty";
  BridgeRun bridge("lauv-e2e-mixed", can_run({"--set", "devices_on=both", "--set", "can.devices.gps.enabled=false", "--set",
                          "serial.tty_dir=" + tty, "--set", "serial.devices.broom.enabled=false", "--set",
                          "serial.devices.scrtv4.enabled=false", "--set", "serial.devices.keller.enabled=false", "--set",
                          "serial.devices.ahrs.enabled=false", "--set", "serial.devices.umodem.enabled=false"}));
  TestCanSocket bus("vcan0");
  expect_operational(bus, "AHRS_Heartbeat", bridge);
  bus.drain();
  EXPECT_TRUE(bus.receive_id(dbc().message("AHRS_Euler").id, kFactTimeout_s));
  // Not on CAN any more: no GPS heartbeat among 1.5 s of the other nodes' (1 s period).
  EXPECT_FALSE(bus.receive_id(dbc().message("GPS_Heartbeat").id, 1.5));
  // The epochs come every second (the first fix after 3 s); give a loaded host time.
  const auto nmea = run_command("timeout 10 sh -c 'grep -m1 -a GPZDA " + tty + "/gps'; true");
  EXPECT_NE(nmea.out.find("$GPZDA,"), std::string::npos) << nmea.out << nmea.err;
  const auto summary = bridge.stop_and_summary();
  EXPECT_TRUE(summary["serial"].contains("gps"));
  EXPECT_FALSE(summary["devices"].contains("gps"));
  EXPECT_TRUE(summary["devices"].contains("ahrs"));
}

}  // namespace
}  // namespace lauv::test
