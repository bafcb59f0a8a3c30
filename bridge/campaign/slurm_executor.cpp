#include "slurm_executor.h"

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "logging/log_text.h"
#include "campaign/campaign_job.h"

namespace lauv::bridge {
namespace {

namespace fs = std::filesystem;

// A word for a shell script, quoted.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct CommandOutput {
  int status = -1;
  std::string text;  // stdout and stderr
};

CommandOutput run_command(const std::string& command_line) {
  CommandOutput out;
  FILE* pipe = ::popen((command_line + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.text.append(buffer, n);
  const int status = ::pclose(pipe);
  out.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

std::string slurm_time(double seconds) {
  const long total = static_cast<long>(std::ceil(std::max(60.0, seconds)));
  return fmt::format("{}:{:02}:{:02}", total / 3600, (total / 60) % 60, total % 60);
}

}  // namespace

std::string sbatch_script(const std::vector<CampaignJob>& jobs, const SlurmSubmitOptions& o) {
  const std::string dir = o.campaign_dir;
  std::string s = "#!/bin/bash\n";
  s += fmt::format("#SBATCH --job-name=lauv-campaign-{}\n", fs::path(dir).filename().string());
  s += fmt::format("#SBATCH --array=0-{}{}\n", jobs.empty() ? 0 : jobs.size() - 1, o.max_at_once > 0 ? fmt::format("%{}", o.max_at_once) : "");
  s += fmt::format("#SBATCH --cpus-per-task={}\n", o.cpus_per_task);
  s += "#SBATCH --ntasks=1\n";
  s += fmt::format("#SBATCH --time={}\n", slurm_time(o.job_timeout_s + 120.0));
  s += fmt::format("#SBATCH --output={}/slurm/task-%a.out\n", dir);
  if (!o.partition.empty()) s += fmt::format("#SBATCH --partition={}\n", o.partition);
  s += "# One campaign job per array task: lauv-hil campaign run-job writes jobs/ID/verdict.json.\n";
  s += "set -euo pipefail\n";
  std::string command = fmt::format("{} campaign run-job {} --index \"$SLURM_ARRAY_TASK_ID\"", shell_quote(o.self_exe), shell_quote(dir));
  if (o.needs_can) command = fmt::format("LAUV_WITH_VCAN_FORCE_UML=1 {} -i vcan0 -- {}", shell_quote(o.with_vcan), command);
  s += "exec " + command + "\n";
  return s;
}

std::string submit_to_slurm(const std::vector<CampaignJob>& jobs, const SlurmSubmitOptions& o) {
  if (jobs.empty()) throw std::runtime_error("the campaign has no jobs");
  const fs::path slurm_dir = fs::path(o.campaign_dir) / "slurm";
  fs::create_directories(slurm_dir);
  const std::string script = (slurm_dir / "campaign.sbatch").string();
  std::ofstream(script) << sbatch_script(jobs, o);
  ::chmod(script.c_str(), 0755);
  const CommandOutput out = run_command("sbatch --parsable " + shell_quote(script));
  std::string id = out.text.substr(0, out.text.find_first_of(";\n"));
  if (out.status != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw std::runtime_error(fmt::format("sbatch failed (status {}): {}", out.status, out.text.empty() ? "no output" : out.text));
  std::ofstream(slurm_dir / "submitted.json") << json_text(nlohmann::ordered_json{{"job_id", id}, {"jobs", jobs.size()}, {"script", script}}, 1)
                                              << "\n";
  return id;
}

CampaignStatus campaign_status(const std::string& dir) {
  CampaignStatus s;
  std::ifstream in(fs::path(dir) / "campaign.json");
  if (!in) throw std::runtime_error(fmt::format("{} is not a campaign folder (no campaign.json)", dir));
  const nlohmann::json campaign = nlohmann::json::parse(in, nullptr, false);
  if (campaign.is_discarded() || !campaign.contains("jobs")) throw std::runtime_error(dir + "/campaign.json does not read as a campaign");
  for (const auto& job : campaign["jobs"]) {
    ++s.jobs;
    std::ifstream v(fs::path(dir) / "jobs" / job["id"].get<std::string>() / "verdict.json");
    const nlohmann::json verdict = v ? nlohmann::json::parse(v, nullptr, false) : nlohmann::json();
    const std::string kind = verdict.is_object() ? verdict.value("verdict", "") : "";
    if (kind == "pass") ++s.pass;
    else if (kind == "fail") ++s.fail;
    else if (kind == "invalid") ++s.invalid;
    else ++s.not_run;
  }
  std::ifstream submitted(fs::path(dir) / "slurm" / "submitted.json");
  if (submitted) {
    const nlohmann::json j = nlohmann::json::parse(submitted, nullptr, false);
    if (j.is_object() && j.contains("job_id")) s.slurm_job = j["job_id"].get<std::string>();
  }
  if (!s.slurm_job.empty()) {
    // One line per array task (-r: tasks, not the array's summary; -t all: finished ones too,
    // while slurmctld keeps them, MinJobAge).
    const CommandOutput q = run_command(fmt::format("squeue -h -r -t all -j {} -o '%i %T'", s.slurm_job));
    if (q.status != 0) {
      s.slurm_summary = q.text.find("Invalid job id") != std::string::npos ? "not in squeue (ended)" : "squeue failed: " + q.text;
    } else {
      std::map<std::string, int> states;
      std::istringstream lines(q.text);
      std::string id, state;
      while (lines >> id >> state) {
        ++states[state];
        if (state == "PENDING" || state == "RUNNING" || state == "CONFIGURING" || state == "COMPLETING" || state == "SUSPENDED")
          ++s.slurm_active;
      }
      for (const auto& [name, n] : states) s.slurm_summary += fmt::format("{}{} {}", s.slurm_summary.empty() ? "" : ", ", n, name);
      if (states.empty()) s.slurm_summary = "not in squeue (ended)";
    }
  }
  return s;
}

nlohmann::ordered_json campaign_status_json(const CampaignStatus& s) {
  nlohmann::ordered_json j{{"jobs", s.jobs}, {"pass", s.pass}, {"fail", s.fail}, {"invalid", s.invalid}, {"not_run", s.not_run}};
  if (!s.slurm_job.empty()) j["slurm"] = {{"job_id", s.slurm_job}, {"active_tasks", s.slurm_active}, {"summary", s.slurm_summary}};
  return j;
}

}  // namespace lauv::bridge
