// Device names as a user gives them, with devices_on: both (CAN on vcan0 through
// tools/with-vcan, serial twins on ptys): a fault target that names two wired devices is
// refused at load (file:line, the candidates) and live (`ctl add-fault`, an error reply); the
// full id reaches its one device; an old short name still works where the wiring leaves one
// device; `ctl devices` lists the ids.
#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "child_process.h"
#include "run_command.h"
#include "test_paths.h"
#include "test_files.h"

namespace lauv::test {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir() { return lauv::test::fresh_test_dir("lauv-targets-" + lauv::test::current_test_name()); }

using lauv::test::write_file;

using lauv::test::read_file;

// `lauv-hil run` with both buses wired, 4 s in fast mode, seed 3.
std::string fast_run(const std::string& dir, const std::string& run_name, const std::string& extra) {
  return fmt::format(
      "{} run --fast --duration 4 --quiet --seed 3 --config {} --set devices_on=both --set serial.tty_dir={}/tty "
      "--log-dir {}/{} --control none {}",
      binary_path("lauv-hil"), source_path("config/lauv.yaml"), dir, dir, run_name, extra);
}

// faults.log lines of one fault id.
std::vector<std::string> marks_of(const std::string& faults_log, int fault_id) {
  std::vector<std::string> lines;
  std::istringstream in(faults_log);
  for (std::string line; std::getline(in, line);)
    if (line.find(fmt::format(" fault={}:", fault_id)) != std::string::npos) lines.push_back(line);
  return lines;
}

TEST(DeviceTargets, AShortNameOfTwoWiredDevicesIsRefusedAtItsLineListingThem) {
  const std::string dir = fresh_dir();
  write_file(dir + "/s.yaml",
        "name: tilt\n"
        "faults:\n"
        "  - name: roll-bias\n"
        "    kind: bias\n"
        "    target: {device: ahrs, field: roll_deg}\n"
        "    params: {value: 5}\n");
  const auto r = run_command(fast_run(dir, "run", "--scenario " + dir + "/s.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(dir + "/s.yaml:3: fault 'roll-bias': device 'ahrs' is ambiguous: it names can/ahrs, serial/ahrs in "
                             "this run; give the id"),
            std::string::npos)
      << r.err;
  // A name nothing in the run answers to: refused the same way, listing what the run has.
  write_file(dir + "/none.yaml", "faults:\n  - {name: x, kind: silence, target: {device: sonar}}\n");
  const auto none = run_command(fast_run(dir, "none", "--scenario " + dir + "/none.yaml"));
  EXPECT_EQ(none.exit_code, 2) << none.err;
  EXPECT_NE(none.err.find(dir + "/none.yaml:2: fault 'x': this run has no device 'sonar' (it has: can/mcu, can/scu, can/ahrs, "
                                "can/depth, can/lbl, can/gps, serial/broom, serial/scrtv4, serial/keller, serial/ahrs, "
                                "serial/umodem, serial/gps)"),
            std::string::npos)
      << none.err;
}

TEST(DeviceTargets, TheFullIdReachesItsOneDeviceAndAnOldNameWorksWhereItIsUnique) {
  const std::string dir = fresh_dir();
  write_file(dir + "/ids.yaml",
        "faults:\n"
        "  - {name: nmea-garbage, kind: garbage, target: {device: serial/gps}, params: {rate_hz: 10}, trigger: {at_s: 1}}\n"
        "  - {name: can-gps-drop, kind: drop, target: {device: can/gps}, params: {probability: 1}, trigger: {at_s: 1}}\n");
  const auto r = run_command(fast_run(dir, "ids", "--scenario " + dir + "/ids.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string marks = read_file(dir + "/ids/faults.log");
  const auto garbage = marks_of(marks, 1), dropped = marks_of(marks, 2);
  ASSERT_FALSE(garbage.empty()) << marks;
  ASSERT_FALSE(dropped.empty()) << marks;
  for (const auto& line : garbage) EXPECT_NE(line.find(" serial:gps #"), std::string::npos) << line;
  for (const auto& line : dropped) {
    EXPECT_EQ(line.find(" serial:"), std::string::npos) << line;
    EXPECT_NE(line.find(" dropped "), std::string::npos) << line;
  }
  // With the serial GPS switched off, `gps` (today's name) is the CAN GPS alone.
  write_file(dir + "/old.yaml",
        "faults:\n  - {name: old-name, kind: drop, target: {device: gps}, params: {probability: 1}, trigger: {at_s: 1}}\n");
  const auto old = run_command(fast_run(dir, "old", "--set serial.devices.gps.enabled=false --scenario " + dir + "/old.yaml"));
  ASSERT_EQ(old.exit_code, 0) << old.err;
  EXPECT_EQ(marks_of(read_file(dir + "/old/faults.log"), 1).size(), dropped.size()) << "the same frames as can/gps";
  const auto summary = nlohmann::json::parse(read_file(dir + "/old/summary.json"));
  EXPECT_FALSE(summary["serial"].contains("gps")) << summary.dump(2);
}

TEST(DeviceTargets, CtlAddFaultRefusesAnAmbiguousNameAndDevicesListsTheIds) {
  const std::string dir = fresh_dir();
  ChildProcess daemon({binary_path("lauv-hil"), "run", "--config", source_path("config/lauv.yaml"), "--set", "devices_on=both",
                       "--set", "serial.tty_dir=" + dir + "/tty", "--log-dir", dir + "/run", "--quiet", "--control",
                       dir + "/control.sock", "--duration", "120"},
                      dir + "/daemon.out");
  const auto ctl = [&](const std::string& words) {
    return run_command(fmt::format("{} ctl --timeout 20 --socket {}/control.sock {}", binary_path("lauv-hil"), dir, words));
  };
  bool up = false;
  for (int attempt = 0; attempt < 600 && daemon.running() && !up; ++attempt) {
    up = ctl("status").exit_code == 0;
    if (!up) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(up) << read_file(dir + "/daemon.out");
  auto r = ctl("add-fault --json '{\"name\": \"live\", \"kind\": \"dropout\", \"target\": {\"device\": \"ahrs\"}}'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("fault 'live': device 'ahrs' is ambiguous: it names can/ahrs, serial/ahrs in this run; give the id"),
            std::string::npos)
      << r.err;
  r = ctl("add-fault --json '{\"name\": \"live\", \"kind\": \"dropout\", \"target\": {\"device\": \"serial/ahrs\"}}'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = ctl("--json faults");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("device=serial/ahrs"), std::string::npos) << r.out;
  r = ctl("--json devices");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto devices = nlohmann::json::parse(r.out)["result"]["devices"];
  std::vector<std::string> ids;
  for (const auto& d : devices) {
    ids.push_back(d["id"]);
    EXPECT_TRUE(d.contains("bus") && d.contains("state") && d.contains("link")) << d.dump();
    EXPECT_EQ(d["id"].get<std::string>().rfind(d["bus"].get<std::string>() + "/", 0), 0u) << d.dump();
  }
  EXPECT_EQ(ids, (std::vector<std::string>{"can/mcu", "can/scu", "can/ahrs", "can/depth", "can/lbl", "can/gps", "serial/broom",
                                           "serial/scrtv4", "serial/keller", "serial/ahrs", "serial/umodem", "serial/gps"}));
  EXPECT_EQ(devices[0]["link"], "vcan0 up") << devices[0].dump();
  EXPECT_EQ(daemon.stop(SIGTERM), 0) << read_file(dir + "/daemon.out");
}

}  // namespace
}  // namespace lauv::test
