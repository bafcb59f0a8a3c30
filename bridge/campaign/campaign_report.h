// A campaign's report, from what its jobs left in the campaign folder:
//
//   DIR/campaign.json          {"name", "file", "axes": [NAME, ...], "criteria": [NAME, ...],
//                               "jobs": [{"id", "index", "axes": {NAME: VALUE_TEXT}, "seed", ...}]}
//   DIR/jobs/ID/verdict.json   {"id", "verdict": "pass|fail|invalid", "reasons": [TEXT],
//                               "criteria": [{"name", "applicable", "passed", "timing", "measured"
//                                             (number or null), "unit", "limit", "detail"}],
//                               "axes": {NAME: VALUE_TEXT},
//                               "timing": {"step_lateness_p99_s", "job_wall_s", "overhead_s"},
//                               "trace": {"t_s": [...], "depth_m": [...], "roll_deg": [...],
//                                         "pitch_deg": [...]}}   (at most 400 points, for plots)
//   a job without verdict.json has not run (yet).
//
// Writes DIR/report.json, DIR/report.csv (one row per job: its axes, verdict, every
// criterion's measured value and pass, its timing, the reasons) and DIR/report.html (one
// self-contained file, inline SVG, nothing loaded from elsewhere: the counts, the failures
// first with their reasons, the pass rate per axis value, a pass/fail grid over the first two
// axes with more than one value, depth and roll of the worst jobs, every job).
#pragma once

#include <cstddef>
#include <string>

namespace lauv::bridge {

struct CampaignReportSummary {
  std::size_t jobs = 0;
  std::size_t pass = 0;
  std::size_t fail = 0;
  std::size_t invalid = 0;
  std::size_t not_run = 0;
};

// Throws std::runtime_error naming the file that is missing or does not parse.
CampaignReportSummary write_campaign_report(const std::string& campaign_dir);

}  // namespace lauv::bridge
