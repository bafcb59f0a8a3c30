// The campaign report's cost: write_campaign_report on a synthetic campaign of 1000 judged jobs
// (seed x scenario x mission; each verdict.json with 5 criteria and a 400-point trace, ~40 kB),
// written once into $TMPDIR (default /tmp)/lauv-bench-campaign-report. Reads every verdict.json
// and writes report.json, report.csv and report.html each iteration. Goal: < 5 s.
// Run: build/bin/lauv-bench-campaign-report [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "campaign/campaign_report.h"

namespace {

constexpr int kJobs = 1000;
constexpr int kTracePoints = 400;
const char* const kScenarios[] = {"none", "fin-jam", "depth-spike", "thruster-loss", "gps-dropout"};

void write_text(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

nlohmann::json criterion(const char* name, bool passed, double measured, const char* unit, const char* limit) {
  return {{"name", name},         {"applicable", true}, {"passed", passed},
          {"timing", false},      {"measured", measured}, {"unit", unit},
          {"limit", limit},       {"detail", fmt::format("{} = {:.3f} {}", name, measured, unit)}};
}

nlohmann::json job_verdict(const std::string& id, int i) {
  const bool fails = i % 9 == 4, invalid = i % 37 == 5;
  nlohmann::json t = nlohmann::json::array(), depth = nlohmann::json::array(), roll = nlohmann::json::array(),
                 pitch = nlohmann::json::array();
  for (int k = 0; k < kTracePoints; ++k) {
    const double ts = 0.15 * k;
    t.push_back(ts);
    depth.push_back(2.0 * (1 - std::exp(-ts / 8)) + 0.05 * std::sin(ts * (1 + i % 5)));
    roll.push_back(8.0 * std::sin(ts / 2 + i) * std::exp(-ts / 40));
    pitch.push_back(2.0 * std::cos(ts / 3));
  }
  const double depth_err = fails ? 0.8 + 0.001 * i : 0.1 + 0.0001 * i;
  nlohmann::json criteria = {criterion("depth_hold", depth_err < 0.5, depth_err, "m", "< 0.5"),
                             criterion("max_roll", true, 10.0 + i % 13, "deg", "< 25"),
                             criterion("exit_ok", true, 0, "", "== 0"),
                             criterion("fault_reported", true, 1.5 + 0.01 * (i % 50), "s", "within 5 s"),
                             criterion("bridge_timing", !invalid, invalid ? 0.0071 : 0.0009, "s", "< 0.005")};
  nlohmann::json reasons = nlohmann::json::array();
  if (fails) reasons.push_back(criteria[0]["detail"]);
  if (invalid) reasons.push_back(criteria[4]["detail"]);
  return {{"id", id},
          {"verdict", invalid ? "invalid" : fails ? "fail" : "pass"},
          {"reasons", reasons},
          {"criteria", criteria},
          {"axes", nlohmann::json::object()},
          {"timing", {{"step_lateness_p99_s", 0.0008 + 1e-6 * i}, {"job_wall_s", 60.0 + 0.01 * i}, {"overhead_s", 1.2}}},
          {"trace", {{"t_s", t}, {"depth_m", depth}, {"roll_deg", roll}, {"pitch_deg", pitch}}}};
}

std::string make_campaign() {
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir = std::string(tmp != nullptr ? tmp : "/tmp") + "/lauv-bench-campaign-report";
  std::filesystem::remove_all(dir);
  nlohmann::json jobs = nlohmann::json::array();
  for (int i = 0; i < kJobs; ++i) {
    const std::string id = fmt::format("job-{:04d}", i);
    const nlohmann::json axes = {{"mission", i % 2 == 0 ? "dive" : "survey"},
                                 {"scenario", kScenarios[(i / 2) % 5]},
                                 {"seed", std::to_string(i / 10 + 1)}};
    jobs.push_back({{"id", id}, {"index", i}, {"axes", axes}, {"seed", i / 10 + 1}});
    std::filesystem::create_directories(dir + "/jobs/" + id);
    nlohmann::json verdict = job_verdict(id, i);
    verdict["axes"] = axes;
    write_text(dir + "/jobs/" + id + "/verdict.json", verdict.dump());
  }
  const nlohmann::json campaign = {{"name", "bench"},
                                   {"file", "bench.yaml"},
                                   {"axes", {"mission", "scenario", "seed"}},
                                   {"criteria", {"depth_hold", "max_roll", "exit_ok", "fault_reported", "bridge_timing"}},
                                   {"jobs", jobs}};
  write_text(dir + "/campaign.json", campaign.dump());
  return dir;
}

void BM_CampaignReport1000Jobs(benchmark::State& state) {
  static const std::string dir = make_campaign();  // once, not timed
  std::size_t jobs = 0;
  for (auto _ : state) jobs = lauv::bridge::write_campaign_report(dir).jobs;
  state.counters["jobs"] = static_cast<double>(jobs);
  state.counters["html_MB"] = static_cast<double>(std::filesystem::file_size(dir + "/report.html")) / 1e6;
}
BENCHMARK(BM_CampaignReport1000Jobs)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
