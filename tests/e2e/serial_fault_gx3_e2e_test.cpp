// Device faults on the 3DM-GX3 AHRS, seen from outside: `lauv-hil run` with the AHRS on a
// pty, this test playing its on-board driver (microstrain-3dm-gx3.md) polling CC at 50 Hz; a
// heading bias, roll spikes and pitch noise, each in its own window (read back from the run's
// events.jsonl), judged in the orientation matrix against truth.csv.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <thread>
#include <vector>

#include "bridge_facts.h"
#include "driver_protocols.h"
#include "pty_driver.h"
#include "run_logs.h"
#include "bridge_run.h"
#include "serial_driver_checks.h"
#include "truth_log.h"

namespace lauv::test {
namespace {

// Inside a window: keep clear of its edges by this much (the fault switches at a 10 ms step,
// a reply in flight at the edge is either side of it).
constexpr double kEdge_s = 0.05;

constexpr const char* kGx3Scenario = R"(name: ahrs-device-faults
faults:
  - {name: a-bias, kind: bias, target: {device: ahrs, field: heading_deg}, params: {value: 20}, trigger: {at_s: 1.5}, duration_s: 2}
  - {name: a-spikes, kind: spikes, target: {device: ahrs, field: roll_deg}, params: {magnitude: 10, probability: 0.5}, trigger: {at_s: 4.0}, duration_s: 2}
  - {name: a-noise, kind: noise, target: {device: ahrs, field: pitch_deg}, params: {sigma: 2}, trigger: {at_s: 6.5}, duration_s: 2}
)";

struct Sample {
  double request_s, reply_s;
  double roll, pitch, yaw;  // DUNE's Euler angles from the matrix, deg (yaw magnetic)
};

// CC at 50 Hz for 9 s from t_start.
void poll_cc_at_50_hz(int fd, double t_start, std::vector<Sample>& samples) {
  for (int k = 0; k < 450; ++k) {  // CC at 50 Hz for 9 s
    while (wall_now_s() < t_start + 0.02 * k) std::this_thread::sleep_for(std::chrono::microseconds(300));
    const double t_request = write_all(fd, std::string("\xCC"));
    const auto chunks = read_exactly_timed(fd, 79, 2.0);
    const std::string f = joined(chunks);
    ASSERT_EQ(f.size(), 79u) << "CC " << k;
    ASSERT_EQ(u8(f, 0), 0xCC);
    ASSERT_TRUE(gx3_checksum_ok(f)) << hex(f);
    float m[9];
    for (std::size_t i = 0; i < 9; ++i) m[i] = be_float(f, 1 + 4 * (9 + i));
    samples.push_back({t_request, chunks.back().t_wall_s, std::atan2(m[5], m[8]) * kDegPerRad, -std::asin(m[2]) * kDegPerRad,
                       std::atan2(m[1], m[0]) * kDegPerRad});
  }
}

// Healthy angles before the first fault; then each fault in its window, on its angle only.
void expect_the_faults_in_the_angles(const BridgeRun& run, const std::vector<Sample>& samples, double t_start) {
  const auto w = fault_windows(run.run_path("events.jsonl"));
  ASSERT_EQ(w.size(), 3u);
  const TruthLog truth = TruthLog::load(run.run_path("truth.csv"));
  const auto& env = shipped_config().simulation.environment;
  const double declination_deg = std::atan2(env.magnetic_field_ned_T.y(), env.magnetic_field_ned_T.x()) * kDegPerRad;
  const double sigma_deg = shipped_config().simulation.sensors.ahrs.euler_rad.noise_std * kDegPerRad;
  const auto wrap180 = [](double deg) { return std::remainder(deg, 360.0); };
  // Error of a sample's angle against the truth rows it was sampled among (0 inside the envelope).
  const auto error = [&](const Sample& s, double value, double TruthRow::*field, bool angle_wrap) {
    double lo = 1e300, hi = -1e300;
    const double ref = truth.nearest_wall(s.reply_s).*field;
    for (const auto& r : truth.between_wall(s.request_s - 0.03, s.reply_s)) {
      const double v = ref + (angle_wrap ? wrap180(r.*field - ref) : r.*field - ref);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (lo > hi) lo = hi = ref;
    const double x = ref + (angle_wrap ? wrap180(value - ref) : value - ref);
    return x < lo ? x - lo : x > hi ? x - hi : 0.0;
  };
  struct Errors {
    std::vector<double> roll, pitch, heading;
  };
  const auto errors_in = [&](double t0, double t1) {
    Errors e;
    for (const auto& s : samples) {
      if (s.request_s < t0 || s.request_s > t1) continue;
      e.roll.push_back(error(s, s.roll, &TruthRow::roll_deg, false));
      e.pitch.push_back(error(s, s.pitch, &TruthRow::pitch_deg, false));
      e.heading.push_back(error(s, s.yaw + declination_deg, &TruthRow::heading_deg, true));
    }
    return e;
  };
  const double tol_deg = 5 * sigma_deg + 0.01;
  // Healthy before the first fault: every angle within 5 sigma.
  const Errors healthy = errors_in(t_start, w.at("a-bias").on_wall_s - 0.05);
  ASSERT_GE(healthy.roll.size(), 20u);
  for (std::size_t i = 0; i < healthy.roll.size(); ++i) {
    EXPECT_LE(std::abs(healthy.roll[i]), tol_deg);
    EXPECT_LE(std::abs(healthy.pitch[i]), tol_deg);
    EXPECT_LE(std::abs(healthy.heading[i]), tol_deg);
  }
  const auto in = [&](const std::string& fault) { return errors_in(w.at(fault).on_wall_s + kEdge_s, w.at(fault).off_wall_s - kEdge_s); };
  // bias heading_deg +20: the matrix's yaw is 20 deg off the truth; roll and pitch are not.
  const Errors bias = in("a-bias");
  ASSERT_GE(bias.heading.size(), 50u);
  for (std::size_t i = 0; i < bias.heading.size(); ++i) {
    EXPECT_NEAR(bias.heading[i], 20.0, tol_deg);
    EXPECT_LE(std::abs(bias.roll[i]), tol_deg);
    EXPECT_LE(std::abs(bias.pitch[i]), tol_deg);
  }
  // spikes +-10 deg on roll with probability 0.5 per step: every sample is either right or
  // 10 deg off (either sign), about half of them off.
  const Errors spikes = in("a-spikes");
  ASSERT_GE(spikes.roll.size(), 50u);
  int up = 0, down = 0;
  for (double e : spikes.roll) {
    const bool clean = std::abs(e) <= tol_deg, spike = std::abs(std::abs(e) - 10.0) <= tol_deg;
    EXPECT_TRUE(clean || spike) << e;
    up += spike && e > 0 ? 1 : 0;
    down += spike && e < 0 ? 1 : 0;
  }
  const double spike_fraction = static_cast<double>(up + down) / static_cast<double>(spikes.roll.size());
  EXPECT_NEAR(spike_fraction, 0.5, 0.2);
  EXPECT_GE(up, 5);
  EXPECT_GE(down, 5);
  for (double e : spikes.pitch) EXPECT_LE(std::abs(e), tol_deg);
  // noise sigma 2 deg on pitch: the pitch errors' spread is 2 deg; roll stays clean.
  const Errors noise = in("a-noise");
  ASSERT_GE(noise.pitch.size(), 50u);
  const double mean = std::accumulate(noise.pitch.begin(), noise.pitch.end(), 0.0) / static_cast<double>(noise.pitch.size());
  double var = 0;
  for (double e : noise.pitch) var += (e - mean) * (e - mean);
  const double sd = std::sqrt(var / static_cast<double>(noise.pitch.size() - 1));
  EXPECT_NEAR(sd, 2.0, 0.5);
  EXPECT_NEAR(mean, 0.0, 0.8);
  for (double e : noise.roll) EXPECT_LE(std::abs(e), tol_deg);
  double mean_bias = 0;
  for (double e : bias.heading) mean_bias += e / static_cast<double>(bias.heading.size());
  std::printf("3DM-GX3: heading bias %+.3f deg (mean, %zu samples); roll spikes %d up / %d down of %zu (%.2f); pitch noise "
              "sd %.2f deg mean %+.2f (%zu samples)\n",
              mean_bias, bias.heading.size(), up, down, spikes.roll.size(), spike_fraction, sd, mean, noise.pitch.size());
}

TEST(SerialFaultEndToEnd, Gx3HeadingBiasRollSpikesAndPitchNoiseInTheOrientationMatrix) {
  BridgeRun run("lauv-e2e-serial-faults-ahrs",
                {.devices = {"ahrs"}, .sets = {"simulation.initial.heading_deg=30"}, .scenario_yaml = kGx3Scenario});
  const int fd = open_like_a_driver(run.tty("ahrs"), B115200);
  ASSERT_GE(fd, 0) << run.output();
  ASSERT_TRUE(wait_for_sim_time(run.run_dir(), 0.55)) << run.output();  // boot (0.5 s), in virtual time
  flush_input(fd);
  std::vector<Sample> samples;
  const double t_start = wall_now_s();
  ASSERT_NO_FATAL_FAILURE(poll_cc_at_50_hz(fd, t_start, samples));
  ::close(fd);
  ASSERT_EQ(run.stop(), 0) << run.output();
  ASSERT_NO_FATAL_FAILURE(expect_the_faults_in_the_angles(run, samples, t_start));
}

}  // namespace
}  // namespace lauv::test
