// The BROOM thruster controller through its pty, this test process playing DUNE's driver from
// broom.md alone: the baud probe, VERSION and the configuration areas, then ACTUATE at 10 Hz
// for 10 s with STATE every 2 s; replies judged for framing, latency, pacing and RPM against
// truth.csv (serial_driver_checks.h says how).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "driver_protocols.h"
#include "lucl_replies.h"
#include "pty_driver.h"
#include "run_logs.h"
#include "bridge_run.h"
#include "serial_driver_checks.h"
#include "truth_log.h"

namespace lauv::test {
namespace {

// Start-up 0: the baud probe at 115200 (the first candidate): ten 0x00, wait 100 ms,
// discard; one 0x00, wait 100 ms, read one byte, which must be 0x2A. Then the driver reopens
// the port: fd is the reopened one.
void probe_the_baud_rate(const BridgeRun& run, int& fd) {
  const std::string path = run.tty("broom");
  fd = open_like_a_driver(path, B115200);
  ASSERT_GE(fd, 0) << run.output();
  run.wait_past_boot(0.2);  // the MCU boots (0.2 s)
  const std::vector<std::uint8_t> ten_zeros(10, 0x00);
  write_all(fd, ten_zeros);
  const std::string probe_answers = read_exactly(fd, 40, kReplyTimeout_s);
  // Every stray byte gets "lost synchronization" (vector 2).
  std::string ten_e1;
  for (int i = 0; i < 10; ++i) ten_e1 += as_string({0x2A, 0x01, 0xE1, 0xCA});
  EXPECT_EQ(probe_answers, ten_e1) << hex(probe_answers);
  write_all(fd, std::vector<std::uint8_t>{0x00});
  const auto first = read_exactly_timed(fd, 1, kReplyTimeout_s);
  ASSERT_EQ(joined(first), "\x2A") << "baud probe not answered";
  // "Within about 50 ms": judged after the run on the daemon's own clock (serial-broom.log).
  // The rest of the probe's E1 frame: DUNE flushes it after its reopen; the test waits for
  // it first, so that no late byte of it can land in the VERSION reply.
  EXPECT_EQ(hex(read_exactly(fd, 3, kReplyTimeout_s)), "01 e1 ca");
  ::close(fd);  // DUNE reopens the port after the probe
  fd = open_like_a_driver(path, B115200);
  ASSERT_GE(fd, 0);
  flush_input(fd);

}

// 1. VERSION, 2. the configuration areas.
void read_version_and_configuration(int fd, TimingStats& stats) {
  // 1. VERSION -> 1.2.0 (vector 3).
  const LuclFrame version = lucl_exchange(fd, lucl_frame(0x00), 7, stats, "VERSION");
  EXPECT_EQ(version.cmd, 0x00);
  EXPECT_EQ(hex(version.payload), "01 02 00");
  // 2. The four configuration areas in order; each read equals the lauv-xplore-1 bytes, so
  //    DUNE writes nothing (vectors 5-8).
  const struct {
    std::uint8_t cmd;
    const char* bytes;
  } areas[] = {{0x03, "00 1e 55 4b 64 32"},
               {0x04, "ff 01 01 00 00 00 00 00 00"},
               {0x05, "ad 00 02 52 00 f0 fe 9e fd"},
               {0x06, "60 09 0a 83 fe 49 01 b5 fe"}};
  for (const auto& area : areas) {
    const std::size_t n = (std::string(area.bytes).size() + 1) / 3;
    const LuclFrame r = lucl_exchange(fd, lucl_frame(area.cmd), n + 4, stats, fmt::format("CONFIG {:02X}", area.cmd));
    EXPECT_EQ(r.cmd, area.cmd);
    EXPECT_EQ(hex(r.payload), area.bytes);
  }
}

struct ActuateReply {
  double request_s, received_s;
  double volts, amps;
  long rpm;
};

// 3. Periodic: ACTUATE every 100 ms for 10 s (u = +0.5 for 5 s, then u = -0.25), STATE
//    (mask of the previous reply) every 2 s after the ACTUATE exchange.
void actuate_at_10_hz(int fd, TimingStats& stats, std::vector<ActuateReply>& actuate, int& states) {
  std::uint8_t state_mask = 0;
  const double t_start = wall_now_s();
  for (int tick = 0; tick < 100; ++tick) {
    const double t_tick = t_start + 0.1 * tick;
    while (wall_now_s() < t_tick) std::this_thread::sleep_for(std::chrono::microseconds(500));
    // broom.md vectors 11 and 12: u = +0.5 -> a = -150, u = -0.25 -> a = +75 (inverted, RPM mode).
    const auto request = tick < 50 ? lucl_frame(0x02, {0xC3, 0x6A}) : lucl_frame(0x02, {0xC0, 0x4B});
    const double t_request = wall_now_s();
    const LuclFrame r = lucl_exchange(fd, request, 10, stats, fmt::format("ACTUATE {}", tick));
    if (r.length != 10) continue;
    EXPECT_EQ(r.cmd, 0x02);
    // DUNE: V x 0.125, A / 32, rpm = -(raw x 10 / 12) truncating (inverted rotation).
    actuate.push_back({t_request, r.last_byte_s, be16(r.payload, 0) * 0.125, be16(r.payload, 2) / 32.0,
                       -(be16(r.payload, 4) * 10L / 12L)});
    if (tick % 20 == 19) {
      const LuclFrame s = lucl_exchange(fd, lucl_frame(0x01, {state_mask}), 12, stats, "STATE");
      if (s.length != 12) continue;
      ++states;
      EXPECT_EQ(s.cmd, 0x01);
      state_mask = static_cast<std::uint8_t>(s.payload[0]);
      EXPECT_EQ(state_mask, 0) << "no error bits in normal operation";
      EXPECT_NEAR(static_cast<std::uint8_t>(s.payload[4]) * 0.025, 3.3, 0.0125);        // MCU supply
      EXPECT_NEAR(static_cast<std::uint8_t>(s.payload[5]) * 0.25, 29.5, 0.6);           // battery, sagging under load
      const double water_degC = 18.0;
      EXPECT_NEAR(static_cast<std::int8_t>(s.payload[1]), water_degC + 10, 2);          // MCU above the water
      EXPECT_GE(static_cast<std::int8_t>(s.payload[2]), water_degC);                    // bridge
      EXPECT_GE(static_cast<std::int8_t>(s.payload[3]), water_degC - 1);                // motor
      EXPECT_GT(be16(s.payload, 6) * 10.0 / 511.0, 0.0);                                // bridge current
    }
  }
}

// The baud probe's answer in the daemon's time: the single 0x00 taken in -> the first
// byte of the twin's answer, within about 50 ms (broom.md).
void expect_the_probe_answered_within_50_ms(const BridgeRun& run) {
    const auto blocks = load_serial_log(run.run_path("serial-broom.log"));
    double t_single_zero = -1, t_answer = -1;
    std::size_t zeros = 0;  // the eleventh 0x00 the driver wrote is the probe
    for (const auto& b : blocks) {
      if (t_single_zero < 0 && !b.from_device) {
        zeros += static_cast<std::size_t>(std::count(b.bytes.begin(), b.bytes.end(), '\0'));
        if (zeros >= 11) t_single_zero = b.t_sim_s;
      } else if (t_single_zero >= 0 && b.from_device) {
        t_answer = b.t_sim_s;
        break;
      }
    }
    ASSERT_GE(t_single_zero, 0.0) << "no eleventh 0x00 in serial-broom.log";
    ASSERT_GE(t_answer, 0.0);
    EXPECT_LE(t_answer - t_single_zero, 0.050) << "the probe's answer in virtual time";
}

void expect_the_rpm_of_the_truth(const std::vector<ActuateReply>& actuate, const TruthLog& truth, TimingStats& stats) {
  for (const auto& a : actuate) {
    // The motor's speed when the twin answered, in DUNE's rpm (truncation loses < 1 rpm,
    // the 10-rpm electrical unit 0.83 shaft rpm).
    const Envelope rpm = envelope(truth, a.request_s - kSampleWindowBefore_s, a.received_s, [](const TruthRow& r) { return r.rpm; });
    EXPECT_LE(rpm.distance(static_cast<double>(a.rpm)), 2.0)
        << "reply rpm " << a.rpm << " vs truth [" << rpm.lo << ", " << rpm.hi << "]";
    stats.value_error(rpm.distance(static_cast<double>(a.rpm)));
    // The twin's motor model: back-EMF 0.0096 V/rpm, current 9.6e-7 A/rpm^2 (broom.md: 12 V, 1.5 A at 1250 rpm).
    const double mid_rpm = 0.5 * (rpm.lo + rpm.hi), span = rpm.hi - rpm.lo;
    EXPECT_NEAR(a.volts, 0.0096 * std::abs(mid_rpm), 0.125 + 0.0096 * span + 0.01);
    EXPECT_NEAR(a.amps, 9.6e-7 * mid_rpm * mid_rpm, 1.0 / 32 + 2 * 9.6e-7 * std::abs(mid_rpm) * span + 0.01);
  }
  // After 5 s at u = +0.5 the speed loop has settled at 1250 rpm (tau 0.3 s), and at -625 after the change.
  ASSERT_EQ(actuate.size(), 100u);
  EXPECT_NEAR(static_cast<double>(actuate[49].rpm), 1250.0, 2.0);
  EXPECT_NEAR(static_cast<double>(actuate[99].rpm), -625.0, 2.0);
}

TEST(SerialDevicesEndToEnd, BroomStartupThenActuateAt10HzMatchesTruthRpm) {
  BridgeRun run("lauv-e2e-serial-broom", {.devices = {"broom"}});
  // broom.md: the device answers within about 40-50 ms; the twin's own latency is 1 ms.
  TimingStats stats("broom", 115200, 0.040);
  int fd = -1;
  ASSERT_NO_FATAL_FAILURE(probe_the_baud_rate(run, fd));
  ASSERT_NO_FATAL_FAILURE(read_version_and_configuration(fd, stats));
  std::vector<ActuateReply> actuate;
  int states = 0;
  ASSERT_NO_FATAL_FAILURE(actuate_at_10_hz(fd, stats, actuate, states));
  ::close(fd);
  const TruthLog truth = run.stop_and_read_truth();
  ASSERT_FALSE(truth.empty());
  EXPECT_EQ(actuate.size(), 100u);
  EXPECT_EQ(states, 5);
  ASSERT_NO_FATAL_FAILURE(expect_the_probe_answered_within_50_ms(run));
  ASSERT_NO_FATAL_FAILURE(expect_the_rpm_of_the_truth(actuate, truth, stats));
  stats.expect_latency(100);
  expect_paced_in_log(run, "serial-broom.log", 115200, true, 100);
  std::printf("%s\n", stats.summary().c_str());
  // The decoded log understood the same frames.
  const std::string decoded = run.run_file("serial-broom.decoded.log");
  EXPECT_NE(decoded.find("D>dev ACTUATE mode=rpm a=-150 -> +1250 rpm"), std::string::npos);
  EXPECT_NE(decoded.find("dev>D ACTUATE reply "), std::string::npos);
  EXPECT_NE(decoded.find("dev>D VERSION 1.2.0"), std::string::npos);
}

}  // namespace
}  // namespace lauv::test
