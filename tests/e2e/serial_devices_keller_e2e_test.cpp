// The Keller depth sensor through its pty, this test process playing DUNE's driver from
// keller.md alone: activation (F48, F69), an unzeroed P1, zeroing (F95), then P1 and TOB1 at
// 10 Hz for 10 s; replies judged for echo, CRC, latency, pacing and depth and temperature
// against truth.csv (serial_driver_checks.h says how).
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

TEST(SerialDevicesEndToEnd, KellerStartupZeroingThenP1AndTob1At10HzMatchTruthDepth) {
  BridgeRun run("lauv-e2e-serial-keller", {.devices = {"keller"}});
  // keller.md: echo at once, the reply within 50 ms, 9600 baud.
  TimingStats stats("keller", 9600, 0.050);
  const int fd = open_like_a_driver(run.tty("keller"), B9600);
  ASSERT_GE(fd, 0) << run.output();
  run.wait_past_boot(0.1);
  // One exchange: flush, write, 5-byte echo identical, then exactly reply_n bytes with a CRC.
  struct KellerReply {
    std::string frame;
    double request_s = 0, received_s = 0;
  };
  const auto exchange = [&](const std::string& request, std::size_t reply_n, const std::string& what) {
    flush_input(fd);
    const double t_request = write_all(fd, request);
    const auto chunks = read_exactly_timed(fd, request.size() + reply_n, kReplyTimeout_s);
    const std::string got = joined(chunks);
    EXPECT_EQ(got.size(), request.size() + reply_n) << what << ": " << hex(got);
    EXPECT_EQ(got.substr(0, request.size()), request) << what << ": echo";
    KellerReply r{got.size() > request.size() ? got.substr(request.size()) : std::string(), t_request,
                  chunks.empty() ? 0.0 : chunks.back().t_wall_s};
    EXPECT_TRUE(keller_crc_ok(r.frame)) << what << ": " << hex(r.frame);
    EXPECT_EQ(static_cast<std::uint8_t>(r.frame.empty() ? 0 : r.frame[0]), 250) << what;
    const ReplyTiming t = timing_of(t_request, chunks);
    stats.check_latency(t, what);
    stats.check_pacing(t, what);
    return r;
  };
  const std::string f48 = "\xFA\x30\x04\x43", f69 = "\xFA\x45\xE3\x82", f95 = std::string("\xFA\x5F\x00\x01\x68", 5);
  const std::string p1 = "\xFA\x49\x01\xA1\xA7", tob1 = "\xFA\x49\x04\xA2\x67";
  // 2. Activation: F48 -> class 5 group 20, STAT 0 on the first F48 since power-on.
  EXPECT_EQ(hex(exchange(f48, 10, "F48").frame), "fa 30 05 14 0a 14 0a 00 19 8a");
  // 3. F69 -> SN 123456.
  EXPECT_EQ(hex(exchange(f69, 8, "F69").frame), "fa 45 00 01 e2 40 1e c1");
  // Before zeroing an absolute sensor reads the air plus the water column (about 1.01 bar).
  const KellerReply absolute = exchange(p1, 9, "F73 P1 unzeroed");
  // 5. At the surface (DUNE zeroes on the first not-underwater medium): F95 CMD 0 -> 0x00.
  const KellerReply zero = exchange(f95, 5, "F95");
  EXPECT_EQ(zero.frame, f95);
  // Periodic: every 0.1 s, P1 then TOB1, for 10 s.
  std::vector<KellerReply> pressures, temperatures;
  const double t_start = wall_now_s();
  for (int tick = 0; tick < 100; ++tick) {
    while (wall_now_s() < t_start + 0.1 * tick) std::this_thread::sleep_for(std::chrono::microseconds(500));
    pressures.push_back(exchange(p1, 9, fmt::format("F73 P1 {}", tick)));
    temperatures.push_back(exchange(tob1, 9, fmt::format("F73 TOB1 {}", tick)));
  }
  ::close(fd);
  const TruthLog truth = run.stop_and_read_truth();
  ASSERT_FALSE(truth.empty());

  // The cell's depth: the CB's depth + its lever arm (-0.2 m body x) through the pitch.
  const double lever_x_m = shipped_config().simulation.sensors.depth.position_m.x();
  const auto cell_depth = [&](const TruthRow& r) { return r.depth_m - std::sin(r.pitch_deg / kDegPerRad) * lever_x_m; };
  const double rho_g = 1025.0 * 9.80665;  // DUNE's conversion (keller.md)
  const double noise_m = 5 * 20.0 / rho_g;  // 5 sigma of 20 Pa
  const auto window = [&](const KellerReply& r, auto get) {
    return envelope(truth, r.request_s - kSampleWindowBefore_s, r.received_s, get);
  };
  // Unzeroed: P1 = (p_atm + rho g z) / 1e5 bar.
  ASSERT_EQ(absolute.frame.size(), 9u);
  const Envelope abs_depth = window(absolute, cell_depth);
  const double p_abs_bar = be_float(absolute.frame, 2);
  EXPECT_LE(std::abs(p_abs_bar * 1e5 - 101325.0 - rho_g * abs_depth.lo), 5 * 20.0 + rho_g * (abs_depth.hi - abs_depth.lo))
      << p_abs_bar << " bar";
  const Envelope zero_depth = window(zero, cell_depth);
  for (std::size_t k = 0; k < pressures.size(); ++k) {
    const auto& r = pressures[k];
    if (r.frame.size() != 9) continue;
    EXPECT_EQ(static_cast<std::uint8_t>(r.frame[1]), 73);
    EXPECT_EQ(static_cast<std::uint8_t>(r.frame[6]), 0) << "STAT";
    // DUNE's depth: P1 x 1e5 / (9.80665 x 1025), relative to the cell's depth at zeroing.
    const double depth_m = be_float(r.frame, 2) * 1e5 / rho_g;
    const Envelope now = window(r, cell_depth);
    const Envelope expected{now.lo - zero_depth.hi, now.hi - zero_depth.lo};
    EXPECT_LE(expected.distance(depth_m), noise_m * 1.5) << "sample " << k << ": " << depth_m << " m vs truth [" << expected.lo
                                                         << ", " << expected.hi << "]";
    stats.value_error(expected.distance(depth_m));
  }
  const auto& env = shipped_config().simulation.environment;
  for (const auto& r : temperatures) {
    if (r.frame.size() != 9) continue;
    const Envelope z = window(r, cell_depth);
    const double water_degC = env.surface_temperature_degC + env.temperature_gradient_degC_per_m * 0.5 * (z.lo + z.hi);
    EXPECT_NEAR(be_float(r.frame, 2), water_degC, 5 * 0.01 + 0.01);  // noise 0.01, quantum 0.01
  }
  stats.expect_latency(200);
  stats.expect_long_replies(200);
  expect_paced_in_log(run, "serial-keller.log", 9600, true, 200);
  std::printf("%s (depth error in m)\n", stats.summary().c_str());
  const std::string decoded = run.run_file("serial-keller.decoded.log");
  EXPECT_NE(decoded.find("D>dev F73 ch1 P1 read"), std::string::npos);
  EXPECT_NE(decoded.find("dev>D F73 reply P1="), std::string::npos);
  EXPECT_NE(decoded.find("D>dev F95 zero-point CMD 0"), std::string::npos);
}

}  // namespace
}  // namespace lauv::test
