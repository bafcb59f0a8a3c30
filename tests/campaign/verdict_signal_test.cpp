// Verdicts on signals and numbers: max |error| over a window of truth.csv, max |signal|, a
// summary.json value, the bridge's own timing.
#include <gtest/gtest.h>

#include "verdict_run_folder.h"

namespace lauv::bridge {
namespace {

using namespace verdict_test;

TEST(VerdictMaxAbsError, PassesWithTheMaxFound) {
  Job job;
  write_truth(job.dir, 70.0, depth_hold);
  const Verdict v = job.judge("- name: holds-depth\n  max_abs_error: {signal: depth_m, target: 2, window_s: [20, 45], below: 0.5}\n");
  EXPECT_EQ(v.kind, VerdictKind::kPass);
  EXPECT_TRUE(v.reasons.empty());
  ASSERT_EQ(v.criteria.size(), 1u);
  const CriterionResult& r = v.criteria[0];
  EXPECT_TRUE(r.applicable);
  EXPECT_TRUE(r.passed);
  EXPECT_FALSE(r.timing);
  ASSERT_TRUE(r.measured.has_value());
  EXPECT_NEAR(*r.measured, 0.1, 1e-3);  // the sine's amplitude
  EXPECT_EQ(r.unit, "m");
  EXPECT_EQ(r.limit, "< 0.5 m");
  EXPECT_TRUE(Contains(r.detail, "max |depth_m - 2| over [20, 45] s = 0.1 m at "));
  EXPECT_TRUE(Contains(r.detail, "(limit < 0.5 m)"));
}

TEST(VerdictMaxAbsError, FailsWithTheValueAndWhen) {
  Job job;
  write_truth(job.dir, 70.0, depth_hold);
  const Verdict v = job.judge("- name: holds-depth\n  max_abs_error: {signal: depth_m, target: 2, window_s: [40, 60], below: 0.5}\n");
  EXPECT_EQ(v.kind, VerdictKind::kFail);
  ASSERT_EQ(v.criteria.size(), 1u);
  const CriterionResult& r = v.criteria[0];
  EXPECT_FALSE(r.passed);
  ASSERT_TRUE(r.measured.has_value());
  EXPECT_NEAR(*r.measured, 1.2, 1e-9);
  EXPECT_EQ(r.detail, "max |depth_m - 2| over [40, 60] s = 1.2 m at 50 s (limit < 0.5 m)");
  EXPECT_EQ(v.reasons, std::vector<std::string>{r.detail});
}

TEST(VerdictMaxAbsError, TheWholeRunWithoutAWindow) {
  Job job;
  write_truth(job.dir, 70.0, depth_hold);
  const Verdict v = job.judge("- name: near-2\n  max_abs_error: {signal: depth_m, target: 2, below: 2.5}\n");
  EXPECT_EQ(v.kind, VerdictKind::kPass);
  ASSERT_TRUE(v.criteria[0].measured.has_value());
  EXPECT_NEAR(*v.criteria[0].measured, 1.999, 1e-9);  // 0.001 m at t = 0.01 s, the dive's start
  EXPECT_TRUE(Contains(v.criteria[0].detail, "over the run = 1.999 m at 0.01 s"));
}

TEST(VerdictMaxAbsError, HeadingErrorsWrapAt360) {
  Job job;
  // Around north: 358 .. 2 deg, which is 2 deg either side of 0 (and of 360).
  write_truth(job.dir, 10.0, [](double t) {
    TruthRow r;
    r.heading_deg = t < 5.0 ? 358.0 + 0.4 * t : 0.4 * (t - 5.0);
    return r;
  });
  const Verdict v = job.judge(R"(
- name: north
  max_abs_error: {signal: heading_deg, target: 0, below: 2.5}
- name: north-as-360
  max_abs_error: {signal: heading_deg, target: 360, below: 2.5}
- name: east
  max_abs_error: {signal: heading_deg, target: 90, below: 5}
)");
  ASSERT_EQ(v.criteria.size(), 3u);
  ASSERT_TRUE(v.criteria[0].measured && v.criteria[1].measured && v.criteria[2].measured);
  EXPECT_NEAR(*v.criteria[0].measured, 2.0, 1e-6);
  EXPECT_TRUE(v.criteria[0].passed);
  EXPECT_NEAR(*v.criteria[1].measured, 2.0, 1e-6);
  EXPECT_TRUE(v.criteria[1].passed);
  EXPECT_NEAR(*v.criteria[2].measured, 92.0, 0.01);  // 358 is 92 deg from 90, not 268
  EXPECT_FALSE(v.criteria[2].passed);
  EXPECT_EQ(v.criteria[2].unit, "deg");
  EXPECT_EQ(v.kind, VerdictKind::kFail);
  EXPECT_EQ(v.reasons.size(), 1u);
}

TEST(VerdictMaxAbsError, OtherAnglesDoNotWrap) {
  Job job;
  write_truth(job.dir, 1.0, [](double) {
    TruthRow r;
    r.roll_deg = 359.0;
    return r;
  });
  const Verdict v = job.judge("- name: roll\n  max_abs_error: {signal: roll_deg, target: 1, below: 5}\n");
  ASSERT_TRUE(v.criteria[0].measured.has_value());
  EXPECT_NEAR(*v.criteria[0].measured, 358.0, 1e-9);
  EXPECT_EQ(v.kind, VerdictKind::kFail);
}

TEST(VerdictMaxAbsError, ARunEndingBeforeTheWindowsEndFails) {
  Job job;
  write_truth(job.dir, 49.0, depth_hold);
  const Verdict v = job.judge("- name: holds-depth\n  max_abs_error: {signal: depth_m, target: 2, window_s: [30, 60], below: 0.5}\n");
  EXPECT_EQ(v.kind, VerdictKind::kFail);
  const CriterionResult& r = v.criteria[0];
  EXPECT_FALSE(r.passed);
  ASSERT_TRUE(r.measured.has_value());
  EXPECT_NEAR(*r.measured, 0.1, 1e-3);
  EXPECT_TRUE(Contains(r.detail, "but the run ends at 49 s, before the window's end (limit < 0.5 m)"));
  // Ending a row short of the window's end still covers it.
  const Verdict almost = job.judge("- name: holds-depth\n  max_abs_error: {signal: depth_m, target: 2, window_s: [30, 49.03], below: 0.5}\n");
  EXPECT_EQ(almost.kind, VerdictKind::kPass);
}

TEST(VerdictMaxAbsError, NoRowsInTheWindowFails) {
  Job job;
  write_truth(job.dir, 10.0, depth_hold);
  const Verdict v = job.judge("- name: late\n  max_abs_error: {signal: depth_m, target: 2, window_s: [40, 60], below: 0.5}\n");
  EXPECT_EQ(v.kind, VerdictKind::kFail);
  EXPECT_FALSE(v.criteria[0].measured.has_value());
  EXPECT_EQ(v.criteria[0].detail, "max |depth_m - 2| over [40, 60] s: truth.csv has no rows there (the run ends at 10 s)");
}

TEST(VerdictMaxAbsError, AnUnknownColumnFailsWithASuggestion) {
  Job job;
  write_truth(job.dir, 1.0, depth_hold);
  const Verdict v = job.judge("- name: typo\n  max_abs_error: {signal: dept_m, target: 2, below: 0.5}\n");
  EXPECT_EQ(v.kind, VerdictKind::kFail);
  EXPECT_FALSE(v.criteria[0].passed);
  EXPECT_FALSE(v.criteria[0].measured.has_value());
  EXPECT_TRUE(Contains(v.criteria[0].detail, "truth.csv has no column 'dept_m' (did you mean 'depth_m'?)"));
}

TEST(VerdictMaxAbsError, ANonFiniteValueFails) {
  Job job;
  test::write_file(job.dir + "/truth.csv", "t_sim_s,depth_m\n0.01,1.0\n0.02,nan\n0.03,1.0\n");
  const Verdict v = job.judge("- name: finite\n  max_abs_error: {signal: depth_m, target: 1, below: 0.5}\n");
  EXPECT_EQ(v.kind, VerdictKind::kFail);
  EXPECT_FALSE(v.criteria[0].measured.has_value());
  EXPECT_TRUE(Contains(v.criteria[0].detail, "depth_m is nan at 0.02 s"));
}

TEST(VerdictMaxAbs, TheLargestMagnitudeOverTheRunOrAWindow) {
  Job job;
  write_truth(job.dir, 70.0, depth_hold);
  const Verdict v = job.judge(R"(
- name: level
  max_abs: {signal: roll_deg, below: 10}
- name: level-late
  max_abs: {signal: roll_deg, window_s: [40, 70], below: 10}
)");
  ASSERT_EQ(v.criteria.size(), 2u);
  ASSERT_TRUE(v.criteria[0].measured && v.criteria[1].measured);
  EXPECT_DOUBLE_EQ(*v.criteria[0].measured, 12.5);  // the -12.5 deg roll at 30 s
  EXPECT_FALSE(v.criteria[0].passed);
  EXPECT_EQ(v.criteria[0].detail, "max |roll_deg| over the run = 12.5 deg at 30.01 s (limit < 10 deg)");
  EXPECT_DOUBLE_EQ(*v.criteria[1].measured, 1.0);
  EXPECT_TRUE(v.criteria[1].passed);
  EXPECT_EQ(v.kind, VerdictKind::kFail);
  EXPECT_EQ(v.reasons, std::vector<std::string>{v.criteria[0].detail});
}

// ---------------------------------------------------------------------------------------------
// summary, timing

TEST(VerdictSummary, MaxMinAndEquals) {
  Job job;
  write_summary(job.dir, summary_with_p99(0.0008));
  const Verdict v = job.judge(R"(
- name: no-drops
  summary: {key: bus.tx_dropped, max: 0}
- name: no-bad-frames
  summary: {key: bus.bad_frames, max: 0}
- name: enough-steps
  summary: {key: steps, min: 12000}
- name: ran-120-s
  summary: {key: t_sim_s, equals: 120}
- name: steps-in-range
  summary: {key: steps, min: 100, max: 1000}
)");
  ASSERT_EQ(v.criteria.size(), 5u);
  EXPECT_TRUE(v.criteria[0].passed);
  EXPECT_EQ(v.criteria[0].measured, 0.0);
  EXPECT_EQ(v.criteria[0].limit, "<= 0");
  EXPECT_FALSE(v.criteria[1].passed);
  EXPECT_EQ(v.criteria[1].measured, 3.0);
  EXPECT_EQ(v.criteria[1].detail, "summary.json's bus.bad_frames = 3 (limit <= 0)");
  EXPECT_TRUE(v.criteria[2].passed);
  EXPECT_EQ(v.criteria[2].limit, ">= 12000");
  EXPECT_TRUE(v.criteria[3].passed);
  EXPECT_EQ(v.criteria[3].limit, "== 120");
  EXPECT_FALSE(v.criteria[4].passed);
  EXPECT_EQ(v.criteria[4].limit, ">= 100 and <= 1000");
  EXPECT_EQ(v.kind, VerdictKind::kFail);
  EXPECT_EQ(v.reasons, (std::vector<std::string>{v.criteria[1].detail, v.criteria[4].detail}));
}

TEST(VerdictSummary, AMissingKeyFailsNamingTheKeysNearby) {
  Job job;
  write_summary(job.dir, summary_with_p99(0.0008));
  const Verdict v = job.judge("- name: typo\n  summary: {key: bus.bad_frame, max: 0}\n");
  EXPECT_EQ(v.kind, VerdictKind::kFail);
  EXPECT_FALSE(v.criteria[0].measured.has_value());
  EXPECT_EQ(v.criteria[0].detail,
            "summary.json's 'bus' has no key 'bad_frame' (did you mean 'bad_frames'?); there: bad_frames, controller_state, tx_dropped");
  const Verdict top = job.judge("- name: typo\n  summary: {key: stepz, max: 0}\n");
  EXPECT_TRUE(Contains(top.criteria[0].detail, "summary.json has no key 'stepz' (did you mean 'steps'?)"));
}

TEST(VerdictSummary, ListsAreIndexedAndTextIsNotANumber) {
  Job job;
  write_summary(job.dir, summary_with_p99(0.0008));
  const Verdict v = job.judge(R"(
- name: activations
  summary: {key: faults.0.activations, equals: 2}
- name: past-the-end
  summary: {key: faults.1.activations, equals: 2}
- name: text
  summary: {key: bus.controller_state, equals: 0}
)");
  EXPECT_TRUE(v.criteria[0].passed);
  EXPECT_EQ(v.criteria[0].measured, 2.0);
  EXPECT_FALSE(v.criteria[1].passed);
  EXPECT_TRUE(Contains(v.criteria[1].detail, "summary.json's 'faults' is a list of 1 entries: '1' is not an index in it"));
  EXPECT_FALSE(v.criteria[2].passed);
  EXPECT_TRUE(Contains(v.criteria[2].detail, "summary.json's 'bus.controller_state' is \"ERROR-ACTIVE\", not a number"));
  EXPECT_EQ(v.kind, VerdictKind::kFail);
}

TEST(VerdictTiming, UnderBudgetPasses) {
  Job job;
  write_summary(job.dir, summary_with_p99(0.0008));
  const Verdict v = job.judge("- name: on-time\n  timing: {step_lateness_p99_below_s: 0.005}\n");
  EXPECT_EQ(v.kind, VerdictKind::kPass);
  EXPECT_TRUE(v.criteria[0].timing);
  EXPECT_TRUE(v.criteria[0].passed);
  EXPECT_EQ(v.criteria[0].measured, 0.0008);
  EXPECT_EQ(v.criteria[0].unit, "s");
  EXPECT_EQ(v.criteria[0].limit, "< 0.005 s");
  EXPECT_EQ(v.criteria[0].detail, "step lateness p99 = 0.0008 s (limit < 0.005 s)");
}

TEST(VerdictTiming, OverBudgetMakesTheJobInvalidNotFailed) {
  Job job;
  write_summary(job.dir, summary_with_p99(0.012));
  const Verdict v = job.judge(R"(
- name: no-bad-frames
  summary: {key: bus.bad_frames, max: 0}
- name: on-time
  timing: {step_lateness_p99_below_s: 0.005}
)");
  EXPECT_EQ(v.kind, VerdictKind::kInvalid);
  EXPECT_FALSE(v.criteria[0].passed);
  EXPECT_FALSE(v.criteria[1].passed);
  EXPECT_EQ(v.criteria[1].measured, 0.012);
  EXPECT_EQ(v.reasons, std::vector<std::string>{"the bridge missed its own timing budget: step lateness p99 = 0.012 s (limit < 0.005 s)"});
}

}  // namespace
}  // namespace lauv::bridge
