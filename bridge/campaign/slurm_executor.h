// The Slurm executor (`lauv-hil campaign submit`): one sbatch array script, one array task per
// job (`lauv-hil campaign run-job DIR --index $SLURM_ARRAY_TASK_ID`, inside tools/with-vcan
// for a vehicle with a CAN bus), submitted with sbatch; `status` reads what the tasks left
// (their verdict.json) and squeue's view of the array. The campaign folder must be on a path
// every node sees; the report is made from it as for a local run.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "campaign/campaign_plan.h"

namespace lauv::bridge {

struct SlurmSubmitOptions {
  std::string campaign_dir;  // absolute
  std::string self_exe;
  std::string partition;     // empty: the default
  int max_at_once = 0;       // 0: no limit
  int cpus_per_task = 1;
  bool needs_can = false;
  std::string with_vcan;
  double job_timeout_s = 0.0;  // each task's --time
};

// The sbatch script for these jobs (DIR/slurm/campaign.sbatch).
std::string sbatch_script(const std::vector<CampaignJob>& jobs, const SlurmSubmitOptions& options);
// Writes the script, runs sbatch --parsable, records DIR/slurm/submitted.json; returns the
// array's job id. Throws std::runtime_error with sbatch's own message.
std::string submit_to_slurm(const std::vector<CampaignJob>& jobs, const SlurmSubmitOptions& options);

struct CampaignStatus {
  std::size_t jobs = 0, pass = 0, fail = 0, invalid = 0, not_run = 0;
  std::string slurm_job;      // the array's id, when submitted
  std::string slurm_summary;  // "3 RUNNING, 5 PENDING, 2 COMPLETED" from squeue; "not in squeue" once it forgot them
  std::size_t slurm_active = 0;  // tasks pending or running
};

CampaignStatus campaign_status(const std::string& campaign_dir);
nlohmann::ordered_json campaign_status_json(const CampaignStatus& status);

}  // namespace lauv::bridge
