// Verdicts on what happened: an event after a fault, the program's exit, a job that could not
// start or whose bridge failed, missing and cut logs, verdict.json's fields.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <ctime>

#include "verdict_run_folder.h"

namespace lauv::bridge {
namespace {

using namespace verdict_test;

// ---------------------------------------------------------------------------------------------
// event

std::vector<std::string> jam_events(double reaction_t_s) {
  return {event_line(0.0, "ahrs", "boot", "booting for 1.000 s"),
          event_line(1.0, "faults", "fault_added", "1:port-fin-jam kind=fin_jam fin=0"),
          event_line(2.0, "autopilot", "fin_jam_detected", "fin 0 before the fault"),  // before the fault: does not count
          event_line(30.0, "faults", "fault_on", "1:port-fin-jam kind=fin_jam fin=0 activation=1"),
          event_line(reaction_t_s, "autopilot", "fin_jam_detected", "fin 0 stuck at 0.2 rad"),
          event_line(40.0, "faults", "fault_on", "1:port-fin-jam kind=fin_jam fin=0 activation=2")};
}

TEST(VerdictEvent, WithinTimeMeasuresTheDelay) {
  Job job;
  write_events(job.dir, jam_events(32.5));
  const Verdict v = job.judge("- name: reacts\n  event: {event: fin_jam_detected, after_fault: port-fin-jam, within_s: 5}\n");
  EXPECT_EQ(v.kind, VerdictKind::kPass);
  const CriterionResult& r = v.criteria[0];
  EXPECT_TRUE(r.applicable);
  EXPECT_TRUE(r.passed);
  ASSERT_TRUE(r.measured.has_value());
  EXPECT_NEAR(*r.measured, 2.5, 1e-9);
  EXPECT_EQ(r.unit, "s");
  EXPECT_EQ(r.limit, "within 5 s");
  EXPECT_EQ(r.detail, "fin_jam_detected 2.5 s after port-fin-jam's start at 30 s (limit within 5 s)");
}

TEST(VerdictEvent, ALateEventFailsWithItsDelay) {
  Job job;
  write_events(job.dir, jam_events(37.25));
  const Verdict v = job.judge("- name: reacts\n  event: {event: fin_jam_detected, after_fault: port-fin-jam, within_s: 5}\n");
  EXPECT_EQ(v.kind, VerdictKind::kFail);
  ASSERT_TRUE(v.criteria[0].measured.has_value());
  EXPECT_NEAR(*v.criteria[0].measured, 7.25, 1e-9);
  EXPECT_EQ(v.criteria[0].detail, "no fin_jam_detected within 5 s of port-fin-jam's start at 30 s (the first came 7.25 s after)");
}

TEST(VerdictEvent, AnEventThatNeverCameFailsWithNoValue) {
  Job job;
  write_events(job.dir, jam_events(32.5));
  const Verdict v = job.judge("- name: surfaces\n  event: {event: surfacing, after_fault: port-fin-jam, within_s: 5}\n");
  EXPECT_EQ(v.kind, VerdictKind::kFail);
  EXPECT_FALSE(v.criteria[0].passed);
  EXPECT_FALSE(v.criteria[0].measured.has_value());
  EXPECT_EQ(v.criteria[0].detail, "no surfacing within 5 s of port-fin-jam's start at 30 s");
  EXPECT_EQ(v.reasons, std::vector<std::string>{v.criteria[0].detail});
}

TEST(VerdictEvent, WithoutTheFaultItDoesNotApply) {
  Job job;
  write_events(job.dir, jam_events(32.5));
  const Verdict v = job.judge(R"(
- name: other-fault
  event: {event: fin_jam_detected, after_fault: starboard-fin-jam, within_s: 5}
- name: added-only
  event: {event: fin_jam_detected, after_fault: never-on, within_s: 5}
)");
  // Neither fault is in this job: both are skipped, and skipping does not fail the job.
  EXPECT_EQ(v.kind, VerdictKind::kPass);
  EXPECT_FALSE(v.criteria[0].applicable);
  EXPECT_TRUE(v.criteria[0].passed);
  EXPECT_FALSE(v.criteria[0].measured.has_value());
  EXPECT_EQ(v.criteria[0].detail, "not applicable: fault 'starboard-fin-jam' did not start in this job");
  EXPECT_FALSE(v.criteria[1].applicable);

  write_events(job.dir, {event_line(1.0, "faults", "fault_added", "2:never-on kind=fin_jam fin=1")});
  const Verdict added = job.judge("- name: added-only\n  event: {event: fin_jam_detected, after_fault: never-on, within_s: 5}\n");
  EXPECT_FALSE(added.criteria[0].applicable);
  EXPECT_EQ(added.criteria[0].detail, "not applicable: fault 'never-on' was added but never started in this job");
  EXPECT_EQ(added.kind, VerdictKind::kPass);
}

TEST(VerdictEvent, DeviceAndDetailNarrowTheMatch) {
  Job job;
  write_events(job.dir, jam_events(32.5));
  const Verdict v = job.judge(R"(
- name: right-device
  event: {event: fin_jam_detected, after_fault: port-fin-jam, within_s: 5, device: autopilot, detail_contains: stuck}
- name: wrong-device
  event: {event: fin_jam_detected, after_fault: port-fin-jam, within_s: 5, device: ahrs}
- name: wrong-detail
  event: {event: fin_jam_detected, after_fault: port-fin-jam, within_s: 5, detail_contains: fin 3}
)");
  EXPECT_TRUE(v.criteria[0].passed);
  EXPECT_NEAR(v.criteria[0].measured.value_or(-1.0), 2.5, 1e-9);
  EXPECT_FALSE(v.criteria[1].passed);
  EXPECT_EQ(v.criteria[1].detail, "no fin_jam_detected from ahrs within 5 s of port-fin-jam's start at 30 s");
  EXPECT_FALSE(v.criteria[2].passed);
  EXPECT_EQ(v.criteria[2].detail, "no fin_jam_detected (detail containing 'fin 3') within 5 s of port-fin-jam's start at 30 s");
}

TEST(VerdictEvent, TheFaultsOwnStartIsNotTheEventItWaitsFor) {
  Job job;
  write_events(job.dir, jam_events(32.5));
  // The second activation is a fault_on 10 s after the first: the first does not match itself.
  const Verdict v = job.judge(R"(
- name: reactivates
  event: {event: fault_on, after_fault: port-fin-jam, within_s: 15, device: faults}
- name: reactivates-soon
  event: {event: fault_on, after_fault: port-fin-jam, within_s: 5, device: faults}
)");
  EXPECT_NEAR(v.criteria[0].measured.value_or(-1.0), 10.0, 1e-9);
  EXPECT_TRUE(v.criteria[0].passed);
  EXPECT_FALSE(v.criteria[1].passed);
}

TEST(VerdictEvent, WithoutAFaultTheTimeCountsFromTheRunsStart) {
  Job job;
  write_events(job.dir, jam_events(32.5));
  const Verdict v = job.judge(R"(
- name: boots
  event: {event: boot, device: ahrs, within_s: 1}
- name: early-detection
  event: {event: fin_jam_detected, within_s: 1}
)");
  EXPECT_TRUE(v.criteria[0].passed);
  EXPECT_EQ(v.criteria[0].measured, 0.0);
  EXPECT_EQ(v.criteria[0].detail, "boot from ahrs 0 s after the run's start (limit within 1 s)");
  EXPECT_FALSE(v.criteria[1].passed);
  EXPECT_NEAR(v.criteria[1].measured.value_or(-1.0), 2.0, 1e-9);
  EXPECT_EQ(v.criteria[1].detail, "no fin_jam_detected within 1 s of the run's start (the first came 2 s after)");
}

// ---------------------------------------------------------------------------------------------
// program_exit

TEST(VerdictProgramExit, TheStatusIsCompared) {
  Job job;
  job.outcome.program_exit = 3;
  const Verdict v = job.judge("- name: clean\n  program_exit: 0\n- name: three\n  program_exit: 3\n");
  EXPECT_FALSE(v.criteria[0].passed);
  EXPECT_EQ(v.criteria[0].measured, 3.0);
  EXPECT_EQ(v.criteria[0].limit, "== 0");
  EXPECT_EQ(v.criteria[0].detail, "the program exited with status 3 (limit == 0)");
  EXPECT_TRUE(v.criteria[1].passed);
  EXPECT_EQ(v.kind, VerdictKind::kFail);
  EXPECT_EQ(v.reasons, std::vector<std::string>{v.criteria[0].detail});
}

TEST(VerdictProgramExit, KilledOrStoppedIsSaid) {
  Job job;
  job.outcome.program_exit = -9;
  const Verdict killed = job.judge("- name: clean\n  program_exit: 0\n");
  EXPECT_EQ(killed.criteria[0].measured, -9.0);
  EXPECT_EQ(killed.criteria[0].detail, "the program was killed by signal 9 (status -9) (limit == 0)");
  job.outcome.program_exit = -15;
  job.outcome.program_stopped_by_campaign = true;
  const Verdict stopped = job.judge("- name: clean\n  program_exit: 0\n");
  EXPECT_TRUE(Contains(stopped.criteria[0].detail, "still running at the job's end and was stopped with SIGTERM (status -15)"));
  EXPECT_EQ(stopped.kind, VerdictKind::kFail);
}

TEST(VerdictProgramExit, WithoutAProgramItDoesNotApply) {
  Job job;
  job.outcome.program_exit.reset();
  const Verdict v = job.judge("- name: clean\n  program_exit: 0\n");
  EXPECT_EQ(v.kind, VerdictKind::kPass);
  EXPECT_FALSE(v.criteria[0].applicable);
  EXPECT_TRUE(v.criteria[0].passed);
  EXPECT_FALSE(v.criteria[0].measured.has_value());
  EXPECT_EQ(v.criteria[0].detail, "not applicable: the job has no program under test");
}

// ---------------------------------------------------------------------------------------------
// invalid jobs, logs

TEST(VerdictInvalid, AJobThatDidNotStartIsNotJudged) {
  Job job;
  job.outcome.started = false;
  job.outcome.start_error = "vcan0 is down";
  job.outcome.bridge_exit.reset();
  const Verdict v = job.judge("- name: clean\n  program_exit: 0\n");
  EXPECT_EQ(v.kind, VerdictKind::kInvalid);
  EXPECT_EQ(v.reasons, std::vector<std::string>{"the job did not start: vcan0 is down"});
  ASSERT_EQ(v.criteria.size(), 1u);
  EXPECT_FALSE(v.criteria[0].applicable);
  EXPECT_FALSE(v.criteria[0].passed);
  EXPECT_EQ(v.criteria[0].detail, "not judged: the job did not start");
}

TEST(VerdictInvalid, TheBridgesExitStatus) {
  Job job;
  write_summary(job.dir, summary_with_p99(0.0008));
  const std::string yaml = "- name: no-drops\n  summary: {key: bus.tx_dropped, max: 0}\n";
  job.outcome.bridge_exit = 2;
  Verdict v = job.judge(yaml);
  EXPECT_EQ(v.kind, VerdictKind::kInvalid);
  EXPECT_EQ(v.reasons, std::vector<std::string>{"the bridge exited with status 2"});
  EXPECT_TRUE(v.criteria[0].passed);  // still judged, for the report

  job.outcome.bridge_exit.reset();
  v = job.judge(yaml);
  EXPECT_EQ(v.kind, VerdictKind::kInvalid);
  EXPECT_EQ(v.reasons, std::vector<std::string>{"the bridge was killed (no exit status)"});

  job.outcome.timed_out = true;
  job.outcome.timeout_s = 600.0;
  v = job.judge(yaml);
  EXPECT_EQ(v.reasons, std::vector<std::string>{"the job timed out after 600 s (the bridge was killed (no exit status))"});

  // A timed-out job is invalid even when the bridge then stopped cleanly.
  job.outcome.bridge_exit = 0;
  job.outcome.timeout_s.reset();
  v = job.judge(yaml);
  EXPECT_EQ(v.kind, VerdictKind::kInvalid);
  EXPECT_EQ(v.reasons, std::vector<std::string>{"the job timed out (the bridge exited with status 0)"});
}

TEST(VerdictInvalid, NoCriteriaAndAGoodRunPasses) {
  Job job;
  const Verdict v = judge_job({}, job.outcome);
  EXPECT_EQ(v.kind, VerdictKind::kPass);
  EXPECT_TRUE(v.criteria.empty());
}

TEST(VerdictLogs, AMissingLogMakesTheJobInvalidNamingTheFile) {
  Job job;
  write_summary(job.dir, summary_with_p99(0.0008));
  const Verdict v = job.judge(R"(
- name: depth
  max_abs: {signal: depth_m, below: 5}
- name: roll
  max_abs: {signal: roll_deg, below: 5}
- name: reacts
  event: {event: fin_jam_detected, within_s: 5}
- name: no-drops
  summary: {key: bus.tx_dropped, max: 0}
)");
  EXPECT_EQ(v.kind, VerdictKind::kInvalid);
  const std::string truth = fmt::format("cannot read {}/truth.csv: No such file or directory", job.dir);
  const std::string events = fmt::format("cannot read {}/events.jsonl: No such file or directory", job.dir);
  EXPECT_EQ(v.reasons, (std::vector<std::string>{truth, events}));  // each file once
  EXPECT_FALSE(v.criteria[0].passed);
  EXPECT_EQ(v.criteria[0].detail, truth);
  EXPECT_EQ(v.criteria[1].detail, truth);
  EXPECT_EQ(v.criteria[2].detail, events);
  EXPECT_TRUE(v.criteria[3].passed);
}

TEST(VerdictLogs, AMissingSummaryFailsATimingCriterionAndTheJobIsInvalid) {
  Job job;
  const Verdict v = job.judge("- name: on-time\n  timing: {step_lateness_p99_below_s: 0.005}\n");
  EXPECT_EQ(v.kind, VerdictKind::kInvalid);
  EXPECT_FALSE(v.criteria[0].passed);
  EXPECT_EQ(v.reasons, std::vector<std::string>{fmt::format("cannot read {}/summary.json: No such file or directory", job.dir)});
}

TEST(VerdictLogs, ALogIsReadOnlyWhenACriterionNeedsIt) {
  Job job;
  test::write_file(job.dir + "/truth.csv", "not,a\ncsv");
  test::write_file(job.dir + "/events.jsonl", "{not json\n{\n");
  write_summary(job.dir, summary_with_p99(0.0008));
  const Verdict v = job.judge("- name: no-drops\n  summary: {key: bus.tx_dropped, max: 0}\n");
  EXPECT_EQ(v.kind, VerdictKind::kPass);
}

TEST(VerdictLogs, ACutLastLineIsLeftOutAndABadRowIsInvalid) {
  Job job;
  test::write_file(job.dir + "/truth.csv", "t_sim_s,depth_m,roll_deg\n0.01,1.0,0\n0.02,1.5,0\n0.03,9");
  test::write_file(job.dir + "/events.jsonl", event_line(1.0, "ahrs", "boot", "") + "{\"t_sim\":2.0,\"dev");
  const std::string yaml = "- name: depth\n  max_abs: {signal: depth_m, below: 5}\n- name: boots\n  event: {event: boot, within_s: 5}\n";
  Verdict v = job.judge(yaml);
  EXPECT_EQ(v.kind, VerdictKind::kPass);
  EXPECT_EQ(v.criteria[0].measured, 1.5);
  EXPECT_EQ(v.criteria[1].measured, 1.0);

  test::write_file(job.dir + "/truth.csv", "t_sim_s,depth_m,roll_deg\n0.01,1.0,0\n0.02,deep,0\n0.03,1.0,0\n");
  v = job.judge(yaml);
  EXPECT_EQ(v.kind, VerdictKind::kInvalid);
  EXPECT_EQ(v.reasons, std::vector<std::string>{fmt::format("{}/truth.csv line 3: 'deep' in column depth_m is not a number", job.dir)});

  test::write_file(job.dir + "/truth.csv", "t_sim_s,depth_m,roll_deg\n0.01,1.0,0\n0.02\n0.03,1.0,0\n");
  v = job.judge(yaml);
  EXPECT_EQ(v.reasons, std::vector<std::string>{fmt::format("{}/truth.csv line 3 has 1 columns, the header 3", job.dir)});

  test::write_file(job.dir + "/truth.csv", "t_sim_s,depth_m\n0.01,1.0\n");
  test::write_file(job.dir + "/events.jsonl", "{oops}\n" + event_line(1.0, "ahrs", "boot", ""));
  v = job.judge(yaml);
  EXPECT_EQ(v.kind, VerdictKind::kInvalid);
  EXPECT_EQ(v.reasons[0], fmt::format("{}/events.jsonl line 1 is not an event ({{\"t_sim\", \"device\", \"event\", \"detail\"}})", job.dir));
}

// ---------------------------------------------------------------------------------------------
// verdict.json

TEST(VerdictJson, HasTheFieldsTheReportReads) {
  Job job;
  write_summary(job.dir, summary_with_p99(0.0008));
  job.outcome.program_exit.reset();
  const Verdict v = job.judge(R"(
- name: no-bad-frames
  summary: {key: bus.bad_frames, max: 0}
- name: clean
  program_exit: 0
- name: on-time
  timing: {step_lateness_p99_below_s: 0.005}
)");
  const nlohmann::ordered_json j = verdict_json(v);
  EXPECT_EQ(j["verdict"], "fail");
  EXPECT_EQ(j["reasons"], nlohmann::ordered_json::array({"summary.json's bus.bad_frames = 3 (limit <= 0)"}));
  ASSERT_EQ(j["criteria"].size(), 3u);
  const auto& first = j["criteria"][0];
  std::vector<std::string> keys;
  for (const auto& kv : first.items()) keys.push_back(kv.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"name", "applicable", "passed", "timing", "measured", "unit", "limit", "detail"}));
  EXPECT_EQ(first["name"], "no-bad-frames");
  EXPECT_EQ(first["applicable"], true);
  EXPECT_EQ(first["passed"], false);
  EXPECT_EQ(first["timing"], false);
  EXPECT_EQ(first["measured"], 3.0);
  EXPECT_EQ(first["unit"], "");
  EXPECT_EQ(first["limit"], "<= 0");
  EXPECT_TRUE(j["criteria"][1]["measured"].is_null());
  EXPECT_EQ(j["criteria"][1]["applicable"], false);
  EXPECT_EQ(j["criteria"][2]["timing"], true);
  EXPECT_EQ(j["criteria"][2]["measured"], 0.0008);
  EXPECT_EQ(j["criteria"][2]["unit"], "s");
}

TEST(VerdictJson, KindsAreWords) {
  EXPECT_STREQ(to_string(VerdictKind::kPass), "pass");
  EXPECT_STREQ(to_string(VerdictKind::kFail), "fail");
  EXPECT_STREQ(to_string(VerdictKind::kInvalid), "invalid");
  Verdict invalid;
  invalid.reasons = {"the bridge exited with status 1"};
  const auto j = verdict_json(invalid);
  EXPECT_EQ(j["verdict"], "invalid");
  EXPECT_TRUE(j["criteria"].is_array());
  EXPECT_TRUE(j["criteria"].empty());
}

// How long judging an hour-long run takes (360,000 truth rows): run by hand with
// --gtest_also_run_disabled_tests; it prints the time rather than assert one.
TEST(VerdictSpeed, DISABLED_AnHourLongRun) {
  Job job;
  write_truth(job.dir, 3600.0, depth_hold);
  write_events(job.dir, jam_events(32.5));
  write_summary(job.dir, summary_with_p99(0.0008));
  const auto criteria = parse(R"(
- name: holds-depth
  max_abs_error: {signal: depth_m, target: 2, window_s: [40, 3600], below: 0.5}
- name: level
  max_abs: {signal: roll_deg, below: 25}
- name: heading
  max_abs_error: {signal: heading_deg, target: 0, below: 5}
- name: reacts
  event: {event: fin_jam_detected, after_fault: port-fin-jam, within_s: 5}
- name: on-time
  timing: {step_lateness_p99_below_s: 0.005}
)");
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  const Verdict v = judge_job(criteria, job.outcome);
  const double cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("judge_job on 360000 truth rows, 5 criteria: %.3f s wall, %.3f s CPU\n", took_s, cpu_s);
  EXPECT_EQ(v.criteria.size(), 5u);
  EXPECT_NEAR(v.criteria[0].measured.value_or(-1.0), 1.2, 1e-9);
}


}  // namespace
}  // namespace lauv::bridge
