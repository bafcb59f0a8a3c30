// End-to-end on a real SocketCAN bus (vcan, through tools/with-vcan): `lauv-hil run` as a
// separate process; the test and can-utils play the on-board computer.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "child_process.h"
#include "dbc.h"
#include "e2e.h"
#include "run_command.h"
#include "test_can_socket.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

const can::Database& dbc() {
  static const can::Database db = can::Database::load_file(source_path("can-defs/lauv.dbc"));
  return db;
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

std::string fresh_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/lauv-e2e-" + name;
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  return dir;
}

// lauv-hil run in the background, stopped with SIGTERM at the end of the test.
struct Bridge {
  std::string dir;
  ChildProcess process;
  explicit Bridge(const std::string& name, std::vector<std::string> extra = {})
      : dir(fresh_dir(name)), process(args(dir, std::move(extra)), dir + "/bridge.out") {}
  static std::vector<std::string> args(const std::string& dir, std::vector<std::string> extra) {
    std::vector<std::string> a{binary_path("lauv-hil"), "run", "--config", source_path("config/lauv.yaml"),
                               "--can",  "vcan0",         "--log-dir", dir + "/run", "--quiet"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  nlohmann::json stop_and_summary() {
    EXPECT_EQ(process.stop(SIGTERM), 0) << read_file(dir + "/bridge.out");
    return nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  }
};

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

// Parses a candump -l log into (time, id) pairs.
std::vector<std::pair<double, std::uint32_t>> read_candump(const std::string& path) {
  std::vector<std::pair<double, std::uint32_t>> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    double t = 0;
    char iface[32];
    char frame[64];
    if (std::sscanf(line.c_str(), "(%lf) %31s %63s", &t, iface, frame) != 3) continue;
    out.emplace_back(t, static_cast<std::uint32_t>(std::stoul(std::string(frame).substr(0, std::string(frame).find('#')), nullptr, 16)));
  }
  return out;
}

TEST(BusEndToEnd, EveryPeriodicMessageAtItsDbcCycleTime) {
  Bridge bridge("periods");
  sleep_s(2.0);  // boot phase over
  const std::string capture = bridge.dir + "/candump.log";
  // candump from can-utils, a real peer: 10 s of traffic.
  const auto r = run_command(fmt::format("timeout 10 candump -L vcan0 > {}; true", capture));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  bridge.stop_and_summary();
  std::map<std::uint32_t, std::vector<double>> times;
  for (const auto& [t, id] : read_candump(capture)) times[id].push_back(t);
  int checked = 0;
  for (const auto& m : dbc().messages()) {
    if (!m.cycle_time_ms || m.transmitter == "OBC") continue;
    const auto& ts = times[m.id];
    ASSERT_GE(ts.size(), 5u) << m.name;
    const double mean_period_s = (ts.back() - ts.front()) / static_cast<double>(ts.size() - 1);
    EXPECT_NEAR(mean_period_s, *m.cycle_time_ms / 1000.0, 0.1 * *m.cycle_time_ms / 1000.0) << m.name;
    ++checked;
  }
  EXPECT_EQ(checked, 15);  // AHRS 4, MCU 1, SCU 1, DEPTH 1, GPS 2, six heartbeats
}

TEST(BusEndToEnd, ThrusterCommandChangesTheReportedRpmWithinOneStatusPeriod) {
  Bridge bridge("thruster");
  TestCanSocket bus("vcan0");
  sleep_s(1.5);
  const auto& status = dbc().message("MCU_ThrusterStatus");
  bus.drain();
  auto before = bus.receive_id(status.id, 0.5);
  ASSERT_TRUE(before);
  EXPECT_EQ(decode(*before, status.name, "ActualRpm"), 0.0);
  bus.drain();
  bus.send(thruster_command(1000, true, 0));
  const auto sent = std::chrono::steady_clock::now();
  // The first status after the command already shows the motor spinning up (0.3 s lag).
  auto after = bus.receive_id(status.id, 0.2);
  ASSERT_TRUE(after);
  EXPECT_LE(std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count(), 0.1 + 0.02);
  EXPECT_GT(decode(*after, status.name, "ActualRpm"), 0.0);
  // With commands at 10 Hz it settles at the set-point.
  for (std::uint8_t i = 1; i < 20; ++i) {
    bus.send(thruster_command(1000, true, i));
    sleep_s(0.1);
  }
  bus.drain();
  after = bus.receive_id(status.id, 0.2);
  ASSERT_TRUE(after);
  EXPECT_NEAR(decode(*after, status.name, "ActualRpm"), 1000.0, 30.0);
  EXPECT_EQ(decode(*after, status.name, "FaultWatchdog"), 0.0);
  const auto summary = bridge.stop_and_summary();
  EXPECT_EQ(summary["devices"]["motor_controller"]["frames_in"].get<int>(), 20);
}

TEST(BusEndToEnd, MalformedFramesFromCansendAreCountedAndIgnored) {
  Bridge bridge("malformed");
  sleep_s(1.5);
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
    sleep_s(0.05);
  }
  sleep_s(0.2);
  TestCanSocket bus("vcan0");
  bus.drain();
  const auto status = bus.receive_id(dbc().message("MCU_ThrusterStatus").id, 0.5);
  const auto summary = bridge.stop_and_summary();
  const auto& mcu = summary["devices"]["motor_controller"];
  EXPECT_EQ(mcu["frames_in"].get<int>(), 1);
  EXPECT_EQ(mcu["bad_crc"].get<int>(), 1);
  EXPECT_EQ(mcu["wrong_length"].get<int>(), 1);
  EXPECT_EQ(summary["bus"]["unknown_from_obc"].get<int>(), 1);
  const std::string events = read_file(bridge.dir + "/run/events.jsonl");
  EXPECT_NE(events.find("bad_crc"), std::string::npos);
  EXPECT_NE(events.find("unknown ID 0x01F"), std::string::npos);
  // The motor heads for 700 rpm, never 1500 (the watchdog has stopped it again by now).
  ASSERT_TRUE(status);
  EXPECT_LT(decode(*status, "MCU_ThrusterStatus", "ActualRpm"), 701.0);
}

TEST(BusEndToEnd, StoppingTheCommandsTripsTheThrusterWatchdog) {
  Bridge bridge("watchdog");
  TestCanSocket bus("vcan0");
  sleep_s(1.5);
  for (std::uint8_t i = 0; i < 10; ++i) {
    bus.send(thruster_command(1200, true, i));
    sleep_s(0.1);
  }
  const auto& status = dbc().message("MCU_ThrusterStatus");
  bus.drain();
  auto s = bus.receive_id(status.id, 0.2);
  ASSERT_TRUE(s);
  EXPECT_EQ(decode(*s, status.name, "FaultWatchdog"), 0.0);
  sleep_s(0.8);  // silence > 0.5 s
  bus.drain();
  s = bus.receive_id(status.id, 0.2);
  ASSERT_TRUE(s);
  EXPECT_EQ(decode(*s, status.name, "FaultWatchdog"), 1.0);
  const double rpm_then = decode(*s, status.name, "ActualRpm");
  sleep_s(1.0);
  bus.drain();
  s = bus.receive_id(status.id, 0.2);
  ASSERT_TRUE(s);
  EXPECT_LT(decode(*s, status.name, "ActualRpm"), 0.2 * rpm_then);  // ramping to zero (0.3 s lag)
  bridge.stop_and_summary();
  EXPECT_NE(read_file(bridge.dir + "/run/events.jsonl").find("\"watchdog\""), std::string::npos);
}

TEST(BusEndToEnd, SurvivesTheInterfaceGoingDownAndUp) {
  Bridge bridge("linkdown");
  sleep_s(1.5);
  ASSERT_EQ(run_command("ip link set vcan0 down").exit_code, 0);
  sleep_s(1.0);
  ASSERT_EQ(run_command("ip link set vcan0 up").exit_code, 0);
  sleep_s(1.5);
  ASSERT_TRUE(bridge.process.running()) << read_file(bridge.dir + "/bridge.out");
  TestCanSocket bus("vcan0");
  bus.drain();
  EXPECT_TRUE(bus.receive_id(dbc().message("AHRS_Euler").id, 0.5));  // frames flow again
  const auto summary = bridge.stop_and_summary();
  EXPECT_GE(summary["bus"]["link_losses"].get<int>(), 1);
  EXPECT_GE(summary["bus"]["reopens"].get<int>(), 1);
  const std::string events = read_file(bridge.dir + "/run/events.jsonl");
  EXPECT_NE(events.find("link_down"), std::string::npos);
  EXPECT_NE(events.find("link_up"), std::string::npos);
}

TEST(BusEndToEnd, NoCommandLostWhileCangenFloodsTheBus) {
  Bridge bridge("flood");
  TestCanSocket bus("vcan0");
  sleep_s(1.5);
  // cangen with no gap: tens of thousands of unrelated frames per second.
  ChildProcess flood({"cangen", "vcan0", "-g", "0", "-I", "5A5", "-L", "8", "-D", "i"}, bridge.dir + "/cangen.out");
  sleep_s(0.3);
  for (int i = 0; i < 100; ++i) {
    bus.send(thruster_command(900, true, static_cast<std::uint8_t>(i % 16)));
    sleep_s(0.02);
  }
  sleep_s(0.2);
  flood.stop(SIGINT);
  const auto summary = bridge.stop_and_summary();
  EXPECT_EQ(summary["devices"]["motor_controller"]["frames_in"].get<int>(), 100);
  EXPECT_EQ(summary["devices"]["motor_controller"]["lost_commands"].get<int>(), 0);
}

TEST(BusEndToEnd, OneRunMixesCanAndSerialDevices) {
  // The GPS on its serial line (NMEA on a pty), everything else on the CAN bus.
  const std::string tty = ::testing::TempDir() + "/lauv-e2e-mixed-tty";
  Bridge bridge("mixed", {"--set", "devices_on=both", "--set", "can.devices.gps.enabled=false", "--set",
                          "serial.tty_dir=" + tty, "--set", "serial.devices.broom.enabled=false", "--set",
                          "serial.devices.scrtv4.enabled=false", "--set", "serial.devices.keller.enabled=false", "--set",
                          "serial.devices.ahrs.enabled=false", "--set", "serial.devices.umodem.enabled=false"});
  sleep_s(2.5);
  TestCanSocket bus("vcan0");
  bus.drain();
  EXPECT_TRUE(bus.receive_id(dbc().message("AHRS_Euler").id, 0.5));
  EXPECT_FALSE(bus.receive_id(dbc().message("GPS_Heartbeat").id, 1.5));  // not on CAN any more
  const auto nmea = run_command("timeout 2 cat " + tty + "/gps; true");
  EXPECT_NE(nmea.out.find("$GPZDA,"), std::string::npos) << nmea.out << nmea.err;
  const auto summary = bridge.stop_and_summary();
  EXPECT_TRUE(summary["serial"].contains("gps"));
  EXPECT_FALSE(summary["devices"].contains("gps"));
  EXPECT_TRUE(summary["devices"].contains("ahrs"));
}

}  // namespace
}  // namespace lauv::test
