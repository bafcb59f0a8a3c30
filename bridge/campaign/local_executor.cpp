#include "local_executor.h"

#include <signal.h>
#include <sys/sysinfo.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "logging/log_text.h"
#include "campaign/campaign_job.h"
#include "campaign/child_process.h"
#include "runtime/terminal_line.h"

namespace lauv::bridge {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Running {
  const CampaignJob* job;
  ChildProcess process;
  int slot;
  Clock::time_point started;
};

std::optional<std::string> verdict_of(const std::string& campaign_dir, const CampaignJob& job) {
  std::ifstream in(job_paths(campaign_dir, job).job_dir + "/verdict.json");
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in).at("verdict").get<std::string>();
  } catch (const std::exception&) {
    return std::nullopt;  // half a file of a killed job: run it again
  }
}

std::string eta_text(double seconds) {
  if (!(seconds >= 0) || seconds > 86400 * 30) return "?";
  if (seconds < 90) return fmt::format("{:.0f} s", seconds);
  if (seconds < 5400) return fmt::format("{:.0f} min", seconds / 60);
  return fmt::format("{:.1f} h", seconds / 3600);
}

}  // namespace

int default_jobs_at_once(const CampaignSpec&) { return std::max(1, get_nprocs()); }

LocalRunResult run_campaign_locally(const std::vector<CampaignJob>& jobs, const LocalRunOptions& options) {
  LocalRunResult result;
  std::vector<const CampaignJob*> todo;
  for (const auto& job : jobs) {
    if (verdict_of(options.campaign_dir, job)) {
      ++result.skipped_done;
      continue;
    }
    todo.push_back(&job);
  }
  fs::create_directories(fs::path(options.campaign_dir) / "logs");
  const int cpus = std::max(1, get_nprocs());
  std::vector<std::unique_ptr<Running>> running;
  std::vector<bool> slot_busy(static_cast<std::size_t>(std::max(1, options.jobs_at_once)), false);
  std::size_t next = 0;
  const auto campaign_start = Clock::now();
  double job_seconds_sum = 0.0;
  auto last_status = Clock::now() - std::chrono::seconds(10);

  auto print_status = [&](bool final_line) {
    if (options.quiet || options.json) return;
    const TerminalStyle style = stderr_style();
    const std::size_t done = result.ran;
    const double mean_s = done > 0 ? job_seconds_sum / static_cast<double>(done) : 0.0;
    const double left = static_cast<double>(todo.size() - done);
    const double eta = done > 0 ? mean_s * left / static_cast<double>(std::max<std::size_t>(1, slot_busy.size())) : -1.0;
    const std::string line =
        fmt::format("campaign: {}/{} done ({} pass, {} fail, {} invalid), {} running, {} earlier, ETA {}", done, todo.size(), result.pass,
                    result.fail, result.invalid, running.size(), result.skipped_done, done > 0 ? eta_text(eta) : "?");
    if (style.in_place) {
      fmt::print(stderr, "\r{}\033[K{}", fit_to_width(line, style.columns), final_line ? "\n" : "");
    } else if (final_line || Clock::now() - last_status >= std::chrono::seconds(10)) {
      fmt::print(stderr, "{}\n", line);
      last_status = Clock::now();
    }
    std::fflush(stderr);
  };

  while ((next < todo.size() || !running.empty())) {
    if (stop_requested()) {
      result.interrupted = true;
      break;
    }
    // Start what the slots hold.
    while (next < todo.size() && running.size() < slot_busy.size()) {
      const CampaignJob& job = *todo[next++];
      int slot = 0;
      while (slot_busy[static_cast<std::size_t>(slot)]) ++slot;
      std::vector<std::string> argv;
      std::vector<std::string> environment;
      if (options.needs_can) {
        // Each CAN job in its own kernel: its own vcan0, whatever the others do on theirs.
        argv = {options.with_vcan, "-i", "vcan0", "--"};
        environment.push_back("LAUV_WITH_VCAN_FORCE_UML=1");
      }
      argv.insert(argv.end(), {options.self_exe, "campaign", "run-job", options.campaign_dir, "--job", job.id});
      std::optional<int> cpu;
      if (options.pin_cpus) cpu = slot % cpus;
      if (cpu) argv.insert(argv.end(), {"--cpu", std::to_string(*cpu)});
      auto r = std::make_unique<Running>(Running{&job, ChildProcess{}, slot, Clock::now()});
      const std::string log = (fs::path(options.campaign_dir) / "logs" / (job.id + ".log")).string();
      if (auto error = r->process.start({argv, "", log, environment, std::nullopt})) {
        fmt::print(stderr, "campaign: cannot start job {}: {}\n", job.id, *error);
        ++result.not_run;
        continue;
      }
      slot_busy[static_cast<std::size_t>(slot)] = true;
      running.push_back(std::move(r));
    }
    // Collect what ended.
    for (auto it = running.begin(); it != running.end();) {
      Running& r = **it;
      if (r.process.running()) {
        ++it;
        continue;
      }
      ++result.ran;
      job_seconds_sum += std::chrono::duration<double>(Clock::now() - r.started).count();
      const std::optional<std::string> verdict = verdict_of(options.campaign_dir, *r.job);
      if (verdict == "pass") ++result.pass;
      else if (verdict == "fail") ++result.fail;
      else ++result.invalid;  // no verdict written: the job runner itself failed (see logs/ID.log)
      if (!verdict) {
        // Its own verdict, so that the report and `status` say what happened.
        nlohmann::ordered_json v{{"id", r.job->id},
                                 {"verdict", "invalid"},
                                 {"reasons", {fmt::format("the job runner ended with status {} before a verdict (see logs/{}.log)",
                                                          r.process.exit_status().value_or(-1), r.job->id)}},
                                 {"criteria", nlohmann::ordered_json::array()}};
        fs::create_directories(job_paths(options.campaign_dir, *r.job).job_dir);
        std::ofstream(job_paths(options.campaign_dir, *r.job).job_dir + "/verdict.json") << json_text(v, 1) << "\n";
      }
      if (options.json)
        fmt::print("{}\n", json_text(nlohmann::ordered_json{
                                {"job", r.job->id}, {"verdict", verdict.value_or("invalid")}, {"done", result.ran}, {"of", todo.size()}}));
      slot_busy[static_cast<std::size_t>(r.slot)] = false;
      it = running.erase(it);
    }
    print_status(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // a job's end is seen within 10 ms
  }
  if (result.interrupted) {
    // Each job runner stops its bridge and program on SIGTERM and leaves no verdict.
    for (auto& r : running) r->process.signal_group(SIGTERM);
    for (auto& r : running) r->process.stop(std::chrono::seconds(40));
    result.not_run += todo.size() - result.ran;
  }
  print_status(true);
  (void)campaign_start;
  return result;
}

}  // namespace lauv::bridge
