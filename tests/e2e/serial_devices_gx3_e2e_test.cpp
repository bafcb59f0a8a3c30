// The 3DM-GX3 AHRS through its pty, this test process playing DUNE's driver from
// microstrain-3dm-gx3.md alone: synchronisation (E9), the hard-iron check (E5), then CC polls
// at 50 Hz for 10 s; replies judged for checksum, latency, pacing, and attitude, rates and the
// timer against truth.csv (serial_driver_checks.h says how).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "driver_protocols.h"
#include "pty_driver.h"
#include "run_logs.h"
#include "bridge_run.h"
#include "serial_driver_checks.h"
#include "truth_log.h"

namespace lauv::test {
namespace {

struct Sample {
  std::string frame;
  ReplyTiming t;
};

// Every CC reply's attitude, rates, specific force and timer against the truth.
void expect_the_samples_of_the_truth(const std::vector<Sample>& samples, const TruthLog& truth, TimingStats& stats,
                                     double& worst_euler_deg, double& worst_rate) {
  const auto& env = shipped_config().simulation.environment;
  const double declination_deg = std::atan2(env.magnetic_field_ned_T.y(), env.magnetic_field_ned_T.x()) * kDegPerRad;
  const auto wrap180 = [](double deg) { return std::remainder(deg, 360.0); };
  std::uint32_t previous_timer = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const std::string& f = samples[k].frame;
    if (f.size() != 79) continue;
    float v[18];
    for (std::size_t i = 0; i < 18; ++i) v[i] = be_float(f, 1 + 4 * i);
    const float* accel = v;
    const float* rate = v + 3;
    const float* m = v + 9;  // M11..M33
    // DUNE's Euler angles (R = I).
    const double roll = std::atan2(m[5], m[8]) * kDegPerRad, pitch = -std::asin(m[2]) * kDegPerRad;
    const double yaw_true = std::atan2(m[1], m[0]) * kDegPerRad + declination_deg;
    const double t0 = samples[k].t.request_s - kSampleWindowBefore_s, t1 = samples[k].t.last_byte_s;
    const auto check = [&](double value, auto get, double tolerance, const char* what, double& worst) {
      const Envelope e = envelope(truth, t0, t1, get);
      const double error = e.distance(value);
      EXPECT_LE(error, tolerance) << what << " sample " << k << ": " << value << " vs truth [" << e.lo << ", " << e.hi << "]";
      worst = std::max(worst, error);
      stats.value_error(error);
    };
    const double euler_tol_deg = 5 * 0.0017 * kDegPerRad + 0.01;  // 5 sigma of the model's 0.1 deg noise
    check(roll, [](const TruthRow& r) { return r.roll_deg; }, euler_tol_deg, "roll", worst_euler_deg);
    check(pitch, [](const TruthRow& r) { return r.pitch_deg; }, euler_tol_deg, "pitch", worst_euler_deg);
    const double heading = truth.nearest_wall(t1).heading_deg;
    check(heading + wrap180(yaw_true - heading), [](const TruthRow& r) { return r.heading_deg; }, euler_tol_deg, "heading",
          worst_euler_deg);
    const double rate_tol = 5 * 0.0015 + 1e-4;  // 5 sigma + the random walk over 15 s
    check(rate[0], [](const TruthRow& r) { return r.p_rad_s; }, rate_tol, "p", worst_rate);
    check(rate[1], [](const TruthRow& r) { return r.q_rad_s; }, rate_tol, "q", worst_rate);
    check(rate[2], [](const TruthRow& r) { return r.r_rad_s; }, rate_tol, "r", worst_rate);
    // Afloat and nearly at rest: the specific force is about 1 g, and M is a rotation.
    EXPECT_NEAR(std::sqrt(accel[0] * accel[0] + accel[1] * accel[1] + accel[2] * accel[2]), 1.0, 0.05);
    EXPECT_NEAR(m[0] * m[0] + m[1] * m[1] + m[2] * m[2], 1.0, 1e-5);
    // The 62.5 kHz timer advances by about one poll period.
    const auto timer = static_cast<std::uint32_t>((static_cast<std::uint8_t>(f[73]) << 24) | (static_cast<std::uint8_t>(f[74]) << 16) |
                                                  (static_cast<std::uint8_t>(f[75]) << 8) | static_cast<std::uint8_t>(f[76]));
    if (k > 0 && previous_timer != 0) {
      EXPECT_GT(timer, previous_timer) << "timer at sample " << k;
    }
    previous_timer = timer;
  }
  const std::uint32_t span_ticks = previous_timer - [&] {
    const std::string& f = samples.front().frame;
    return static_cast<std::uint32_t>((static_cast<std::uint8_t>(f[73]) << 24) | (static_cast<std::uint8_t>(f[74]) << 16) |
                                      (static_cast<std::uint8_t>(f[75]) << 8) | static_cast<std::uint8_t>(f[76]));
  }();
  EXPECT_NEAR(span_ticks / 62500.0, samples.back().t.request_s - samples.front().t.request_s, 0.1);
}

TEST(SerialDevicesEndToEnd, Gx3StartupThenCcPollsAt50HzMatchTruthAttitudeAndRates) {
  // A heading that makes yaw non-trivial (the device reports it magnetic).
  BridgeRun run("lauv-e2e-serial-ahrs", {.devices = {"ahrs"}, .sets = {"simulation.initial.heading_deg=30"}});
  // microstrain-3dm-gx3.md: "reply at once"; 79 bytes take 6.9 ms at 115200.
  TimingStats stats("3dm-gx3", 115200, 0.0);
  const int fd = open_like_a_driver(run.tty("ahrs"), B115200);
  ASSERT_GE(fd, 0) << run.output();
  run.wait_past_boot(0.5);
  const auto exchange = [&](const std::string& command, std::size_t reply_n, const std::string& what, double timeout_s) {
    const double t_request = write_all(fd, command);
    const auto chunks = read_exactly_timed(fd, reply_n, timeout_s);
    const std::string got = joined(chunks);
    EXPECT_EQ(got.size(), reply_n) << what;
    EXPECT_EQ(got.empty() ? 0 : got[0], command[0]) << what << ": the reply starts with the command byte";
    EXPECT_TRUE(gx3_checksum_ok(got)) << what << ": " << hex(got);
    const ReplyTiming t = timing_of(t_request, chunks);
    stats.check_latency(t, what);
    stats.check_pacing(t, what);
    return std::make_pair(got, t);
  };
  // 2. Synchronise: E9 -> firmware 1130 (vector 1).
  EXPECT_EQ(hex(exchange("\xE9", 7, "E9", 1.0).first), "e9 00 00 04 6a 01 57");
  // 3. Hard-iron check: six E5 reads of 0x0400..0x040A, all 0x0000 (the lctr-a6xx configuration).
  for (std::uint8_t a = 0; a <= 0x0A; a = static_cast<std::uint8_t>(a + 2))
    EXPECT_EQ(hex(exchange(std::string("\xE5\x00\x04", 3) + static_cast<char>(a), 5, fmt::format("E5 {:02X}", a), 1.0).first),
              "e5 00 00 00 e5");
  // 5. Polling: CC every 20 ms for 10 s.
  std::vector<Sample> samples;
  const double t_start = wall_now_s();
  for (int k = 0; k < 500; ++k) {
    while (wall_now_s() < t_start + 0.02 * k) std::this_thread::sleep_for(std::chrono::microseconds(300));
    auto [frame, t] = exchange("\xCC", 79, fmt::format("CC {}", k), kReplyTimeout_s);
    samples.push_back({frame, t});
  }
  // Exactly one frame per poll: nothing left over.
  EXPECT_TRUE(read_chunks_for(fd, 0.05).empty());
  ::close(fd);
  const TruthLog truth = run.stop_and_read_truth();
  ASSERT_FALSE(truth.empty());
  double worst_euler_deg = 0, worst_rate = 0;
  ASSERT_NO_FATAL_FAILURE(expect_the_samples_of_the_truth(samples, truth, stats, worst_euler_deg, worst_rate));
  stats.expect_latency(500);
  stats.expect_long_replies(500);
  expect_paced_in_log(run, "serial-ahrs.log", 115200, true, 500);
  std::printf("%s; worst Euler %.3f deg, worst rate %.5f rad/s\n", stats.summary().c_str(), worst_euler_deg, worst_rate);
  const std::string decoded = run.run_file("serial-ahrs.decoded.log");
  EXPECT_NE(decoded.find("D>dev CC poll"), std::string::npos);
  EXPECT_NE(decoded.find("dev>D CC accel=("), std::string::npos);
}

}  // namespace
}  // namespace lauv::test
