#include "campaign_plan.h"

#include <filesystem>

#include <fmt/format.h>

namespace lauv::bridge {

std::vector<CampaignJob> plan_campaign(const CampaignSpec& spec) {
  std::vector<CampaignJob> jobs;
  std::size_t sweep_combinations = 1;
  for (const auto& s : spec.sweeps) sweep_combinations *= s.values.size();
  for (const std::string& scenario : spec.scenarios) {
    for (std::size_t combination = 0; combination < sweep_combinations; ++combination) {
      for (long long seed : spec.seeds) {
        CampaignJob job;
        job.index = jobs.size();
        job.scenario = scenario;
        job.scenario_name = scenario == "none" ? "none" : std::filesystem::path(scenario).stem().string();
        job.seed = seed;
        job.id = job.scenario_name;
        std::size_t rest = combination;
        for (const auto& s : spec.sweeps) {
          job.sweep_value.push_back(rest % s.values.size());
          rest /= s.values.size();
          // Only a sweep with a choice names the job.
          if (s.values.size() > 1) job.id += fmt::format("_{}{}", s.name, job.sweep_value.back());
        }
        job.id += fmt::format("_s{}", seed);
        jobs.push_back(std::move(job));
      }
    }
  }
  return jobs;
}

std::vector<std::string> campaign_axes(const CampaignSpec& spec) {
  std::vector<std::string> axes{"scenario"};
  for (const auto& s : spec.sweeps) axes.push_back(s.name);
  axes.push_back("seed");
  return axes;
}

nlohmann::ordered_json job_axes_json(const CampaignSpec& spec, const CampaignJob& job) {
  nlohmann::ordered_json axes{{"scenario", job.scenario_name}};
  for (std::size_t i = 0; i < spec.sweeps.size(); ++i) axes[spec.sweeps[i].name] = spec.sweeps[i].values[job.sweep_value[i]];
  axes["seed"] = std::to_string(job.seed);
  return axes;
}

std::vector<std::string> job_sweep_sets(const CampaignSpec& spec, const CampaignJob& job) {
  std::vector<std::string> sets;
  for (std::size_t i = 0; i < spec.sweeps.size(); ++i) sets.push_back(spec.sweeps[i].key + "=" + spec.sweeps[i].values[job.sweep_value[i]]);
  return sets;
}

nlohmann::ordered_json campaign_json(const CampaignSpec& spec, const std::vector<CampaignJob>& jobs) {
  nlohmann::ordered_json criteria = nlohmann::ordered_json::array();
  for (const auto& c : spec.criteria) criteria.push_back(c.name);
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& job : jobs) {
    nlohmann::ordered_json sets = nlohmann::ordered_json::array();
    for (const auto& s : spec.sets) sets.push_back(s);
    for (const auto& s : job_sweep_sets(spec, job)) sets.push_back(s);
    list.push_back({{"id", job.id},
                    {"index", job.index},
                    {"axes", job_axes_json(spec, job)},
                    {"scenario", job.scenario},
                    {"seed", job.seed},
                    {"sets", sets}});
  }
  const char* pacing = spec.pacing == CampaignPacing::kFast ? "fast" : spec.pacing == CampaignPacing::kSpeedup ? "speedup" : "realtime";
  return {{"name", spec.name},
          {"file", spec.file},
          {"bridge", spec.config.empty() ? nlohmann::ordered_json{{"world", spec.world}} : nlohmann::ordered_json{{"config", spec.config}}},
          {"pacing", pacing},
          {"speedup", spec.speedup},
          {"duration_s", spec.duration_s},
          {"timeout_s", spec.job_timeout_s()},
          {"axes", campaign_axes(spec)},
          {"criteria", criteria},
          {"jobs", list}};
}

const CampaignJob* find_job(const std::vector<CampaignJob>& jobs, const std::string& id) {
  for (const auto& j : jobs)
    if (j.id == id) return &j;
  return nullptr;
}

}  // namespace lauv::bridge
