// Random serial faults in fast mode: two runs with one seed leave byte-identical logs (the
// decoded logs' host-clock column set aside), another seed other faults.
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "run_command.h"
#include "bridge_run.h"
#include "test_files.h"

namespace lauv::test {
namespace {

constexpr const char* kRandomSerialScenario = R"(name: random-serial-faults
description: random faults on the unsolicited serial traffic (GPS epochs, modem heartbeats)
faults:
  - {name: gps-drop, kind: drop, target: {device: gps}, params: {probability: 0.3}, trigger: {at_s: 2}, duration_s: 10}
  - {name: gps-bits, kind: corrupt, target: {device: gps}, params: {mode: bits, bits: 3, probability: 0.5}, trigger: {at_s: 12}, duration_s: 10}
  - {name: gps-garbage, kind: garbage, target: {device: gps}, params: {rate_hz: 3}, trigger: {at_s: 5}, duration_s: 10}
  - {name: gps-noise, kind: noise, target: {device: gps, field: x_m}, params: {sigma: 5}, trigger: {at_s: 3}, duration_s: 20}
  - {name: gps-jitter, kind: delay, target: {device: gps}, params: {delay_s: 0.01, jitter_s: 0.3}, trigger: {at_s: 22}, duration_s: 6}
  - {name: modem-garbage, kind: garbage, target: {device: micromodem}, params: {rate_hz: 2}, trigger: {at_s: 1}, duration_s: 25}
  - {name: modem-drop, kind: drop, target: {device: micromodem}, params: {probability: 0.5}, trigger: {at_s: 5}, duration_s: 2, repeat: {count: 0, every_s: 5}, chance: 0.6}
)";

TEST(SerialFaultEndToEnd, SameSeedGivesByteIdenticalSerialFaultLogsInFastMode) {
  auto run = [&](const std::string& name, int seed) {
    const std::string dir = fresh_test_dir("lauv-e2e-serial-faults-" + name);
    write_file(dir + "/scenario.yaml", kRandomSerialScenario);
    std::vector<std::string> argv = serial_run_argv(dir, {"gps", "umodem"}, {});
    std::string command;
    for (const auto& a : argv) command += "'" + a + "' ";
    const auto r = run_command(fmt::format("{} --fast --duration 30 --seed {} --control none --scenario {}/scenario.yaml", command,
                                           seed, dir));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return dir + "/run";
  };
  const std::string a = run("seed-a", 7), b = run("seed-b", 7), c = run("seed-c", 8);
  for (const char* log : {"/faults.log", "/truth.csv", "/events.jsonl", "/serial-gps.log", "/serial-umodem.log"}) {
    const std::string text = read_file(a + log);
    EXPECT_GT(text.size(), 1000u) << log;
    EXPECT_EQ(text, read_file(b + log)) << log << " differs between two runs with seed 7";
  }
  // Every kind left its marks, and the other seed's random faults are other ones.
  const std::string marks = read_file(a + "/faults.log");
  for (const char* action : {" tx dropped fault=1:gps-drop", " tx corrupted fault=2:gps-bits", " tx garbage fault=3:gps-garbage",
                             " tx delayed fault=5:gps-jitter", " tx garbage fault=6:modem-garbage", " tx dropped fault=7:modem-drop"})
    EXPECT_NE(marks.find(action), std::string::npos) << action;
  EXPECT_NE(marks, read_file(c + "/faults.log")) << "another seed, other random faults";
  // The decoded logs' second column is the host's clock (not the run's): equal once it is set aside.
  const auto without_wall = [](const std::string& text) {
    std::istringstream in(text);
    std::string out;
    for (std::string line; std::getline(in, line);) {
      const auto first = line.find_first_not_of(' ');
      const auto s1 = line.find(' ', first);
      const auto s2 = line.find(' ', s1 + 1);
      out += line.substr(0, s1) + line.substr(s2) + "\n";
    }
    return out;
  };
  for (const char* log : {"/serial-gps.decoded.log", "/serial-umodem.decoded.log"}) {
    const std::string text = read_file(a + log);
    EXPECT_GT(text.size(), 100u) << log;
    EXPECT_EQ(without_wall(text), without_wall(read_file(b + log))) << log;
    if (text != read_file(b + log)) std::printf("note: %s differs in its t_wall column between the two fast runs\n", log);
  }
}

}  // namespace
}  // namespace lauv::test
