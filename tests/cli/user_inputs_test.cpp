// What a user types and gets back, through the `lauv-hil` binary: shipped scenarios by name,
// --set errors that name the --set, a start below the seabed refused as a config error, ctl's
// --vehicle checked before anything is sent, SIGTERM while the config is being read, and an
// unknown subcommand answered with the list of those that exist.
#include <signal.h>
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <cstdio>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_facts.h"
#include "child_process.h"
#include "run_command.h"
#include "test_files.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir() { return fresh_test_dir("lauv-user-inputs-" + current_test_name()); }

// `run` on ptys in the test's folder (no CAN needed), no control socket, in virtual time.
std::string run_line(const std::string& dir, const std::string& extra) {
  return fmt::format("cd {0} && '{1}' run --set devices_on=serial --set serial.tty_dir={0}/tty --log-dir {0}/run --overwrite --control none "
                     "--quiet --fast --duration 0.1 {2}",
                     dir, binary_path("lauv-hil"), extra);
}

TEST(UserInputs, AShippedScenarioIsFoundByItsNameFromAnyFolder) {
  const std::string dir = fresh_dir();
  // From a folder without config/: the build's own binary searches the source tree (data_paths.h).
  const CommandResult r = run_command(run_line(dir, "--config lauv --scenario thruster-degradation"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(read_file(dir + "/run/summary.json").find("fouled-propeller"), std::string::npos);
  const CommandResult with_extension = run_command(run_line(dir, "--config lauv --scenario fin-jam.yaml"));
  EXPECT_EQ(with_extension.exit_code, 0) << with_extension.err;
  // A name found nowhere: exit 2, every place searched.
  const CommandResult missing = run_command(run_line(dir, "--config lauv --scenario no-such-scenario"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--scenario: 'no-such-scenario': no such file (searched "), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("config/scenarios/no-such-scenario[.yaml]"), std::string::npos) << missing.err;
}

// The value came from the command line: the error names it, not a line of a file (which, for a
// key of an extended file, was a line of the base file under the extending file's name).
TEST(UserInputs, ASetErrorNamesTheSetNotALineOfTheConfig) {
  const std::string dir = fresh_dir();
  for (const auto& [set, why] : {std::pair<std::string, std::string>{"vehicle.hull.diameter_m=abc", "expected a number, got 'abc'"},
                                 {"vehicle.hull.diameter_m=99", "out of range"},
                                 {"vehicle.no_such_section.key=1", "unknown key"},
                                 {"serial.devices.keller.baud=fast", "expected a number"}}) {
    const CommandResult r = run_command(run_line(dir, "--config lauv-serial --set " + set));
    EXPECT_EQ(r.exit_code, 2) << set;
    EXPECT_NE(r.err.find("config error: --set " + set + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find(".yaml:"), std::string::npos) << r.err;
  }
  // A key that is not in the files still names the file's own line when the file is wrong.
  write_file(dir + "/bad.yaml", "extends: " + source_path("config/lauv.yaml") + "\nvehicle:\n  hull: {diameter_m: abc}\n");
  const CommandResult file = run_command(run_line(dir, "--config bad.yaml --set vehicle.hull.length_m=1.5"));
  EXPECT_EQ(file.exit_code, 2);
  EXPECT_NE(file.err.find("bad.yaml:3: 'vehicle.hull.diameter_m'"), std::string::npos) << file.err;
}

// A hull below the seabed was pushed out by the contact in the first step (a run that
// "diverged" or jumped metres): a config error naming the file and line, or the --set.
TEST(UserInputs, AVehicleStartingBelowTheSeabedIsAConfigError) {
  const std::string dir = fresh_dir();
  write_file(dir + "/deep.yaml", "extends: " + source_path("config/lauv.yaml") +
                                     "\nenvironment: {seabed_enabled: true, seabed_depth_m: 20}\nsimulation:\n"
                                     "  initial: {position_ned_m: [0, 0, 30]}\n");
  const CommandResult r = run_command(run_line(dir, "--config deep.yaml"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("config error: deep.yaml:4: 'simulation.initial.position_ned_m': the vehicle starts with its centre at "
                       "depth 30 m, its hull (radius 0.075 m) below the seabed at 20 m"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir + "/run"));
  // The seabed moved up by a --set: that --set is named.
  write_file(dir + "/floor.yaml", "extends: " + source_path("config/lauv.yaml") +
                                      "\nenvironment: {seabed_enabled: true, seabed_depth_m: 40}\nsimulation:\n"
                                      "  initial: {position_ned_m: [0, 0, 30]}\n");
  ASSERT_EQ(run_command(run_line(dir, "--config floor.yaml")).exit_code, 0);
  const CommandResult set = run_command(run_line(dir, "--config floor.yaml --set environment.seabed_depth_m=25"));
  EXPECT_EQ(set.exit_code, 2);
  EXPECT_NE(set.err.find("config error: --set environment.seabed_depth_m=25: the vehicle starts"), std::string::npos) << set.err;
  // In a world, the vehicle's entry.
  write_file(dir + "/world.yaml", fmt::format("environment: {{seabed_enabled: true, seabed_depth_m: 20}}\nvehicles:\n"
                                              "  - name: a\n    extends: {0}\n    devices_on: serial\n"
                                              "  - name: b\n    extends: {0}\n    devices_on: serial\n"
                                              "    simulation: {{initial: {{position_ned_m: [0, 50, 21]}}}}\n",
                                              source_path("config/lauv.yaml")));
  const CommandResult world = run_command(fmt::format("cd {0} && '{1}' run --world world.yaml --log-dir {0}/w --control none --quiet "
                                                      "--fast --duration 0.1",
                                                      dir, binary_path("lauv-hil")));
  EXPECT_EQ(world.exit_code, 2);
  EXPECT_NE(world.err.find("config error: world.yaml:9: 'simulation.initial.position_ned_m'"), std::string::npos) << world.err;
}

TEST(UserInputs, CtlVehicleEmptyOrNotUtf8IsAUsageError) {
  const std::string dir = fresh_dir();
  const std::string ctl = fmt::format("'{}' ctl --socket {}/control.sock ", binary_path("lauv-hil"), dir);
  const CommandResult empty = run_command(ctl + "--vehicle '' status");
  EXPECT_EQ(empty.exit_code, 2) << empty.err;
  EXPECT_NE(empty.err.find("--vehicle needs the name of one of the world's vehicles"), std::string::npos) << empty.err;
  const CommandResult bytes = run_command(ctl + "--vehicle \"$(printf 'a\\377')\" status");
  EXPECT_EQ(bytes.exit_code, 2) << bytes.err;
  EXPECT_NE(bytes.err.find("--vehicle \"a\\xFF\": a vehicle's name is UTF-8 text"), std::string::npos) << bytes.err;
  const CommandResult key = run_command(ctl + "set \"$(printf 'a\\377')\" 1");
  EXPECT_EQ(key.exit_code, 2) << key.err;
  EXPECT_NE(key.err.find("set: an argument is not UTF-8 text"), std::string::npos) << key.err;
  for (const auto* r : {&empty, &bytes, &key}) EXPECT_EQ(r->err.find("json.exception"), std::string::npos) << r->err;
}

// Does the process catch this signal (its handler installed)? /proc/PID/status SigCgt.
bool catches(pid_t pid, int signal_number) {
  std::ifstream status(fmt::format("/proc/{}/status", pid));
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("SigCgt:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) >> (signal_number - 1)) & 1u;
  return false;
}

// The config is a FIFO nobody writes: `run` waits in the read, as it would on a slow file system.
TEST(UserInputs, SigtermWhileTheConfigIsReadIsACleanStop) {
  const std::string dir = fresh_dir();
  ASSERT_EQ(::mkfifo((dir + "/config.yaml").c_str(), 0600), 0);
  ChildProcess daemon({binary_path("lauv-hil"), "run", "--config", dir + "/config.yaml", "--log-dir", dir + "/run", "--quiet"},
                      dir + "/daemon.out");
  ASSERT_TRUE(wait_until([&] { return catches(daemon.pid(), SIGTERM); })) << read_file(dir + "/daemon.out");
  EXPECT_EQ(daemon.stop(SIGTERM), 0) << read_file(dir + "/daemon.out");
  EXPECT_EQ(read_file(dir + "/daemon.out"),
            "lauv-hil run: SIGTERM before the run started (while loading its config and inputs): stopped, nothing written\n");
  EXPECT_FALSE(fs::exists(dir + "/run"));
}

// A long soak's traffic logs stay bounded: past --log-max-mb each becomes FILE.1 (FILE.1
// FILE.2), --log-keep of them kept, every byte in one of them until the oldest goes.
TEST(UserInputs, TrafficLogsRotatePastLogMaxMb) {
  const std::string dir = fresh_dir();
  const CommandResult r = run_command(fmt::format("'{0}' run --config lauv --set devices_on=serial --set serial.tty_dir={1}/tty "
                                                  "--log-dir {1}/run --control none --quiet --fast --duration 120 "
                                                  "--log-max-mb 0.001 --log-keep 2",
                                                  binary_path("lauv-hil"), dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string log = dir + "/run/serial-gps.log";
  ASSERT_TRUE(fs::exists(log + ".1"));
  ASSERT_TRUE(fs::exists(log + ".2"));
  EXPECT_FALSE(fs::exists(log + ".3"));
  EXPECT_GT(fs::file_size(log + ".1"), 0u);
  // Rotated between whole lines: each file starts with a line's stamp and ends with '\n'.
  for (const std::string& file : {log + ".1", log + ".2"}) {
    const std::string text = read_file(file);
    EXPECT_EQ(text.back(), '\n') << file;
    EXPECT_NE(text.find(" dev>D "), std::string::npos) << file;
    EXPECT_LT(text.size(), 64u * 1024u) << file;  // a 1 KiB bound, overshot by at most one batch of lines
  }
  // Without the option nothing rotates.
  fs::create_directories(dir + "/plain");
  const CommandResult plain = run_command(run_line(dir + "/plain", "--config lauv"));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_FALSE(fs::exists(dir + "/plain/run/serial-gps.log.1"));
  const CommandResult keep_alone = run_command(run_line(dir, "--config lauv --log-keep 3"));
  EXPECT_EQ(keep_alone.exit_code, 2) << keep_alone.err;
}

// Eight hulls started at one point: ODE's LCP solver complains ("LCP internal error, s <= 0").
// Its message is the run's (a warning, events, a count), not raw text on stderr.
TEST(WorldPhysics, TheContactSolversMessagesAreReportedAsEventsNotPrintedRaw) {
  const std::string dir = fresh_dir();
  std::string world = "environment: {seabed_enabled: true, seabed_depth_m: 40}\nvehicles:\n";
  for (int i = 0; i < 8; ++i)
    world += fmt::format("  - name: v{}\n    extends: {}\n    devices_on: serial\n"
                         "    simulation: {{initial: {{position_ned_m: [0, 0, 5]}}}}\n"
                         "    serial: {{devices: {{umodem: {{address: {}}}}}}}\n",
                         i, source_path("config/lauv.yaml"), i + 1);
  write_file(dir + "/pile.yaml", world);
  const CommandResult r = run_command(fmt::format("'{0}' run --world {1}/pile.yaml --log-dir {1}/run --control none --quiet --fast "
                                                  "--duration 2",
                                                  binary_path("lauv-hil"), dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("ODE Message"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("lauv-hil: warning: the physics' contact solver: ODE message 3: LCP internal error"), std::string::npos)
      << r.err;
  EXPECT_NE(read_file(dir + "/run/v0/events.jsonl").find("\"physics_solver\""), std::string::npos);
  const std::string summary = read_file(dir + "/run/summary.json");
  const auto count_at = summary.find("\"physics_solver_messages\": ");
  ASSERT_NE(count_at, std::string::npos) << summary;
  EXPECT_GT(std::stoull(summary.substr(count_at + 27)), 0u) << summary;
}

// A world beyond what the CPU carries at --speedup 100 (64 vehicles, each with its six serial
// twins): it falls behind, its step lateness grows to seconds, and the quantiles still say how
// it spread (before, past 1 s they all read the maximum: p50 = p99 = max).
TEST(WorldPhysics, ASpeedupWorldThatFallsBehindHasLatenessQuantilesBelowItsMaximum) {
  const std::string dir = fresh_dir();
  std::string world = "vehicles:\n";
  for (int i = 0; i < 64; ++i)
    world += fmt::format("  - name: v{}\n    extends: {}\n    devices_on: serial\n"
                         "    simulation: {{initial: {{position_ned_m: [0, {}, 0.0716]}}}}\n"
                         "    serial: {{devices: {{umodem: {{address: {}}}}}}}\n",
                         i, source_path("config/lauv.yaml"), 20 * i, i + 1);
  write_file(dir + "/fleet.yaml", world);
  const CommandResult r = run_command(fmt::format("'{0}' run --world {1}/fleet.yaml --log-dir {1}/run --control none --quiet "
                                                  "--speedup 100 --duration 100",
                                                  binary_path("lauv-hil"), dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto timing = nlohmann::json::parse(read_file(dir + "/run/v0/timing.json"));
  const auto& lateness = timing["metrics"]["step_lateness"];
  const double p50 = lateness["p50_s"].get<double>(), max = lateness["max_s"].get<double>();
  // The fault was p50 = p99 = max (every sample past the histogram's last bucket). How far the
  // median is from the mean depends on the machine's load: reported, not asserted.
  EXPECT_LT(p50, max) << lateness.dump();
  std::printf("step lateness: p50 %.3f s, mean %.3f s, max %.3f s\n", p50, lateness["mean_s"].get<double>(), max);
}

TEST(UserInputs, AnUnknownSubcommandListsTheCommands) {
  const CommandResult r = run_command(binary_path("lauv-hil") + " frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "lauv-hil: unknown command 'frobnicate'; the commands are: trim, sim, config, run, ctl, jitter, replay, bus-analysis, campaign "
                   "(lauv-hil COMMAND --help)\n");
}

}  // namespace
}  // namespace lauv::test
