#include "campaign_command.h"

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include <fmt/format.h>

#include "logging/log_text.h"
#include "campaign/campaign_file.h"
#include "campaign/campaign_job.h"
#include "campaign/campaign_plan.h"
#include "campaign/campaign_report.h"
#include "campaign/local_executor.h"
#include "campaign/slurm_executor.h"
#include "config/bridge_config.h"
#include "config/data_paths.h"
#include "config/world_config.h"
#include "runtime/exit_status.h"

namespace lauv::bridge {
namespace {

namespace fs = std::filesystem;

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("lauv-hil") : p.string();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A campaign file given by NAME is config/campaigns/NAME.yaml, searched like the other shipped files.
std::string resolve_campaign_argument(const std::string& given) {
  std::error_code ec;
  if (fs::is_regular_file(given, ec)) return fs::absolute(given).string();
  const std::string stem = fs::path(given).extension() == ".yaml" ? given : given + ".yaml";
  if (given.find('/') == std::string::npos)
    if (auto found = find_data_file("config/campaigns/" + stem)) return fs::absolute(*found).string();
  return given;  // the loader names it
}

// Does the vehicle (or any vehicle of the world) have a CAN bus? Then each job runs in its own UML.
bool campaign_needs_can(const CampaignSpec& spec) {
  const auto has_can = [](const BridgeConfig& c) { return c.devices_on != DevicesOn::kSerial; };
  std::vector<ConfigOverride> overrides;
  for (const auto& s : spec.sets) overrides.push_back(parse_override(s));
  if (!spec.config.empty()) return has_can(load_bridge_config(resolve_config_argument(spec.config), overrides));
  const WorldConfig world = load_world_config(resolve_world_argument(spec.world), overrides);
  for (const auto& v : world.vehicles)
    if (has_can(v.config)) return true;
  return false;
}

// The campaign folder for FILE: a new one is made; one holding this same campaign is resumed;
// one holding another is refused.
void prepare_campaign_dir(const CampaignSpec& spec, const std::vector<CampaignJob>& jobs, const std::string& dir) {
  const fs::path copy = fs::path(dir) / "campaign.yaml";
  std::error_code ec;
  if (fs::exists(copy, ec)) {
    if (read_text(copy.string()) != spec.text)
      throw std::runtime_error(fmt::format("{} holds another campaign (its campaign.yaml differs from {}): give another --dir, "
                                           "or remove it",
                                           dir, spec.file));
  }
  fs::create_directories(fs::path(dir) / "jobs");
  std::ofstream(copy) << spec.text;
  std::ofstream(fs::path(dir) / "campaign.json") << json_text(campaign_json(spec, jobs), 1) << "\n";
}

// The campaign of a folder: its campaign.json names the file, which must still read as the copy.
CampaignSpec campaign_of_dir(const std::string& dir) {
  const std::string json_path = (fs::path(dir) / "campaign.json").string();
  std::ifstream in(json_path);
  if (!in) throw std::runtime_error(fmt::format("{} is not a campaign folder (no campaign.json)", dir));
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("file")) throw std::runtime_error(json_path + " does not read as a campaign");
  CampaignSpec spec = load_campaign_file(j["file"].get<std::string>());
  if (spec.text != read_text((fs::path(dir) / "campaign.yaml").string()))
    throw std::runtime_error(fmt::format("{} changed since this campaign was planned (its copy is {}/campaign.yaml)", spec.file, dir));
  return spec;
}

void print_plan(const CampaignSpec& spec, const std::vector<CampaignJob>& jobs, bool json) {
  if (json) {
    fmt::print("{}\n", json_text(campaign_json(spec, jobs), 1));
    return;
  }
  const auto axes = campaign_axes(spec);
  fmt::print("campaign {}: {} jobs ({}), {} s each, {}\n", spec.name, jobs.size(), fmt::join(axes, " x "), spec.duration_s,
             spec.pacing == CampaignPacing::kFast      ? "fast"
             : spec.pacing == CampaignPacing::kSpeedup ? fmt::format("{:g}x real time", spec.speedup)
                                                       : "real time");
  for (const auto& job : jobs) {
    std::string values;
    const nlohmann::ordered_json axes_values = job_axes_json(spec, job);
    for (const auto& [k, v] : axes_values.items()) values += fmt::format("  {}={}", k, v.get<std::string>());
    fmt::print("{:>5}  {:<40}{}\n", job.index, job.id, values);
  }
}

int exit_for(const CampaignReportSummary& s) { return s.fail + s.invalid + s.not_run == 0 ? kExitOk : kExitRuntimeError; }

void print_report_summary(const std::string& dir, const CampaignReportSummary& s) {
  fmt::print("campaign {}: {} jobs: {} pass, {} fail, {} invalid, {} not run\n", dir, s.jobs, s.pass, s.fail, s.invalid, s.not_run);
  fmt::print("report: {0}/report.html ({0}/report.json, {0}/report.csv)\n", dir);
}

}  // namespace

void add_campaign_command(CLI::App& app, int& exit_code) {
  CLI::App* cmd = app.add_subcommand("campaign", "Fly the on-board software across missions x faults x seeds, judge each job, report");
  cmd->require_subcommand(1);
  cmd->footer("Campaign files: config/campaigns/ (README \"Campaigns\"). Exit status: 0 every job passed, 1 a job failed, was "
              "invalid or did not run, 2 a bad campaign file or arguments.");

  struct Options {
    std::string file, dir, job, partition;
    int jobs = 0, index = -1, max_at_once = 0, cpus_per_task = 1;
    std::optional<int> cpu;
    bool json = false, pin = false, quiet = false;
  };
  auto opt = std::make_shared<Options>();

  CLI::App* plan = cmd->add_subcommand("plan", "List the campaign's jobs and their ids");
  plan->add_option("FILE", opt->file, "campaign file, or NAME for config/campaigns/NAME.yaml")->required();
  plan->add_flag("--json", opt->json, "the plan as JSON (campaign.json)");
  plan->callback([opt] {
    const CampaignSpec spec = load_campaign_file(resolve_campaign_argument(opt->file));
    print_plan(spec, plan_campaign(spec), opt->json);
  });

  CLI::App* run = cmd->add_subcommand("run", "Run the jobs here, N at once; a second run goes on where the first stopped");
  run->add_option("FILE", opt->file, "campaign file, or NAME for config/campaigns/NAME.yaml")->required();
  run->add_option("--dir", opt->dir, "campaign folder (default campaigns/NAME)");
  run->add_option("--jobs", opt->jobs, "jobs at once (default: the file's jobs_at_once, else one per CPU)")->check(CLI::Range(1, 1024));
  run->add_flag("--pin-cpus", opt->pin, "pin each job's bridge and program to one CPU (job slot k on CPU k)");
  run->add_flag("--json", opt->json, "a JSON line per finished job on stdout, no progress line");
  run->add_flag("--quiet", opt->quiet, "no progress line");
  run->callback([opt, &exit_code] {
    const CampaignSpec spec = load_campaign_file(resolve_campaign_argument(opt->file));
    const std::vector<CampaignJob> jobs = plan_campaign(spec);
    const std::string dir = opt->dir.empty() ? "campaigns/" + spec.name : opt->dir;
    prepare_campaign_dir(spec, jobs, dir);
    LocalRunOptions local;
    local.campaign_dir = fs::absolute(dir).string();
    local.self_exe = self_exe();
    local.jobs_at_once = opt->jobs > 0 ? opt->jobs : spec.jobs_at_once.value_or(default_jobs_at_once(spec));
    local.pin_cpus = opt->pin;
    local.json = opt->json;
    local.quiet = opt->quiet;
    local.needs_can = campaign_needs_can(spec);
    local.with_vcan = tool_command("with-vcan");
    catch_stop_signals();
    const LocalRunResult r = run_campaign_locally(jobs, local);
    const CampaignReportSummary summary = write_campaign_report(dir);
    if (!opt->json) print_report_summary(dir, summary);
    if (r.interrupted) {
      fmt::print(stderr, "campaign: stopped; `lauv-hil campaign run {} --dir {}` goes on with the {} jobs left\n", opt->file, dir,
                 summary.not_run);
      exit_code = kExitRuntimeError;
      return;
    }
    exit_code = exit_for(summary);
  });

  CLI::App* submit = cmd->add_subcommand("submit", "Submit the jobs to Slurm as one sbatch array (the folder on a shared path)");
  submit->add_option("FILE", opt->file, "campaign file, or NAME for config/campaigns/NAME.yaml")->required();
  submit->add_option("--dir", opt->dir, "campaign folder, on a path every node sees (default campaigns/NAME)");
  submit->add_option("--partition", opt->partition, "Slurm partition (default: the cluster's default)");
  submit->add_option("--max-at-once", opt->max_at_once, "array tasks running at once (sbatch --array=...%N; default no limit)")
      ->check(CLI::Range(1, 100000));
  submit->add_option("--cpus-per-task", opt->cpus_per_task, "CPUs per job (default 1)")->check(CLI::Range(1, 256));
  submit->callback([opt] {
    const CampaignSpec spec = load_campaign_file(resolve_campaign_argument(opt->file));
    const std::vector<CampaignJob> jobs = plan_campaign(spec);
    const std::string dir = fs::absolute(opt->dir.empty() ? "campaigns/" + spec.name : opt->dir).string();
    prepare_campaign_dir(spec, jobs, dir);
    SlurmSubmitOptions s;
    s.campaign_dir = dir;
    s.self_exe = self_exe();
    s.partition = opt->partition;
    s.max_at_once = opt->max_at_once;
    s.cpus_per_task = opt->cpus_per_task;
    s.needs_can = campaign_needs_can(spec);
    s.with_vcan = tool_command("with-vcan");
    s.job_timeout_s = spec.job_timeout_s();
    const std::string id = submit_to_slurm(jobs, s);
    fmt::print("campaign {}: {} jobs submitted to Slurm as array job {} ({}/slurm/)\n", spec.name, jobs.size(), id, dir);
    fmt::print("follow it: lauv-hil campaign status {}\n", dir);
  });

  CLI::App* status = cmd->add_subcommand("status", "What the jobs of a campaign folder have done (and Slurm's view of them)");
  status->add_option("DIR", opt->dir, "campaign folder")->required();
  status->add_flag("--json", opt->json, "as JSON");
  status->callback([opt, &exit_code] {
    const CampaignStatus s = campaign_status(opt->dir);
    if (opt->json) {
      fmt::print("{}\n", json_text(campaign_status_json(s), 1));
    } else {
      fmt::print("campaign {}: {} jobs: {} pass, {} fail, {} invalid, {} not run{}\n", opt->dir, s.jobs, s.pass, s.fail, s.invalid,
                 s.not_run, s.slurm_job.empty() ? "" : fmt::format(" (Slurm array {}: {})", s.slurm_job, s.slurm_summary));
    }
    exit_code = s.fail + s.invalid + s.not_run == 0 ? kExitOk : kExitRuntimeError;
  });

  CLI::App* report = cmd->add_subcommand("report", "Write report.json, report.csv and report.html from what the jobs left");
  report->add_option("DIR", opt->dir, "campaign folder")->required();
  report->callback([opt, &exit_code] {
    const CampaignReportSummary s = write_campaign_report(opt->dir);
    print_report_summary(opt->dir, s);
    exit_code = exit_for(s);
  });

  CLI::App* rerun = cmd->add_subcommand("rerun", "Run one job of a campaign folder again (its seed and overrides fixed by its id)");
  rerun->add_option("DIR", opt->dir, "campaign folder")->required();
  rerun->add_option("JOB", opt->job, "job id (lauv-hil campaign plan FILE)")->required();
  rerun->callback([opt, &exit_code] {
    const CampaignSpec spec = campaign_of_dir(opt->dir);
    const std::vector<CampaignJob> jobs = plan_campaign(spec);
    const CampaignJob* job = find_job(jobs, opt->job);
    if (job == nullptr) throw CLI::ValidationError("JOB", fmt::format("no job '{}' in {} (lauv-hil campaign plan {})", opt->job, opt->dir, spec.file));
    std::error_code ec;
    fs::remove(job_paths(fs::absolute(opt->dir).string(), *job).job_dir + "/verdict.json", ec);
    LocalRunOptions local;
    local.campaign_dir = fs::absolute(opt->dir).string();
    local.self_exe = self_exe();
    local.jobs_at_once = 1;
    local.quiet = true;
    local.needs_can = campaign_needs_can(spec);
    local.with_vcan = tool_command("with-vcan");
    catch_stop_signals();
    run_campaign_locally({*job}, local);
    const CampaignReportSummary summary = write_campaign_report(opt->dir);
    std::ifstream in(job_paths(local.campaign_dir, *job).job_dir + "/verdict.json");
    const nlohmann::json v = nlohmann::json::parse(in, nullptr, false);
    const std::string verdict = v.is_object() ? v.value("verdict", "invalid") : "invalid";
    fmt::print("{}: {}\n", job->id, verdict);
    if (v.is_object() && v.contains("reasons"))
      for (const auto& r : v["reasons"]) fmt::print("  {}\n", r.get<std::string>());
    (void)summary;
    exit_code = verdict == "pass" ? kExitOk : kExitRuntimeError;
  });

  CLI::App* run_job = cmd->add_subcommand("run-job", "Run one job and write its verdict (what run and each Slurm task start)");
  run_job->add_option("DIR", opt->dir, "campaign folder")->required();
  auto* by_id = run_job->add_option("--job", opt->job, "job id");
  auto* by_index = run_job->add_option("--index", opt->index, "job index (a Slurm array task's SLURM_ARRAY_TASK_ID)")->check(CLI::NonNegativeNumber);
  by_id->excludes(by_index);
  run_job->add_option("--cpu", opt->cpu, "pin the job's bridge and program to this CPU")->check(CLI::Range(0, 1023));
  run_job->callback([opt, &exit_code] {
    const CampaignSpec spec = campaign_of_dir(opt->dir);
    const std::vector<CampaignJob> jobs = plan_campaign(spec);
    const CampaignJob* job = nullptr;
    if (!opt->job.empty()) job = find_job(jobs, opt->job);
    else if (opt->index >= 0 && static_cast<std::size_t>(opt->index) < jobs.size()) job = &jobs[static_cast<std::size_t>(opt->index)];
    if (job == nullptr) throw CLI::ValidationError("--job/--index", fmt::format("no such job in {} ({} jobs)", opt->dir, jobs.size()));
    JobRunOptions o;
    o.campaign_dir = fs::absolute(opt->dir).string();
    o.self_exe = self_exe();
    o.cpu = opt->cpu;
    catch_stop_signals();
    const auto verdict = run_campaign_job(spec, *job, o);
    if (!verdict) {
      exit_code = kExitRuntimeError;
      return;
    }
    fmt::print("{}: {}\n", job->id, to_string(*verdict));
    exit_code = kExitOk;  // a verdict was written, whatever it says
  });
}

}  // namespace lauv::bridge
