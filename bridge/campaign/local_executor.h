// The local executor (`lauv-hil campaign run`): the jobs not yet judged, N at once, each a
// `lauv-hil campaign run-job` child (inside its own User-Mode Linux with its own vcan0 when the
// vehicle has a CAN bus), optionally pinned one per CPU. A progress line on a terminal
// (done/running/failed, ETA), JSON lines with --json; SIGINT/SIGTERM stop every job cleanly
// and the next `run` goes on where this one stopped (a job with a verdict.json is done).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "campaign/campaign_file.h"
#include "campaign/campaign_plan.h"

namespace lauv::bridge {

struct LocalRunOptions {
  std::string campaign_dir;
  std::string self_exe;
  int jobs_at_once = 1;
  bool pin_cpus = false;  // job slot k on CPU k (mod the CPUs there are)
  bool json = false;      // a JSON line per finished job on stdout
  bool quiet = false;
  bool needs_can = false;       // run each job inside tools/with-vcan (its own UML and vcan0)
  std::string with_vcan;        // that script
};

struct LocalRunResult {
  std::size_t ran = 0, pass = 0, fail = 0, invalid = 0, skipped_done = 0, not_run = 0;
  bool interrupted = false;
};

// The default jobs at once: one per CPU for real-time pacing (a job is a bridge and its
// program, each a few % of a core: the rule keeps each job's step lateness p99 within 1.2x of
// one job alone, README "Campaigns"), the CPUs for fast pacing.
int default_jobs_at_once(const CampaignSpec& spec);

LocalRunResult run_campaign_locally(const std::vector<CampaignJob>& jobs, const LocalRunOptions& options);

}  // namespace lauv::bridge
