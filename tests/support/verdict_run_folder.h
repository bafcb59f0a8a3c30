// What the verdict tests share: small synthetic run folders as the bridge leaves them
// (truth.csv at 100 rows/s, events.jsonl, summary.json), a job that ran well in one, and the
// campaign file's criteria read from YAML text.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "campaign/verdict.h"
#include "config/config_error.h"
#include "test_files.h"

namespace lauv::bridge::verdict_test {

// The project's tests link GoogleTest without gMock: HasSubstr by hand.
inline ::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\"\n  does not contain \"" << part << "\"";
}

inline constexpr const char* kFile = "campaign.yaml";

inline std::vector<Criterion> parse(const std::string& yaml) { return parse_criteria(YAML::Load(yaml), kFile); }

// The message parse_criteria throws for the YAML (empty: none).
inline std::string parse_error(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

struct TruthRow {
  double depth_m = 0.0;
  double roll_deg = 0.0;
  double heading_deg = 0.0;
};

// truth.csv at 100 rows/s, t_sim_s = 0.01 .. duration_s, as the bridge writes it.
inline void write_truth(const std::string& dir, double duration_s, const std::function<TruthRow(double)>& row) {
  std::string text = "t_sim_s,t_wall_s,x_m,y_m,depth_m,roll_deg,pitch_deg,heading_deg,u_m_s,rpm\n";
  const int rows = static_cast<int>(std::lround(duration_s * 100.0));
  text.reserve(static_cast<size_t>(rows) * 80);
  for (int i = 1; i <= rows; ++i) {
    const double t = i * 0.01;
    const TruthRow r = row(t);
    text += fmt::format("{:.3f},{:.6f},0.000,0.000,{:.4f},{:.3f},0.000,{:.3f},1.0000,1200.0\n", t, 1.8e9 + t, r.depth_m, r.roll_deg,
                        r.heading_deg);
  }
  test::write_file(dir + "/truth.csv", text);
}

inline std::string event_line(double t_sim, const std::string& device, const std::string& event, const std::string& detail) {
  return nlohmann::json{{"t_sim", t_sim}, {"t_wall", 1.8e9 + t_sim}, {"device", device}, {"event", event}, {"detail", detail}}.dump() + "\n";
}

inline void write_events(const std::string& dir, const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l;
  test::write_file(dir + "/events.jsonl", text);
}

inline nlohmann::json summary_with_p99(double p99_s) {
  return {{"t_sim_s", 120.0},
          {"steps", 12000},
          {"timing", {{"step_lateness", {{"count", 12000}, {"p50_s", 0.0004}, {"p99_s", p99_s}, {"max_s", 0.016}}}}},
          {"faults", nlohmann::json::array({{{"name", "port-fin-jam"}, {"activations", 2}}})},
          {"bus", {{"tx_dropped", 0}, {"bad_frames", 3}, {"controller_state", "ERROR-ACTIVE"}}}};
}

inline void write_summary(const std::string& dir, const nlohmann::json& summary) { test::write_file(dir + "/summary.json", summary.dump(2)); }

// A run folder of the test's own, and a job that ran and ended well in it.
struct Job {
  // Named after the suite and the test: ctest runs tests side by side.
  std::string dir = test::fresh_test_dir(
      fmt::format("verdict-{}-{}", ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name(), test::current_test_name()));
  JobOutcome outcome;
  Job() {
    outcome.run_dir = dir;
    outcome.started = true;
    outcome.bridge_exit = 0;
    outcome.program_exit = 0;
  }
  Verdict judge(const std::string& yaml) const { return judge_job(parse(yaml), outcome); }
};

// A dive to 2 m by 20 s, held at 2 m +- 0.1 m, with a 1.2 m excursion at 50 s.
inline TruthRow depth_hold(double t) {
  TruthRow r;
  r.depth_m = t < 20.0 ? t / 10.0 : 2.0 + 0.1 * std::sin(t);
  if (std::fabs(t - 50.0) < 0.005) r.depth_m = 3.2;
  r.roll_deg = t > 30.0 && t < 30.1 ? -12.5 : 1.0;
  return r;
}

}  // namespace lauv::bridge::verdict_test
