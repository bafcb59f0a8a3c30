// `lauv-hil run --world FILE` as a user runs it (serial twins on ptys: no CAN needed): several
// vehicles in one world, each with its own run folder; far apart they log exactly what each
// logs alone, a fault aimed at one leaves the other untouched, head on they touch, their
// modems range each other, and `ctl --vehicle` talks to one of them.
#include <gtest/gtest.h>

#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_facts.h"
#include "child_process.h"
#include "pty_driver.h"
#include "run_command.h"
#include "test_paths.h"
#include "test_files.h"

namespace lauv::test {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) { return lauv::test::fresh_test_dir("lauv-world-" + name); }

using lauv::test::write_file;

// A vehicle's own keys, the same in a world entry and in a config file of its own.
std::string vehicle_keys(const std::string& dir, const std::string& name, int seed, const std::string& position,
                         double heading_deg, double surge_m_s, int address) {
  return fmt::format(
      "extends: {}\n"
      "simulation: {{seed: {}, initial: {{position_ned_m: {}, heading_deg: {}, surge_m_s: {}}}}}\n"
      "serial: {{tty_dir: {}/tty-{}, devices: {{umodem: {{address: {}}}}}}}\n",
      source_path("config/lauv-serial.yaml"), seed, position, heading_deg, surge_m_s, dir, name, address);
}

// The keys as a list entry: "  - name: NAME\n    key: ...".
std::string as_entry(const std::string& name, const std::string& keys) {
  std::string entry = fmt::format("  - name: {}\n", name);
  std::istringstream lines(keys);
  for (std::string line; std::getline(lines, line);) entry += "    " + line + "\n";
  return entry;
}

std::string lauv_hil() { return binary_path("lauv-hil"); }

std::vector<std::string> lines_with(const std::string& path, const std::string& needle) {
  std::vector<std::string> found;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);)
    if (line.find(needle) != std::string::npos) found.push_back(line);
  return found;
}

TEST(WorldRun, FarApartEachVehicleLogsWhatItLogsAloneAndAFaultOnOneLeavesTheOtherUntouched) {
  const std::string dir = fresh_dir("far");
  const std::string alpha = vehicle_keys(dir, "alpha", 11, "[0.0, 0.0, 5.0]", 0.0, 1.5, 1);
  const std::string bravo = vehicle_keys(dir, "bravo", 12, "[500.0, 300.0, 8.0]", 90.0, 1.2, 2);
  write_file(dir + "/world.yaml", "vehicles:\n" + as_entry("alpha", alpha) + as_entry("bravo", bravo));
  write_file(dir + "/alpha.yaml", alpha);
  write_file(dir + "/bravo.yaml", bravo);
  const std::string jam = "    kind: fin_stuck\n    params: {angle_deg: 8}\n    trigger: {at_s: 2}\n";
  write_file(dir + "/jam-alpha.yaml", "faults:\n  - name: jam\n    target: {vehicle: alpha, fin: 1}\n" + jam);
  write_file(dir + "/jam.yaml", "faults:\n  - name: jam\n    target: {fin: 1}\n" + jam);
  const std::string common = "--fast --duration 20 --quiet --control none";
  const auto run = [&](const std::string& what) {
    const CommandResult r = run_command(fmt::format("'{}' run {} {}", lauv_hil(), common, what));
    EXPECT_EQ(r.exit_code, 0) << what << "\n" << r.err;
  };
  run(fmt::format("--world {0}/world.yaml --scenario {0}/jam-alpha.yaml --log-dir {0}/world", dir));
  run(fmt::format("--config {0}/alpha.yaml --scenario {0}/jam.yaml --log-dir {0}/alpha-jammed", dir));
  run(fmt::format("--config {0}/alpha.yaml --log-dir {0}/alpha-free", dir));
  run(fmt::format("--config {0}/bravo.yaml --log-dir {0}/bravo", dir));

  const std::string alpha_truth = read_file(dir + "/world/alpha/truth.csv");
  ASSERT_GT(alpha_truth.size(), 100000u);  // 2000 steps
  EXPECT_TRUE(alpha_truth == read_file(dir + "/alpha-jammed/truth.csv")) << "alpha in the world moved otherwise than alone";
  EXPECT_FALSE(alpha_truth == read_file(dir + "/alpha-free/truth.csv")) << "the jammed fin changed nothing: the test proves nothing";
  EXPECT_TRUE(read_file(dir + "/world/bravo/truth.csv") == read_file(dir + "/bravo/truth.csv"))
      << "the fault on alpha (or the world) changed bravo's motion";
  // Every byte bravo's twins sent, at the same times (heartbeats, boot lines).
  for (const char* device : {"ahrs", "broom", "gps", "keller", "scrtv4", "umodem"}) {
    const std::string log = fmt::format("serial-{}.log", device);
    EXPECT_TRUE(read_file(dir + "/world/bravo/" + log) == read_file(dir + "/bravo/" + log)) << log;
  }
  EXPECT_TRUE(read_file(dir + "/world/bravo/faults.log") == read_file(dir + "/bravo/faults.log"));
  EXPECT_FALSE(lines_with(dir + "/world/alpha/events.jsonl", "fault").empty());
  EXPECT_TRUE(lines_with(dir + "/world/bravo/events.jsonl", "\"fault").empty());
  // world.csv: both vehicles at every step, what their truth.csv says.
  const auto world_rows = lines_with(dir + "/world/world.csv", ",bravo,");
  ASSERT_EQ(world_rows.size(), 2000u);
  EXPECT_EQ(world_rows.back().substr(0, 6), "20.000");
  const nlohmann::json summary = nlohmann::json::parse(read_file(dir + "/world/summary.json"));
  EXPECT_EQ(summary["vehicles"].size(), 2u);
  EXPECT_EQ(summary["contacts_started"], 0);
}

TEST(WorldRun, HeadOnAtTheSameDepthTheyTouchAndBothLogTheContact) {
  const std::string dir = fresh_dir("head-on");
  write_file(dir + "/world.yaml", "vehicles:\n" + as_entry("alpha", vehicle_keys(dir, "alpha", 1, "[0.0, 0.0, 5.0]", 0.0, 1.5, 1)) +
                                 as_entry("bravo", vehicle_keys(dir, "bravo", 2, "[4.0, 0.0, 5.0]", 180.0, 1.5, 2)));
  const CommandResult r =
      run_command(fmt::format("'{}' run --world {}/world.yaml --fast --duration 5 --quiet --control none --log-dir {}/run", lauv_hil(), dir, dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto world_events = lines_with(dir + "/run/world-events.jsonl", "\"contact\"");
  ASSERT_FALSE(world_events.empty());
  const nlohmann::json first = nlohmann::json::parse(world_events.front());
  EXPECT_EQ(first["a"], "alpha");
  EXPECT_EQ(first["b"], "bravo");
  // Nose to nose halfway: 4 m apart at 1.5 m/s each (slowing in the water), hulls 0.54 m ahead of the CB.
  EXPECT_NEAR(first["north_m"].get<double>(), 2.0, 0.05);
  EXPECT_GT(first["t_sim"].get<double>(), 0.9);
  EXPECT_LT(first["t_sim"].get<double>(), 1.4);
  const auto alpha_contacts = lines_with(dir + "/run/alpha/events.jsonl", "\"contact\"");
  const auto bravo_contacts = lines_with(dir + "/run/bravo/events.jsonl", "\"contact\"");
  ASSERT_FALSE(alpha_contacts.empty());
  ASSERT_FALSE(bravo_contacts.empty());
  EXPECT_EQ(nlohmann::json::parse(alpha_contacts.front())["t_sim"], first["t_sim"]);
  EXPECT_EQ(nlohmann::json::parse(bravo_contacts.front())["t_sim"], first["t_sim"]);
  EXPECT_NE(alpha_contacts.front().find("with bravo"), std::string::npos);
  // world.csv marks the step on both rows, and the knock took alpha's way off.
  const std::string at = fmt::format("{:.3f},", first["t_sim"].get<double>());
  int marked = 0;
  for (const auto& row : lines_with(dir + "/run/world.csv", at))
    if (row.rfind(at, 0) == 0 && row.substr(row.size() - 2) == ",1") ++marked;
  EXPECT_EQ(marked, 2);
  const nlohmann::json summary = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  EXPECT_GE(summary["contacts_started"].get<int>(), 1);
}

TEST(WorldRun, ConfigErrorsNameTheWorldFileAndLine) {
  const std::string dir = fresh_dir("errors");
  write_file(dir + "/twins.yaml", "vehicles:\n" + as_entry("alpha", vehicle_keys(dir, "a", 1, "[0.0, 0.0, 1.0]", 0.0, 0.0, 1)) +
                                 as_entry("alpha", vehicle_keys(dir, "b", 2, "[9.0, 0.0, 1.0]", 0.0, 0.0, 2)));
  CommandResult r = run_command(fmt::format("'{}' run --world {}/twins.yaml --fast --duration 1", lauv_hil(), dir));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("twins.yaml:6"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("two vehicles are named 'alpha'"), std::string::npos) << r.err;
  // Both on one pty folder.
  write_file(dir + "/one-folder.yaml", "vehicles:\n" + as_entry("alpha", vehicle_keys(dir, "x", 1, "[0.0, 0.0, 1.0]", 0.0, 0.0, 1)) +
                                      as_entry("bravo", vehicle_keys(dir, "x", 2, "[9.0, 0.0, 1.0]", 0.0, 0.0, 2)));
  r = run_command(fmt::format("'{}' run --world {}/one-folder.yaml --fast --duration 1", lauv_hil(), dir));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("both put their ptys in"), std::string::npos) << r.err;
  // A fault without its vehicle in a world.
  write_file(dir + "/world.yaml", "vehicles:\n" + as_entry("alpha", vehicle_keys(dir, "a", 1, "[0.0, 0.0, 1.0]", 0.0, 0.0, 1)) +
                                 as_entry("bravo", vehicle_keys(dir, "b", 2, "[9.0, 0.0, 1.0]", 0.0, 0.0, 2)));
  write_file(dir + "/jam.yaml", "faults:\n  - name: jam\n    kind: fin_stuck\n    target: {fin: 1}\n    params: {angle_deg: 8}\n");
  r = run_command(fmt::format("'{0}' run --world {1}/world.yaml --scenario {1}/jam.yaml --fast --duration 1", lauv_hil(), dir));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("jam.yaml:2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("a fault names its vehicle: one of alpha, bravo"), std::string::npos) << r.err;
  // --world and --config are one or the other.
  r = run_command(fmt::format("'{0}' run --world {1}/world.yaml --config lauv --fast --duration 1", lauv_hil(), dir));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("excludes"), std::string::npos) << r.err;
}

TEST(WorldRun, ConfigCheckReadsTheShippedWorlds) {
  for (const char* world : {"two-lauvs", "mixed-fleet"}) {
    const CommandResult r = run_command(fmt::format("'{}' config --check '{}'", lauv_hil(), source_path(std::string("config/worlds/") + world + ".yaml")));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("ok (a world of"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("  bravo: lauv-4fin, devices on can (vcan1)"), std::string::npos) << r.out;
  }
  // --world NAME finds config/worlds/NAME.yaml from anywhere (here: a fast run that fails only on the missing vcan0).
  const CommandResult r = run_command(fmt::format("cd / && '{}' run --world two-lauvs --fast --duration 1 --quiet --control none --log-dir {}/run",
                                                  lauv_hil(), fresh_dir("by-name")));
  EXPECT_TRUE(r.exit_code == 5 || r.exit_code == 0) << r.err;
  EXPECT_EQ(r.err.find("cannot open the file"), std::string::npos) << r.err;
  if (r.exit_code == 5) {
    EXPECT_NE(r.err.find("vehicle alpha: cannot open a CAN socket"), std::string::npos) << r.err;
  }
}

// Real time: ctl finds the world, each vehicle by name; and alpha's modem pings bravo's.
TEST(WorldRun, CtlTalksToOneVehicleAndTheModemsRangeEachOther) {
  const std::string dir = fresh_dir("ctl");
  write_file(dir + "/world.yaml", "vehicles:\n" + as_entry("alpha", vehicle_keys(dir, "alpha", 1, "[0.0, 0.0, 5.0]", 0.0, 0.0, 1)) +
                                 as_entry("bravo", vehicle_keys(dir, "bravo", 2, "[600.0, 0.0, 5.0]", 0.0, 0.0, 2)));
  ChildProcess daemon({lauv_hil(), "run", "--world", dir + "/world.yaml", "--quiet", "--log-dir", dir + "/run"}, dir + "/daemon.out");
  const std::string ctl = fmt::format("'{}' ctl --run-dir {}/run ", lauv_hil(), dir);
  // The fact to wait for: the control socket answers (60 s at most on a loaded machine).
  nlohmann::json world;
  ASSERT_TRUE(wait_until([&] { return (world = ctl_result(dir + "/run", "status")).is_object(); }, 60.0))
      << read_file(dir + "/daemon.out");
  ASSERT_EQ(world["vehicles"].size(), 2u);
  EXPECT_EQ(world["vehicles"][1]["vehicle"], "bravo");
  const CommandResult bravo = run_command(ctl + "--json --vehicle bravo status");
  ASSERT_EQ(bravo.exit_code, 0) << bravo.err;
  EXPECT_EQ(nlohmann::json::parse(bravo.out)["result"]["vehicle"], "bravo");
  EXPECT_NEAR(nlohmann::json::parse(bravo.out)["result"]["north_m"].get<double>(), 600.0, 0.5);
  const CommandResult which = run_command(ctl + "faults");
  EXPECT_EQ(which.exit_code, 1);
  EXPECT_NE(which.err.find("say which"), std::string::npos) << which.err;
  const CommandResult nobody = run_command(ctl + "--vehicle zulu status");
  EXPECT_EQ(nobody.exit_code, 1);
  EXPECT_NE(nobody.err.find("no vehicle 'zulu' (vehicles: alpha, bravo)"), std::string::npos) << nobody.err;
  const CommandResult added =
      run_command(ctl + "--vehicle alpha add-fault --json '{\"kind\": \"fin_stuck\", \"target\": {\"fin\": 0}, \"params\": {\"angle_deg\": 5}}'");
  EXPECT_EQ(added.exit_code, 0) << added.err;
  const CommandResult alpha_faults = run_command(ctl + "--json --vehicle alpha faults");
  const CommandResult bravo_faults = run_command(ctl + "--json --vehicle bravo faults");
  EXPECT_EQ(nlohmann::json::parse(alpha_faults.out)["result"]["faults"].size(), 1u);
  EXPECT_EQ(nlohmann::json::parse(bravo_faults.out)["result"]["faults"].size(), 0u);

  // alpha's driver pings modem 2 (bravo, 600 m away): $CAMPR's one-way time is the range;
  // bravo's host hears $CAMPA,1,2.
  const int alpha_modem = open_like_a_driver(dir + "/tty-alpha/umodem", B19200);
  const int bravo_modem = open_like_a_driver(dir + "/tty-bravo/umodem", B19200);
  ASSERT_GE(alpha_modem, 0);
  ASSERT_GE(bravo_modem, 0);
  // The fact to wait for: the modems have booted (0.5 s of virtual time); 60 s at most.
  ASSERT_TRUE(wait_until(
      [&] {
        const nlohmann::json alpha = ctl_result(dir + "/run", "--vehicle alpha status");
        return alpha.is_object() && alpha.value("t_sim_s", 0.0) > 1.0;
      },
      60.0))
      << read_file(dir + "/daemon.out");
  write_all(alpha_modem, std::string("$CCMPC,1,2\r\n"));
  const auto read_until_match = [](int fd, const std::regex& pattern, std::smatch& m, std::string& text) {
    for (int i = 0; i < 300; ++i) {  // 30 s at most
      text += joined(read_chunks_for(fd, 0.1));
      if (std::regex_search(text, m, pattern)) return true;
    }
    return false;
  };
  std::smatch m;
  std::string reply;
  ASSERT_TRUE(read_until_match(alpha_modem, std::regex(R"(\$CAMPR,2,1,([0-9.]+)\*[0-9A-F]{2}\r\n)"), m, reply)) << reply;
  EXPECT_NEAR(std::stod(m[1].str()) * 1500.0, 600.0, 0.3) << reply;
  EXPECT_NE(reply.find("$CAMPC,1,2"), std::string::npos) << reply;
  std::smatch heard_match;
  std::string heard;
  EXPECT_TRUE(read_until_match(bravo_modem, std::regex(R"(\$CAMPA,1,2\*[0-9A-F]{2}\r\n)"), heard_match, heard)) << heard;
  ::close(alpha_modem);
  ::close(bravo_modem);
  EXPECT_EQ(daemon.stop(SIGTERM), 0);
  EXPECT_TRUE(fs::exists(dir + "/run/alpha/summary.json"));
  EXPECT_TRUE(fs::exists(dir + "/run/bravo/summary.json"));
  EXPECT_FALSE(lines_with(dir + "/run/world-events.jsonl", "\"modem_ping\"").empty());
}

}  // namespace
}  // namespace lauv::test
