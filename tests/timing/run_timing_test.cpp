// `lauv-hil run` measures itself: timing.json / timing.csv in the run folder (every metric,
// the counters), summary.json's "timing" section, the status line, the `timing` control
// command, and `--rt` / `--cpu` (what was applied or a clear warning). Serial devices on
// ptys: no CAN kernel needed.
#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_run.h"
#include "child_process.h"
#include "run_command.h"
#include "test_paths.h"
#include "test_files.h"

namespace lauv::test {
namespace {

std::string fresh_dir(const std::string& name) { return lauv::test::fresh_test_dir("lauv-run-timing-" + name); }

std::string run_line(const std::string& dir, const std::string& extra) {
  return fmt::format("{} run --config {} --set devices_on=serial --set serial.tty_dir={}/tty --log-dir {}/run --control none {}",
                     binary_path("lauv-hil"), source_path("config/lauv.yaml"), dir, dir, extra);
}

const char* const kMetrics[] = {"step_lateness", "step_compute", "command_to_step", "frame_send_lateness", "serial_send_lateness"};

TEST(RunTiming, FastRunWritesEveryMetricAndCounterToTheRunFolder) {
  const std::string dir = fresh_dir("fast");
  const auto r = run_command(run_line(dir, "--fast --duration 2 --quiet"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto timing = nlohmann::json::parse(read_file(dir + "/run/timing.json"));
  const auto summary = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  const auto steps = summary["steps"].get<std::uint64_t>();
  EXPECT_EQ(steps, 200u);
  for (const char* name : kMetrics) {
    ASSERT_TRUE(timing["metrics"].contains(name)) << name << timing.dump();
    for (const char* key : {"unit", "count", "mean_s", "p50_s", "p99_s", "p999_s", "max_s", "buckets"})
      EXPECT_TRUE(timing["metrics"][name].contains(key)) << name << "." << key;
  }
  const auto& m = timing["metrics"];
  EXPECT_EQ(m["step_lateness"]["count"].get<std::uint64_t>(), steps);
  EXPECT_EQ(m["step_compute"]["count"].get<std::uint64_t>(), steps);
  EXPECT_GT(m["step_compute"]["max_s"].get<double>(), 0.0);
  // Fast mode: no wall deadlines, nothing is late; the serial devices' bytes leave at their
  // nominal departure (the GPS's NMEA cycle once a second, unasked).
  EXPECT_EQ(m["step_lateness"]["max_s"].get<double>(), 0.0);
  EXPECT_GT(m["serial_send_lateness"]["count"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(m["frame_send_lateness"]["count"].get<std::uint64_t>(), 0u);  // no CAN twins
  EXPECT_EQ(m["command_to_step"]["count"].get<std::uint64_t>(), 0u);
  const auto& c = timing["counters"];
  EXPECT_EQ(c["mode"], "fast");
  EXPECT_EQ(c["steps"].get<std::uint64_t>(), steps);
  EXPECT_EQ(c["overruns"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(c["missed_deadlines"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(c["catch_up_wakes"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(c["steps_per_wake"]["1"].get<std::uint64_t>(), steps) << c.dump();
  EXPECT_DOUBLE_EQ(c["step_period_s"].get<double>(), 0.01);
  EXPECT_TRUE(c["realtime_applied"].empty());

  // timing.csv: the buckets as rows, summing to each metric's count.
  const std::string csv = read_file(dir + "/run/timing.csv");
  ASSERT_EQ(csv.rfind("metric,lower_s,upper_s,count\n", 0), 0u) << csv;
  EXPECT_NE(csv.find("\nstep_lateness,0,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nstep_compute,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nserial_send_lateness,"), std::string::npos) << csv;

  // summary.json keeps its "timing" section (the fault tests read these keys).
  for (const char* name : kMetrics)
    for (const char* key : {"count", "mean_s", "p50_s", "p99_s", "p999_s", "max_s"})
      EXPECT_TRUE(summary["timing"][name].contains(key)) << name << "." << key;
  EXPECT_EQ(summary["timing"]["step_lateness"]["count"].get<std::uint64_t>(), steps);
  EXPECT_EQ(summary["timing_counters"]["steps"].get<std::uint64_t>(), steps);
}

TEST(RunTiming, RealTimeRunMeasuresEveryStepAndShowsLatenessInTheStatusLine) {
  const std::string dir = fresh_dir("realtime");
  const auto r = run_command(run_line(dir, "--duration 2"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The status line (stderr is no tty: one line each).
  EXPECT_NE(r.err.find("  late p99 "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" ms  overruns "), std::string::npos) << r.err;
  const auto timing = nlohmann::json::parse(read_file(dir + "/run/timing.json"));
  const auto summary = nlohmann::json::parse(read_file(dir + "/run/summary.json"));
  const auto steps = summary["steps"].get<std::uint64_t>();
  EXPECT_EQ(steps, 200u);
  const auto& m = timing["metrics"];
  const auto& c = timing["counters"];
  EXPECT_EQ(c["mode"], "realtime");
  EXPECT_EQ(m["step_lateness"]["count"].get<std::uint64_t>(), steps);
  EXPECT_EQ(m["step_compute"]["count"].get<std::uint64_t>(), steps);
  EXPECT_GT(m["serial_send_lateness"]["count"].get<std::uint64_t>(), 0u);
  EXPECT_GT(m["step_lateness"]["max_s"].get<double>(), 0.0);  // a wake-up is never exactly on the ns
  // The catch-up histogram accounts for every step exactly once.
  std::uint64_t from_wakes = 0, wakes = 0;
  for (const auto& [n, count] : c["steps_per_wake"].items()) {
    from_wakes += static_cast<std::uint64_t>(std::stoi(n)) * count.get<std::uint64_t>();  // (no "16+" in a healthy run)
    wakes += count.get<std::uint64_t>();
  }
  EXPECT_EQ(from_wakes, steps) << c.dump();
  EXPECT_EQ(wakes, c["wakes"].get<std::uint64_t>());
  EXPECT_LE(c["missed_deadlines"].get<std::uint64_t>(), steps);
  EXPECT_LE(c["overruns"].get<std::uint64_t>(), steps);
  EXPECT_LE(c["catch_up_wakes"].get<std::uint64_t>(), c["wakes"].get<std::uint64_t>());
}

TEST(RunTiming, TimingControlCommandReturnsTheFullSet) {
  const std::string dir = fresh_dir("ctl");
  const std::string socket = dir + "/control.sock";
  BridgeRunOptions run = serial_on({"serial.tty_dir=" + dir + "/tty"});
  run.extra = {"--control", socket, "--duration", "30"};
  BridgeRun bridge(ExistingFolder{dir}, run);
  CommandResult reply;
  for (int attempt = 0; attempt < 50; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    reply = run_command(fmt::format("{} ctl --socket {} --json timing", binary_path("lauv-hil"), socket));
    if (reply.exit_code == 0 && attempt >= 10) break;  // at least a second of steps
  }
  ASSERT_EQ(reply.exit_code, 0) << reply.err << read_file(dir + "/bridge.out");
  const auto t = nlohmann::json::parse(reply.out)["result"];  // --json: the reply envelope
  for (const char* name : kMetrics) EXPECT_TRUE(t.contains(name)) << name << t.dump();
  EXPECT_GT(t["step_lateness"]["count"].get<std::uint64_t>(), 50u) << t.dump();
  EXPECT_EQ(t["step_lateness"]["count"].get<std::uint64_t>(), t["steps"].get<std::uint64_t>());
  for (const char* key : {"overruns", "missed_deadlines", "wakes", "catch_up_wakes", "longest_catch_up", "steps_per_wake"})
    EXPECT_TRUE(t["counters"].contains(key)) << key << t.dump();
  EXPECT_TRUE(t.contains("max_step_lateness_s"));
  EXPECT_EQ(bridge.stop(), 0) << bridge.output();
}

// As root in a container SCHED_FIFO may or may not be permitted: either outcome, but in one of
// the two exact forms, and the run goes on.
TEST(RunTiming, RtPrintsWhatItAppliedOrAClearWarning) {
  const std::string dir = fresh_dir("rt");
  const auto r = run_command(run_line(dir, "--rt --fast --duration 1 --quiet"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string fifo_ok = "lauv-hil: real-time: SCHED_FIFO priority 80\n";
  const std::string fifo_refused =
      "lauv-hil: warning: SCHED_FIFO not permitted: run as root or set an rtprio limit (ulimit -r / limits.conf), "
      "or grant CAP_SYS_NICE (containers: --cap-add=SYS_NICE)\n";
  const std::string lock_ok = "lauv-hil: real-time: mlockall(MCL_CURRENT|MCL_FUTURE)\n";
  const std::string lock_refused =
      "lauv-hil: warning: mlockall not permitted: run as root or raise the memlock limit (ulimit -l / limits.conf), "
      "or grant CAP_IPC_LOCK\n";
  const bool fifo = r.err.find(fifo_ok) != std::string::npos;
  EXPECT_NE(fifo, r.err.find(fifo_refused) != std::string::npos) << "exactly one of the two forms:\n" << r.err;
  const bool lock = r.err.find(lock_ok) != std::string::npos;
  EXPECT_NE(lock, r.err.find(lock_refused) != std::string::npos) << "exactly one of the two forms:\n" << r.err;
  std::cout << "[ --rt here: SCHED_FIFO " << (fifo ? "applied" : "refused") << ", mlockall " << (lock ? "applied" : "refused")
            << " ]\n";
  // Logged as events, and in timing.json.
  const std::string events = read_file(dir + "/run/events.jsonl");
  EXPECT_NE(events.find(fifo ? "\"event\":\"realtime\",\"detail\":\"SCHED_FIFO priority 80\""
                             : "\"event\":\"realtime_warning\",\"detail\":\"SCHED_FIFO not permitted"),
            std::string::npos)
      << events;
  const auto timing = nlohmann::json::parse(read_file(dir + "/run/timing.json"));
  EXPECT_EQ(timing["counters"]["realtime_applied"].size() + timing["counters"]["realtime_warnings"].size(), 2u) << timing["counters"].dump();
  EXPECT_EQ(timing["metrics"]["step_lateness"]["count"].get<int>(), 100);
}

TEST(RunTiming, CpuAffinityAppliedOrNamedAndAnUnknownCpuIsAClearWarning) {
  const std::string dir = fresh_dir("cpu");
  const auto ok = run_command(run_line(dir, "--cpu 0 --fast --duration 0.5 --quiet"));
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.err.find("lauv-hil: real-time: CPU affinity 0\n"), std::string::npos) << ok.err;
  const auto bad = run_command(run_line(fresh_dir("cpu-bad"), "--cpu 999 --fast --duration 0.5 --quiet"));
  ASSERT_EQ(bad.exit_code, 0) << bad.err;
  EXPECT_NE(bad.err.find("lauv-hil: warning: CPU affinity 999 not possible: "), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("(this process may use "), std::string::npos) << bad.err;
}

TEST(RunTiming, RtPriorityNeedsRtAndARange) {
  const std::string dir = fresh_dir("prio");
  EXPECT_NE(run_command(run_line(dir, "--rt-priority 50 --fast --duration 0.1 --quiet")).exit_code, 0);
  const auto out_of_range = run_command(run_line(dir, "--rt --rt-priority 100 --fast --duration 0.1 --quiet"));
  EXPECT_NE(out_of_range.exit_code, 0);
  EXPECT_NE(out_of_range.err.find("--rt-priority"), std::string::npos) << out_of_range.err;
}

}  // namespace
}  // namespace lauv::test
