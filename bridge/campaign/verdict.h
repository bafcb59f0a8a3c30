// A campaign job's verdict: named criteria evaluated after the job from what it left (the
// bridge's truth.csv, events.jsonl, summary.json; the program under test's exit status). A job
// is `pass`, `fail` (every failed criterion with its measured value) or `invalid`: it could not
// start, the bridge failed, or the bridge missed its own timing budget (a run that lost real
// time is no verdict on the on-board software).
//
// In a campaign file (`verdicts:`), one mapping per criterion: `name` and exactly one kind:
//   program_exit: 0                          the program under test exited with this status
//   max_abs_error: {signal: depth_m, target: 2.0, window_s: [40, 60], below: 0.5}
//                                            max |signal - target| over the window (truth.csv)
//   max_abs: {signal: roll_deg, below: 25}   max |signal| (window_s optional: the whole run)
//   summary: {key: bad_frames, max: 0}       a number in summary.json (dotted path; max, min or equals)
//   event: {event: fault_on, after_fault: port-fin-jam, within_s: 5, device: faults, detail_contains: x}
//                                            that event within within_s of the fault's start
//                                            (not applicable in a job without that fault)
//   timing: {step_lateness_p99_below_s: 0.005}   the bridge's own budget: failing it is `invalid`
// Signals are truth.csv's columns (t_sim_s, depth_m, roll_deg, pitch_deg, heading_deg (errors
// wrap at 360), u_m_s, x_m, y_m, rpm, ...).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

namespace lauv::bridge {

enum class CriterionKind { kProgramExit, kMaxAbsError, kMaxAbs, kSummary, kEvent, kTiming };

struct Criterion {
  std::string name;
  CriterionKind kind = CriterionKind::kProgramExit;
  int line = 0;  // in the campaign file
  // program_exit
  int exit_status = 0;
  // max_abs_error, max_abs
  std::string signal;
  double target = 0.0;
  std::optional<double> window_start_s, window_end_s;
  double below = 0.0;
  // summary
  std::string key;
  std::optional<double> max, min, equals;
  // event
  std::string event, device, detail_contains, after_fault;
  double within_s = 0.0;
  // timing
  double step_lateness_p99_below_s = 0.0;
};

// Reads `verdicts:` (a list); ConfigError naming the file, line and key (did-you-mean for
// unknown keys and kinds, a duplicate name, a window that is not [start, end] with start < end).
std::vector<Criterion> parse_criteria(const YAML::Node& list, const std::string& file);

struct CriterionResult {
  std::string name;
  bool applicable = true;  // false: skipped (an event after a fault the job does not have)
  bool passed = false;
  bool timing = false;     // a timing criterion: failing it makes the job invalid
  std::optional<double> measured;  // the value compared (none: nothing to measure, e.g. no such event)
  std::string unit;
  std::string limit;       // "< 0.5", "== 0", "within 5 s"
  std::string detail;      // why, in words: "max |depth_m - 2| over [40, 60] s = 1.23 m"
};

// What a job left, where the verdict is read from.
struct JobOutcome {
  std::string run_dir;              // the bridge's run folder (truth.csv, events.jsonl, summary.json)
  bool started = false;             // the bridge came up and the program was started
  std::string start_error;          // why not
  std::optional<int> bridge_exit;   // lauv-hil run's exit status (none: killed, see detail)
  std::optional<int> program_exit;  // the program's (negative: killed by that signal; none: no program)
  bool program_stopped_by_campaign = false;  // still running at the end: stopped with SIGTERM
  bool timed_out = false;           // the job passed its timeout
  std::optional<double> timeout_s;  // that timeout, for the reason ("timed out after 600 s")
};

enum class VerdictKind { kPass, kFail, kInvalid };
const char* to_string(VerdictKind v);

struct Verdict {
  VerdictKind kind = VerdictKind::kInvalid;
  std::vector<std::string> reasons;  // fail/invalid: each failed criterion's detail, or why invalid
  std::vector<CriterionResult> criteria;
};

// Every criterion on what the job left; never throws (an unreadable log makes the job
// invalid, naming the file).
Verdict judge_job(const std::vector<Criterion>& criteria, const JobOutcome& outcome);

nlohmann::ordered_json verdict_json(const Verdict& verdict);

}  // namespace lauv::bridge
