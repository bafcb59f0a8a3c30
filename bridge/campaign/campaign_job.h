// One campaign job, start to verdict, in its own folder (DIR/jobs/ID/, emptied first):
// the program under test's files rendered, `lauv-hil run` started with the job's config,
// seed, overrides, scenario, duration and pacing, its own run folder, tty folder and control
// socket; the program started once the bridge answers on its control socket and stopped
// when the bridge's duration ends (or the bridge stopped when the program exits first); then
// the verdicts on what they left, written to verdict.json. `lauv-hil campaign run-job` runs
// this: the local executor's jobs and each Slurm array task alike.
#pragma once

#include <optional>
#include <string>

#include "campaign/campaign_file.h"
#include "campaign/campaign_plan.h"

namespace lauv::bridge {

struct JobRunOptions {
  std::string campaign_dir;
  std::string self_exe;  // this lauv-hil, to start `run`
  std::optional<int> cpu;  // pin the bridge and the program to this CPU
  std::string can_interface = "vcan0";
  bool quiet = true;  // no lines of its own on stderr
};

// The job's folders, as its placeholders name them.
struct JobPaths {
  std::string job_dir, run_dir, tty_dir, control_socket;
};
JobPaths job_paths(const std::string& campaign_dir, const CampaignJob& job);

// Runs it and writes verdict.json; returns the verdict. Stops early (no verdict.json) when
// SIGTERM or SIGINT arrives (stop_requested() turns true): what was started is stopped.
std::optional<VerdictKind> run_campaign_job(const CampaignSpec& spec, const CampaignJob& job, const JobRunOptions& options);

// Installs SIGINT/SIGTERM handlers that only set the flag run_campaign_job polls.
void catch_stop_signals();
bool stop_requested();

}  // namespace lauv::bridge
