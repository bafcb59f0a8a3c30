// The jobs of a campaign: the product of its axes (scenario x each sweep x seed), each with an
// id that names its values (`fin-jam_current1_s3`), so a job id fixes its seed and overrides
// whatever order the jobs run in, and `rerun DIR JOB` repeats exactly that job.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "campaign/campaign_file.h"

namespace lauv::bridge {

struct CampaignJob {
  std::string id;
  std::size_t index = 0;     // in plan order (the Slurm array index)
  std::string scenario;      // "none" or as written in the file
  std::string scenario_name; // its stem ("none", "fin-jam")
  long long seed = 1;
  std::vector<std::size_t> sweep_value;  // per sweep, the index of its value
};

std::vector<CampaignJob> plan_campaign(const CampaignSpec& spec);

// The axes' names in column order: scenario, each sweep, seed.
std::vector<std::string> campaign_axes(const CampaignSpec& spec);
// {"scenario": "fin-jam", "current": "[0.3, 0, 0]", "seed": "3"}: every value as text.
nlohmann::ordered_json job_axes_json(const CampaignSpec& spec, const CampaignJob& job);
// The --set overrides of the job's sweeps, KEY=VALUE.
std::vector<std::string> job_sweep_sets(const CampaignSpec& spec, const CampaignJob& job);

// campaign.json: what the report and `status` read (campaign_report.h).
nlohmann::ordered_json campaign_json(const CampaignSpec& spec, const std::vector<CampaignJob>& jobs);

// The job of that id, or that index; nullptr when none.
const CampaignJob* find_job(const std::vector<CampaignJob>& jobs, const std::string& id);

}  // namespace lauv::bridge
