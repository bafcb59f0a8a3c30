// lauv-hil jitter on a real capture: a 12-s real-time run of the bridge with its CAN devices
// on vcan0 (through tools/with-vcan), then the jitter report of the run's can.log against the
// DBC cycle times, and of the run's own timing file.
#include <gtest/gtest.h>

#include <algorithm>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dbc.h"
#include "run_command.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

constexpr double kRunDurationS = 12.0;

TEST(JitterEndToEnd, EveryPeriodicMessageOfARealRunAtItsDbcCycleTime) {
  const std::string dir = ::testing::TempDir() + "/lauv-e2e-jitter";
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const auto run = run_command(fmt::format("{} run --config {} --can vcan0 --realtime --duration {} --quiet --log-dir {}/run",
                                           binary_path("lauv-hil"), source_path("config/lauv.yaml"), kRunDurationS, dir));
  ASSERT_EQ(run.exit_code, 0) << run.err;

  const std::string dbc_path = source_path("can-defs/lauv.dbc");
  const auto r = run_command(fmt::format("{} jitter {}/run/can.log --dbc {} --json", binary_path("lauv-hil"), dir, dbc_path));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["capture"]["bad_lines"], 0);
  EXPECT_GT(report["capture"]["duration_s"].get<double>(), kRunDurationS - 2.0);

  const auto dbc = can::Database::load_file(dbc_path);
  int checked = 0;
  for (const auto& m : dbc.messages()) {
    if (!m.cycle_time_ms || *m.cycle_time_ms == 0 || m.transmitter == "OBC") continue;  // nobody plays the OBC here
    const nlohmann::json* row = nullptr;
    for (const auto& candidate : report["messages"]) {
      if (candidate["name"] == m.name) row = &candidate;
    }
    ASSERT_NE(row, nullptr) << m.name << " never sent";
    const double nominal_s = *m.cycle_time_ms / 1000.0;
    EXPECT_GE((*row)["count"].get<int>(), 5) << m.name;
    EXPECT_DOUBLE_EQ((*row)["nominal_period_s"].get<double>(), nominal_s) << m.name;
    EXPECT_NEAR((*row)["period_s"]["mean"].get<double>(), nominal_s, 0.1 * nominal_s) << m.name;
    // On a loaded 2-core host (UML, load 7-12) a step may wake up to ~200 ms late; the runner's
    // accumulator then runs the missed steps at once, so the late frames arrive as a burst
    // right after the gap: gaps are few and made up by bursts (frames late, not lost).
    const int periods = (*row)["periods"].get<int>();
    const int gaps = (*row)["gaps"].get<int>();
    const int not_made_up = (*row)["missing_frames"].get<int>() - (*row)["bursts"].get<int>();
    EXPECT_LE(gaps, std::max(2, periods / 10)) << m.name << ": " << row->dump();
    EXPECT_LE(not_made_up, 3) << m.name << ": " << row->dump();
    ++checked;
  }
  EXPECT_EQ(checked, 15);  // AHRS 4, MCU 1, SCU 1, DEPTH 1, GPS 2, six heartbeats

  ASSERT_EQ(report["bus_load"].size(), 1u);
  EXPECT_EQ(report["bus_load"][0]["interface"], "vcan0");
  const double load_percent = report["bus_load"][0]["average_percent"].get<double>();
  EXPECT_GT(load_percent, 1.0);  // ~250 frames/s of 8 bytes at 500 kbit/s: ~7 %
  EXPECT_LT(load_percent, 20.0);

  // The run folder's own timing (timing.json, or summary.json before the runner writes it).
  const auto timing = run_command(fmt::format("{} jitter {}/run --json", binary_path("lauv-hil"), dir));
  ASSERT_EQ(timing.exit_code, 0) << timing.err;
  const auto t = nlohmann::json::parse(timing.out);
  EXPECT_EQ(t["kind"], "bridge_timing");
  EXPECT_GE(t["metrics"]["step_lateness"]["count"].get<int>(), static_cast<int>(kRunDurationS / 0.01) - 1);
}

}  // namespace
}  // namespace lauv::test
