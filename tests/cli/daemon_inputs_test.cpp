// `lauv-hil run` and `lauv-hil ctl` as a user drives them (serial twins on ptys: no CAN
// needed): SIGHUP is a clean stop, a SIGKILLed daemon's socket is replaced at the next
// start, scenario and live faults stay within what the physics can take, and YAML aliases in
// an add-fault file never reach the client's converter.
#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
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

std::string fresh_dir() { return lauv::test::fresh_test_dir("lauv-daemon-" + lauv::test::current_test_name()); }

std::vector<std::string> daemon_argv(const std::string& dir, const std::string& run_name) {
  return {binary_path("lauv-hil"), "run", "--config", source_path("config/lauv.yaml"), "--set", "devices_on=serial",
          "--set", "serial.tty_dir=" + dir + "/tty", "--log-dir", dir + "/" + run_name, "--quiet", "--control",
          dir + "/control.sock"};
}

std::string ctl(const std::string& dir, const std::string& words) {
  return fmt::format("{} ctl --socket {}/control.sock {}", binary_path("lauv-hil"), dir, words);
}

// Waits (generously) until the daemon answers `status`.
// The daemon is up and stepping: its control socket answers and its virtual time has moved
// (a physics step runs when its end is due, 10 ms after the start).
bool answers(const std::string& dir, ChildProcess& daemon) {
  for (int attempt = 0; attempt < 300 && daemon.running(); ++attempt) {
    const CommandResult status = run_command(ctl(dir, "--json status"));
    if (status.exit_code == 0) {
      nlohmann::json j = nlohmann::json::parse(status.out, nullptr, false);
      if (j.is_object() && j.contains("result")) j = j["result"];
      if (j.is_object() && j.contains("t_sim_s") && j["t_sim_s"].is_number() && j["t_sim_s"].get<double>() > 0.0) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

TEST(DaemonSignals, SighupIsACleanStopWithTheSummary) {
  const std::string dir = fresh_dir();
  ChildProcess daemon(daemon_argv(dir, "run"), dir + "/daemon.out");
  ASSERT_TRUE(answers(dir, daemon)) << read_file(dir + "/daemon.out");
  EXPECT_EQ(daemon.stop(SIGHUP), 0) << read_file(dir + "/daemon.out");
  ASSERT_TRUE(fs::exists(dir + "/run/summary.json")) << read_file(dir + "/daemon.out");
  const auto summary = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  EXPECT_GT(summary["steps"].get<long long>(), 0);
  EXPECT_NE(read_file(dir + "/run/events.jsonl").find("signal 1"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir + "/control.sock"));  // removed at a clean stop
}

TEST(DaemonSignals, ASocketLeftBySigkillIsReplacedAtTheNextStart) {
  const std::string dir = fresh_dir();
  {
    ChildProcess first(daemon_argv(dir, "first"), dir + "/first.out");
    ASSERT_TRUE(answers(dir, first)) << read_file(dir + "/first.out");
    EXPECT_EQ(first.stop(SIGKILL), -1);
  }
  ASSERT_TRUE(fs::is_socket(dir + "/control.sock"));  // the stale one
  ChildProcess second(daemon_argv(dir, "second"), dir + "/second.out");
  ASSERT_TRUE(answers(dir, second)) << read_file(dir + "/second.out");
  const auto status = run_command(ctl(dir, "--json status"));
  EXPECT_EQ(status.exit_code, 0) << status.err;
  EXPECT_EQ(second.stop(SIGTERM), 0) << read_file(dir + "/second.out");
  EXPECT_TRUE(fs::exists(dir + "/second/summary.json"));
}

using lauv::test::write_file;

TEST(DaemonInputs, ScenarioCurrentAndLeakBeyondThePhysicsAreRefusedAtTheirLine) {
  const std::string dir = fresh_dir();
  struct Case {
    const char* fault;
    const char* key;
    const char* message;
  };
  const Case cases[] = {
      {"{kind: current, params: {current_ned_m_s: [1e6, 0, 0]}}", "params.current_ned_m_s",
       "a current of 1000000 m/s is above 5 m/s"},
      {"{kind: current, params: {current_ned_m_s: [4, 4, 0]}}", "params.current_ned_m_s", "is above 5 m/s"},
      {"{kind: leak, params: {rate_N_s: 1e6, max_N: 50, position_m: [0, 0, 0]}}", "params.rate_N_s",
       "1000000 N/s is out of range [0, 100]"},
      {"{kind: leak, params: {rate_N_s: 1, max_N: 1e9, position_m: [0, 0, 0]}}", "params.max_N",
       "1000000000 N is out of range [0, 500]"},
      {"{kind: leak, params: {rate_N_s: 1, max_N: 50, position_m: [30, 0, 0]}}", "params.position_m",
       "30 m is out of range [-2, 2]"},
  };
  for (const auto& c : cases) {
    write_file(dir + "/s.yaml", fmt::format("name: limits\nfaults:\n  - {}\n", c.fault));
    const auto r = run_command(fmt::format("{} run --fast --duration 1 --config {} --set devices_on=serial --set "
                                           "serial.tty_dir={}/tty --log-dir {}/run --control none --scenario {}/s.yaml",
                                           binary_path("lauv-hil"), source_path("config/lauv.yaml"), dir, dir, dir));
    EXPECT_EQ(r.exit_code, 2) << c.fault << "\n" << r.err;
    EXPECT_NE(r.err.find(fmt::format("{}/s.yaml:3: '{}': ", dir, c.key)), std::string::npos) << c.fault << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.fault << "\n" << r.err;
  }
  // The most the physics is allowed, together, for 20 s: no divergence.
  write_file(dir + "/max.yaml",
        "faults:\n"
        "  - {kind: current, params: {current_ned_m_s: [3, 4, 0]}}\n"
        "  - {kind: leak, params: {rate_N_s: 100, max_N: 500, position_m: [2, 2, 2]}}\n");
  const auto r = run_command(fmt::format("{} run --fast --duration 20 --quiet --config {} --set devices_on=serial --set "
                                         "serial.tty_dir={}/tty --log-dir {}/max --control none --scenario {}/max.yaml",
                                         binary_path("lauv-hil"), source_path("config/lauv.yaml"), dir, dir, dir));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(DaemonInputs, LiveFaultsAndSetGoThroughTheSameLimits) {
  const std::string dir = fresh_dir();
  ChildProcess daemon(daemon_argv(dir, "run"), dir + "/daemon.out");
  ASSERT_TRUE(answers(dir, daemon)) << read_file(dir + "/daemon.out");
  write_file(dir + "/leak.yaml", "kind: leak\nparams:\n  rate_N_s: 1e6\n  max_N: 50\n  position_m: [0, 0, 0]\n");
  auto r = run_command(ctl(dir, "add-fault --file " + dir + "/leak.yaml"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("'params.rate_N_s': fault 'leak': 1000000 N/s is out of range [0, 100]"), std::string::npos) << r.err;
  r = run_command(ctl(dir, "add-fault --json '{\"kind\": \"current\", \"params\": {\"current_ned_m_s\": [1e6, 0, 0]}}'"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("is above 5 m/s"), std::string::npos) << r.err;
  r = run_command(ctl(dir, "set environment.current_ned_m_s '[1e6, 0, 0]'"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("a current above 5 m/s"), std::string::npos) << r.err;
  r = run_command(ctl(dir, "set environment.current_ned_m_s '[1e308, 1e308, 0]'"));  // the norm overflows to inf
  EXPECT_EQ(r.exit_code, 1) << r.err;
  r = run_command(ctl(dir, "set environment.current_ned_m_s '[0.5, 0, 0]'"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(run_command(ctl(dir, "status")).exit_code, 0);
  EXPECT_EQ(daemon.stop(SIGTERM), 0) << read_file(dir + "/daemon.out");
}

TEST(DaemonInputs, AliasesInAnAddFaultFileAreRefusedBeforeSending) {
  const std::string dir = fresh_dir();
  std::string bomb = "kind: drop\ntarget: {link: can}\nparams: {probability: 0.5}\nnote:\n";
  bomb += "  a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  for (char c = 'b'; c <= 'z'; ++c)
    bomb += fmt::format("  {0}: &{0} [*{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}, *{1}]\n", c, char(c - 1));
  write_file(dir + "/bomb.yaml", bomb);
  write_file(dir + "/self.yaml", "kind: drop\ntarget: &t {link: can, again: *t}\n");
  // No daemon: the client refuses before it connects (a connection attempt would be exit 3).
  auto r = run_command(ctl(dir, "add-fault --file " + dir + "/bomb.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(dir + "/bomb.yaml: line 6: a YAML alias (*name) is not accepted"), std::string::npos) << r.err;
  r = run_command(ctl(dir, "add-fault --file " + dir + "/self.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(dir + "/self.yaml: line 2: a YAML alias (*name) is not accepted"), std::string::npos) << r.err;
  r = run_command(ctl(dir, "add-fault --file " + dir));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(dir + ": is a folder, not a YAML file"), std::string::npos) << r.err;
  r = run_command(ctl(dir, "add-fault --file /dev/zero"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err, "lauv-hil ctl: /dev/zero: larger than 16 MiB: not a file lauv-hil reads\n");
}

}  // namespace
}  // namespace lauv::test
