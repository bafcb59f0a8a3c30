// The command line as a user types it: every numeric option is finite and in range (exit 2
// with the option named), every CLI11 error class is exit status 2, and a simulation that
// blows up is "diverged" (exit 4, step and state) rather than an abort inside ODE.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "run_command.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

std::string lauv_hil() { return binary_path("lauv-hil") + " "; }
std::string config() { return " --config " + source_path("config/lauv.yaml") + " "; }

std::string run_dir() {
  const std::string dir = (std::filesystem::path(::testing::TempDir()) /
                           ("lauv-cli-inputs-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name())))
                              .lexically_normal()
                              .string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// `run` on ptys (no CAN needed), no control socket.
std::string run_args(const std::string& dir) {
  return fmt::format("run{}--set devices_on=serial --set serial.tty_dir={}/tty --log-dir {}/run --control none --quiet ",
                     config(), dir, dir);
}

void expect_refused(const std::string& args, const std::string& option) {
  const auto r = run_command(lauv_hil() + args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(option), std::string::npos) << args << "\n" << r.err;
  EXPECT_EQ(r.err.find("ODE"), std::string::npos) << args << "\n" << r.err;
}

TEST(CommandLineInputs, SimRefusesNonFiniteAndHugeNumbers) {
  const std::string sim = "sim" + config() + "--duration 1 ";
  for (const char* bad : {"nan", "inf", "-inf", "1e30"}) {
    for (const char* option : {"--delta-s", "--delta-r", "--thrust", "--rpm", "--depth", "--duration"})
      expect_refused(fmt::format("{}{} {}", sim, option, bad), option);
    expect_refused(fmt::format("{}--delta-s-after 0.5:{}", sim, bad), "--delta-s-after");
    expect_refused(fmt::format("{}--delta-r-after {}:0.1", sim, bad), "--delta-r-after");
  }
  expect_refused(sim + "--duration 0", "--duration");
  expect_refused(sim + "--thrust banana", "--thrust");
  // The ends of the ranges together: a minute of it is still a state, not a divergence.
  const auto r = run_command(lauv_hil() + "sim" + config() + "--duration 60 --thrust 500 --delta-s 1.5 --delta-r -1.5 --depth 10 --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(CommandLineInputs, TrimRefusesNonFiniteNumbers) {
  const std::string trim = "trim" + config();
  for (const char* bad : {"nan", "inf", "1e30"}) {
    expect_refused(fmt::format("{}--delta-s {}", trim, bad), "--delta-s");
    expect_refused(fmt::format("{}--theta-deg {}", trim, bad), "--theta-deg");
    expect_refused(fmt::format("{}--delta-s 0.01 --u {}", trim, bad), "--u");
    expect_refused(fmt::format("{}--delta-s 0.01 --zg {}", trim, bad), "--zg");
    expect_refused(fmt::format("{}--fit-thrust 900:{},1150:1.3", trim, bad), "--fit-thrust");
  }
}

TEST(CommandLineInputs, RunRefusesABadDurationOrSeed) {
  const std::string dir = run_dir();
  for (const char* bad : {"nan", "inf", "0", "-1", "1e30"}) expect_refused(run_args(dir) + "--fast --duration " + bad, "--duration");
  for (const char* bad : {"-1", "1.5", "1e3", "18446744073709551616", "nan"})
    expect_refused(run_args(dir) + "--fast --duration 1 --seed " + bad, "--seed");
  for (const char* bad : {"nan", "inf", "1e30", "-1", "1024"}) expect_refused(run_args(dir) + "--fast --duration 1 --cpu " + bad, "--cpu");
  for (const char* bad : {"nan", "inf", "1e30", "0"})
    expect_refused(run_args(dir) + "--fast --duration 1 --rt --rt-priority " + bad, "--rt-priority");
  const auto r = run_command(lauv_hil() + run_args(dir) + "--fast --duration 0.2 --seed 18446744073709551615");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// --pcap FILE: a folder or an empty path is a command-line error (2); a file that cannot be
// created is a runtime error (1) naming it, before anything runs. (The capture's contents:
// tests/e2e/pcap_readers.sh on vcan.)
TEST(CommandLineInputs, RunPcapIsAFileThatCanBeWritten) {
  const std::string dir = run_dir();
  expect_refused(run_args(dir) + "--fast --duration 0.2 --pcap " + dir, "--pcap: '" + dir + "' is a folder, not a file");
  expect_refused(run_args(dir) + "--fast --duration 0.2 --pcap " + dir + "/sub/", "is a folder, not a file");
  expect_refused(run_args(dir) + "--fast --duration 0.2 --pcap ''", "--pcap: an empty path");
  const auto missing = run_command(lauv_hil() + run_args(dir) + "--fast --duration 0.2 --pcap " + dir + "/no-such-folder/x.pcapng");
  EXPECT_EQ(missing.exit_code, 1) << missing.err;
  EXPECT_NE(missing.err.find("cannot write " + dir + "/no-such-folder/x.pcapng: No such file or directory"), std::string::npos)
      << missing.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/run/summary.json"));  // refused before the run
  // Without CAN twins the capture is a valid pcapng with no interface and no packet.
  const auto ok = run_command(lauv_hil() + run_args(dir) + "--fast --duration 0.2 --pcap " + dir + "/x.pcapng");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const auto jitter = run_command(lauv_hil() + "jitter " + dir + "/x.pcapng --json");
  ASSERT_EQ(jitter.exit_code, 0) << jitter.err;
  EXPECT_NE(jitter.out.find("\"format\": \"pcapng\""), std::string::npos) << jitter.out;
  EXPECT_NE(jitter.out.find("\"frames\": 0"), std::string::npos) << jitter.out;
}

TEST(CommandLineInputs, ConfigOverridesAreCheckedLikeTheFile) {
  const std::string sim = "sim" + config() + "--duration 1 ";
  for (const char* set : {"vehicle.rigid_body.mass_kg=nan", "vehicle.rigid_body.mass_kg=inf", "vehicle.rigid_body.mass_kg=1e30",
                          "simulation.step_s=.nan", "simulation.seed=-1", "environment.current_ned_m_s=1"})
    expect_refused(sim + "--set " + set, std::string(set).substr(0, std::string(set).find('=')));
  // Without '=' it is a usage error, not a runtime one.
  expect_refused(sim + "--set vehicle.rigid_body.mass_kg", "expected KEY=VALUE");
}

// Each of CLI11's error classes is "bad arguments" for a script.
TEST(ExitStatus, EveryCommandLineErrorIsTwo) {
  const std::vector<std::string> cases = {
      "",                                                    // no subcommand (CLI11: 106)
      "sim --no-such-flag",                                  // unknown flag (109)
      "sim --thrust",                                        // missing value (114)
      "trim --u 9",                                          // out of range (105)
      "sim --thrust abc",                                    // not a number (104)
      "sim --thrust 1 --rpm 100",                            // exclusive flags (108)
      "trim --delta-s 0.1 --theta-deg 1",                    // exclusive flags
      "run --rt-priority 5",                                 // needs --rt
      "config",                                              // neither --check nor --describe
      "jitter",                                              // required positional
      "jitter x.log --bitrate -1",                           // conversion
      "nope",                                                // unknown subcommand
      "ctl --no-such-flag status",                           // ctl's own parser
  };
  for (const auto& args : cases) {
    const auto r = run_command(lauv_hil() + args);
    EXPECT_EQ(r.exit_code, 2) << "'" << args << "'\n" << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
  }
  for (const char* ok : {"--help", "--version", "sim --help", "ctl --help"}) {
    const auto r = run_command(lauv_hil() + ok);
    EXPECT_EQ(r.exit_code, 0) << ok << "\n" << r.err;
  }
  const auto help = run_command(lauv_hil() + "--help");
  EXPECT_NE(help.out.find("Exit status: 0 ok, 1 runtime error, 2 bad config or arguments, 3 no equilibrium, 4 diverged, 5 "),
            std::string::npos)
      << help.out;
}

// Within every range a config can still describe a vehicle the explicit step cannot carry:
// a surge damping of -1e6 N s/m on 19 kg at 10 ms multiplies u by ~-500 each step.
TEST(ExitStatus, ADivergingSimulationIsFourWithTheStepAndTheState) {
  const auto r = run_command(lauv_hil() + "sim" + config() +
                             "--set vehicle.linear_damping.X_u=-1e6 --duration 10 --depth 10 --thrust 10");
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("error: the state diverged at step "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("a runaway motion (beyond 1000 m/s or 1000 rad/s); state: position ["), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("u v w ["), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("ODE"), std::string::npos) << r.err;

  // The daemon: the run stops, logs and summary written, status 4.
  const std::string dir = run_dir();
  const auto d = run_command(lauv_hil() + run_args(dir) +
                             "--fast --duration 10 --set vehicle.linear_damping.X_u=-1e6 --set simulation.initial.surge_m_s=1");
  EXPECT_EQ(d.exit_code, 4) << d.err;
  EXPECT_NE(d.err.find("lauv-hil: the state diverged at step "), std::string::npos) << d.err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/run/summary.json"));
  std::ifstream events(dir + "/run/events.jsonl");
  const std::string text((std::istreambuf_iterator<char>(events)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"diverged\""), std::string::npos) << text;
}

}  // namespace
}  // namespace lauv::test
