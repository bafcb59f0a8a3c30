// A job's verdict from small synthetic run folders (truth.csv, events.jsonl, summary.json), and
// the campaign file's criteria with their errors.
#include "campaign/verdict.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "config/config_error.h"
#include "test_files.h"

namespace lauv::bridge {
namespace {

// The project's tests link GoogleTest without gMock: HasSubstr by hand.
::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\"\n  does not contain \"" << part << "\"";
}

constexpr const char* kFile = "campaign.yaml";

std::vector<Criterion> parse(const std::string& yaml) { return parse_criteria(YAML::Load(yaml), kFile); }

// The message parse_criteria throws for the YAML (empty: none).
std::string parse_error(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

struct TruthRow {
  double depth_m = 0.0;
  double roll_deg = 0.0;
  double heading_deg = 0.0;
};

// truth.csv at 100 rows/s, t_sim_s = 0.01 .. duration_s, as the bridge writes it.
void write_truth(const std::string& dir, double duration_s, const std::function<TruthRow(double)>& row) {
  std::string text = "t_sim_s,t_wall_s,x_m,y_m,depth_m,roll_deg,pitch_deg,heading_deg,u_m_s,rpm\n";
  const int rows = static_cast<int>(std::lround(duration_s * 100.0));
  text.reserve(static_cast<size_t>(rows) * 80);
  for (int i = 1; i <= rows; ++i) {
    const double t = i * 0.01;
    const TruthRow r = row(t);
    text += fmt::format("{:.3f},{:.6f},0.000,0.000,{:.4f},{:.3f},0.000,{:.3f},1.0000,1200.0\n", t, 1.8e9 + t, r.depth_m, r.roll_deg,
                        r.heading_deg);
  }
  test::write_file(dir + "/truth.csv", text);
}

std::string event_line(double t_sim, const std::string& device, const std::string& event, const std::string& detail) {
  return nlohmann::json{{"t_sim", t_sim}, {"t_wall", 1.8e9 + t_sim}, {"device", device}, {"event", event}, {"detail", detail}}.dump() + "\n";
}

void write_events(const std::string& dir, const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l;
  test::write_file(dir + "/events.jsonl", text);
}

nlohmann::json summary_with_p99(double p99_s) {
  return {{"t_sim_s", 120.0},
          {"steps", 12000},
          {"timing", {{"step_lateness", {{"count", 12000}, {"p50_s", 0.0004}, {"p99_s", p99_s}, {"max_s", 0.016}}}}},
          {"faults", nlohmann::json::array({{{"name", "port-fin-jam"}, {"activations", 2}}})},
          {"bus", {{"tx_dropped", 0}, {"bad_frames", 3}, {"controller_state", "ERROR-ACTIVE"}}}};
}

void write_summary(const std::string& dir, const nlohmann::json& summary) { test::write_file(dir + "/summary.json", summary.dump(2)); }

// A run folder of the test's own, and a job that ran and ended well in it.
struct Job {
  // Named after the suite and the test: ctest runs tests side by side.
  std::string dir = test::fresh_test_dir(
      fmt::format("verdict-{}-{}", ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name(), test::current_test_name()));
  JobOutcome outcome;
  Job() {
    outcome.run_dir = dir;
    outcome.started = true;
    outcome.bridge_exit = 0;
    outcome.program_exit = 0;
  }
  Verdict judge(const std::string& yaml) const { return judge_job(parse(yaml), outcome); }
};

// A dive to 2 m by 20 s, held at 2 m +- 0.1 m, with a 1.2 m excursion at 50 s.
TruthRow depth_hold(double t) {
  TruthRow r;
  r.depth_m = t < 20.0 ? t / 10.0 : 2.0 + 0.1 * std::sin(t);
  if (std::fabs(t - 50.0) < 0.005) r.depth_m = 3.2;
  r.roll_deg = t > 30.0 && t < 30.1 ? -12.5 : 1.0;
  return r;
}

// ---------------------------------------------------------------------------------------------
// Parsing

TEST(CriteriaParse, ReadsEveryKind) {
  const auto c = parse(R"(
- name: exits-cleanly
  program_exit: 3
- name: holds-depth
  max_abs_error: {signal: depth_m, target: 2.0, window_s: [40, 60], below: 0.5}
- name: stays-level
  max_abs: {signal: roll_deg, below: 25}
- name: no-bad-frames
  summary: {key: bus.bad_frames, max: 0}
- name: reacts-to-jam
  event: {event: fin_jam_detected, after_fault: port-fin-jam, within_s: 5, device: autopilot, detail_contains: fin 0}
- name: bridge-on-time
  timing: {step_lateness_p99_below_s: 0.005}
)");
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(c[0].name, "exits-cleanly");
  EXPECT_EQ(c[0].kind, CriterionKind::kProgramExit);
  EXPECT_EQ(c[0].exit_status, 3);
  EXPECT_EQ(c[0].line, 2);
  EXPECT_EQ(c[1].kind, CriterionKind::kMaxAbsError);
  EXPECT_EQ(c[1].signal, "depth_m");
  EXPECT_DOUBLE_EQ(c[1].target, 2.0);
  EXPECT_EQ(c[1].window_start_s, 40.0);
  EXPECT_EQ(c[1].window_end_s, 60.0);
  EXPECT_DOUBLE_EQ(c[1].below, 0.5);
  EXPECT_EQ(c[1].line, 4);
  EXPECT_EQ(c[2].kind, CriterionKind::kMaxAbs);
  EXPECT_EQ(c[2].signal, "roll_deg");
  EXPECT_FALSE(c[2].window_start_s.has_value());
  EXPECT_DOUBLE_EQ(c[2].below, 25.0);
  EXPECT_EQ(c[3].kind, CriterionKind::kSummary);
  EXPECT_EQ(c[3].key, "bus.bad_frames");
  EXPECT_EQ(c[3].max, 0.0);
  EXPECT_FALSE(c[3].min.has_value());
  EXPECT_FALSE(c[3].equals.has_value());
  EXPECT_EQ(c[4].kind, CriterionKind::kEvent);
  EXPECT_EQ(c[4].event, "fin_jam_detected");
  EXPECT_EQ(c[4].after_fault, "port-fin-jam");
  EXPECT_DOUBLE_EQ(c[4].within_s, 5.0);
  EXPECT_EQ(c[4].device, "autopilot");
  EXPECT_EQ(c[4].detail_contains, "fin 0");
  EXPECT_EQ(c[5].kind, CriterionKind::kTiming);
  EXPECT_DOUBLE_EQ(c[5].step_lateness_p99_below_s, 0.005);
  EXPECT_EQ(c[5].line, 12);
}

TEST(CriteriaParse, AbsentListIsNoCriteria) {
  EXPECT_TRUE(parse_criteria(YAML::Node(), kFile).empty());
  EXPECT_TRUE(parse("~").empty());
  EXPECT_TRUE(parse("[]").empty());
}

TEST(CriteriaParse, NotAListIsAnError) {
  const std::string e = parse_error("name: x\nprogram_exit: 0\n");
  EXPECT_TRUE(Contains(e, "campaign.yaml:1: 'verdicts': expected a list of criteria"));
}

TEST(CriteriaParse, NoKindIsAnError) {
  const std::string e = parse_error("- name: ok\n  program_exit: 0\n- name: nothing\n");
  EXPECT_TRUE(Contains(e, "campaign.yaml:3: criterion 'nothing': needs one kind: program_exit, max_abs_error, max_abs"));
}

TEST(CriteriaParse, TwoKindsAreAnError) {
  const std::string e = parse_error(R"(
- name: both
  program_exit: 0
  max_abs: {signal: roll_deg, below: 25}
)");
  EXPECT_TRUE(Contains(e, "campaign.yaml:4: 'max_abs': criterion 'both': gives both program_exit and max_abs: one kind per criterion"));
}

TEST(CriteriaParse, UnknownKindSuggestsTheNearest) {
  const std::string e = parse_error(R"(
- name: holds-depth
  max_abs_eror: {signal: depth_m, target: 2, below: 0.5}
)");
  EXPECT_TRUE(Contains(e, "campaign.yaml:3: 'max_abs_eror': unknown key (did you mean 'max_abs_error'?)"));
  EXPECT_TRUE(Contains(e, "(allowed: name, program_exit, max_abs_error, max_abs, summary, event, timing)"));
}

TEST(CriteriaParse, UnknownSubKeySuggestsTheNearest) {
  const std::string e = parse_error(R"(
- name: holds-depth
  max_abs_error:
    singal: depth_m
    target: 2
    below: 0.5
)");
  EXPECT_TRUE(Contains(e, "campaign.yaml:4: 'max_abs_error.singal': criterion 'holds-depth': unknown key (did you mean 'signal'?)"));
  // max_abs has no target: the hint lists what it takes.
  const std::string no_target = parse_error("- name: level\n  max_abs: {signal: roll_deg, target: 0, below: 25}\n");
  EXPECT_TRUE(Contains(no_target, "'max_abs.target': criterion 'level': unknown key (allowed: signal, window_s, below)"));
}

TEST(CriteriaParse, NameIsRequiredAndUnique) {
  EXPECT_TRUE(Contains(parse_error("- program_exit: 0\n"), "campaign.yaml:1: 'name': every criterion needs a name"));
  EXPECT_TRUE(Contains(parse_error("- name: ''\n  program_exit: 0\n"), "'name': the name must not be empty"));
  const std::string e = parse_error(R"(
- name: twice
  program_exit: 0
- name: once
  program_exit: 0
- name: twice
  max_abs: {signal: roll_deg, below: 25}
)");
  EXPECT_TRUE(Contains(e, "campaign.yaml:6: 'name': criterion 'twice': the name is already used (line 2)"));
}

TEST(CriteriaParse, MissingSubKeysAreNamed) {
  struct Case {
    const char* kind_yaml;
    const char* expected;
  };
  const std::vector<Case> cases{
      {"max_abs_error: {target: 2, below: 0.5}", "'max_abs_error.signal': criterion 'c': max_abs_error needs signal"},
      {"max_abs_error: {signal: depth_m, below: 0.5}", "'max_abs_error.target': criterion 'c': max_abs_error needs target"},
      {"max_abs_error: {signal: depth_m, target: 2}", "'max_abs_error.below': criterion 'c': max_abs_error needs below"},
      {"max_abs: {signal: roll_deg}", "'max_abs.below': criterion 'c': max_abs needs below"},
      {"summary: {max: 0}", "'summary.key': criterion 'c': summary needs key"},
      {"summary: {key: bad_frames}", "'summary': criterion 'c': summary needs max, min or equals"},
      {"summary: {key: bad_frames, equals: 0, max: 1}", "'summary.equals': criterion 'c': equals goes alone"},
      {"summary: {key: bad_frames, min: 2, max: 1}", "'summary.min': criterion 'c': min (2) is more than max (1)"},
      {"summary: {key: bus..bad_frames, max: 1}", "'summary.key': criterion 'c': 'bus..bad_frames' is not a dotted path"},
      {"event: {within_s: 5}", "'event.event': criterion 'c': event needs event"},
      {"event: {event: fault_on}", "'event.within_s': criterion 'c': event needs within_s"},
      {"timing: {}", "'timing.step_lateness_p99_below_s': criterion 'c': timing needs step_lateness_p99_below_s"},
      {"timing: {step_lateness_p99_below_s: 0}", "'timing.step_lateness_p99_below_s': criterion 'c': step_lateness_p99_below_s must be more than 0"},
      {"max_abs: roll_deg", "'max_abs': criterion 'c': expected a mapping, e.g. max_abs: {signal: roll_deg, below: 25}"},
      {"program_exit: zero", "'program_exit': criterion 'c': expected an integer, got 'zero'"},
  };
  for (const auto& c : cases) {
    const std::string e = parse_error(fmt::format("- name: c\n  {}\n", c.kind_yaml));
    EXPECT_TRUE(Contains(e, c.expected)) << c.kind_yaml;
    EXPECT_TRUE(Contains(e, "campaign.yaml:")) << c.kind_yaml;
  }
}

TEST(CriteriaParse, WindowMustBeStartBeforeEndFromZero) {
  const auto error_for = [](const std::string& window) {
    return parse_error(fmt::format("- name: w\n  max_abs_error: {{signal: depth_m, target: 2, window_s: {}, below: 0.5}}\n", window));
  };
  EXPECT_TRUE(Contains(error_for("[60, 40]"), "campaign.yaml:2: 'max_abs_error.window_s': criterion 'w': the window's start (60 s) must be before its end (40 s)"));
  EXPECT_TRUE(Contains(error_for("[40, 40]"), "the window's start (40 s) must be before its end (40 s)"));
  EXPECT_TRUE(Contains(error_for("[-1, 40]"), "the window starts at -1 s, before 0 s"));
  EXPECT_TRUE(Contains(error_for("[40]"), "'max_abs_error.window_s': criterion 'w': expected [start, end] in s"));
  EXPECT_TRUE(Contains(error_for("40"), "expected [start, end] in s"));
  EXPECT_TRUE(Contains(error_for("[a, 40]"), "'max_abs_error.window_s[0]': criterion 'w': expected a number, got 'a'"));
  EXPECT_EQ(error_for("[0, 40]"), "");
}

TEST(CriteriaParse, NumbersMustBeFinite) {
  EXPECT_TRUE(Contains(parse_error("- name: n\n  max_abs: {signal: roll_deg, below: .inf}\n"),
              "campaign.yaml:2: 'max_abs.below': criterion 'n': expected a finite number, got '.inf'"));
  EXPECT_TRUE(Contains(parse_error("- name: n\n  max_abs_error: {signal: depth_m, target: .nan, below: 1}\n"),
              "'max_abs_error.target': criterion 'n': expected a finite number, got '.nan'"));
  EXPECT_TRUE(Contains(parse_error("- name: n\n  max_abs: {signal: roll_deg, window_s: [0, .inf], below: 1}\n"),
              "'max_abs.window_s[1]': criterion 'n': expected a finite number, got '.inf'"));
  EXPECT_TRUE(Contains(parse_error("- name: n\n  event: {event: x, within_s: -1}\n"), "'event.within_s': criterion 'n': -1 s is out of range"));
}

TEST(CriteriaParse, ACriterionMustBeAMapping) {
  EXPECT_TRUE(Contains(parse_error("- program_exit\n"), "campaign.yaml:1: a criterion is a mapping: a name and one kind"));
}

// ---------------------------------------------------------------------------------------------
// max_abs_error, max_abs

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
