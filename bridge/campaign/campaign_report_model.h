// The campaign report's model: campaign.json and every job's verdict.json read once, what the
// three report files are written from (campaign_report.cpp: reading, report.json, report.csv;
// campaign_report_html.cpp: report.html). Internal to the report.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace lauv::bridge::campaign_report {

enum class JobState { kPass, kFail, kInvalid, kNotRun };
const char* state_name(JobState state);  // "pass", "fail", "invalid", "not_run"

struct CriterionCell {
  std::string name;
  bool applicable = true;
  bool passed = false;
  std::optional<double> measured;
  std::string unit, limit, detail;
};

struct JobTiming {
  std::optional<double> step_lateness_p99_s, job_wall_s, overhead_s;
};

// For the plots; a null point is NaN (a gap in the line).
struct JobTrace {
  std::vector<double> t_s, depth_m, roll_deg;
};

struct JobRecord {
  std::string id;
  std::size_t index = 0;                 // in campaign.json's job order
  std::vector<std::string> axis_values;  // in the campaign's axis order
  JobState state = JobState::kNotRun;
  std::vector<std::string> reasons;
  std::vector<CriterionCell> criteria;   // as verdict.json lists them
  JobTiming timing;
  JobTrace trace;

  const CriterionCell* criterion(const std::string& name) const;
  std::size_t failed_criteria() const;
};

struct Tally {
  std::size_t jobs = 0, pass = 0, fail = 0, invalid = 0, not_run = 0;
  void add(JobState state);
  std::size_t ran() const { return pass + fail + invalid; }
  std::optional<double> pass_rate() const;  // of the jobs that ran; none when none ran
};

struct AxisValueTally {
  std::string value;
  Tally tally;
};

struct AxisSummary {
  std::string name;
  std::vector<AxisValueTally> values;  // in order of first appearance in campaign.json
};

struct CampaignData {
  std::string name;
  std::vector<std::string> axes, criteria;
  std::vector<JobRecord> jobs;  // campaign.json's order
  Tally totals;
  std::vector<AxisSummary> by_axis;
};

// Every job, fail then invalid then pass then not run; campaign order within each.
std::vector<const JobRecord*> failures_first(const CampaignData& data);

// The page's number formats (tests/campaign/test_campaign_report_browser.py mirrors them):
// a measured value to 4 significant digits (printf %.4g; no exponent from 1e4 up to 1e15: %.0f),
// lateness in ms with 3 decimals, job wall time with 1, overhead with 2, rates as % with 1.
std::string format_measured(double value);
std::string format_fixed(double value, int decimals);
std::string format_percent(double fraction);

std::string render_html(const CampaignData& data);

}  // namespace lauv::bridge::campaign_report
