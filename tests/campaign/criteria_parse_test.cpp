// The campaign file's criteria (`verdicts:`) and their errors: file:line, the key, did-you-mean.
#include <gtest/gtest.h>

#include "verdict_run_folder.h"

namespace lauv::bridge {
namespace {

using namespace verdict_test;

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

}  // namespace
}  // namespace lauv::bridge
