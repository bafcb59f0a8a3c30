// The SCRTv4 fin servo controller through its pty, this test process playing DUNE's driver
// from scrtv4.md alone: the start-up (fuses, parameters, centring, STATE [10]), then the
// allocator's SERVO_SET at 80/s for 10 s while the device streams STATE at 10 Hz; the frames
// judged for framing and pacing, the fin angles against truth.csv, the stream's period on the
// daemon's clock (serial_driver_checks.h says how).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <sstream>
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

// What the driver learns at start-up: the demand's resolution R and each servo's E- and E+.
struct ServoCalibration {
  int resolution = 0;
  double e_minus[4] = {}, e_plus[4] = {};
  // DUNE's Servo Directions on lauv-xplore-1.
  const double direction[4] = {-1, +1, -1, +1};
  std::uint8_t demand_for(int i, double angle_rad) const {
    const double device_deg = std::clamp(direction[i] * angle_rad * kDegPerRad, -e_minus[i], e_plus[i]);
    const double d = std::round((device_deg + e_minus[i]) * resolution / (e_minus[i] + e_plus[i]));  // half away from zero
    return static_cast<std::uint8_t>(std::min<double>(d, resolution));
  }
};

// The start-up up to the first STATE frame of the 10 Hz stream (`first`).
void start_up(int fd, TimingStats& stats, ServoCalibration& cal, std::vector<TimedBytes>& first) {
  // 1. STATE [0], then CHECK_FUSES: a 0x0C frame, fuses OK (vectors 1-3; no reply to rate 0).
  write_all(fd, lucl_frame(0x01, {0x00}));
  const LuclFrame fuses = lucl_exchange(fd, lucl_frame(0x0C), 5, stats, "CHECK_FUSES", 1.0);
  EXPECT_EQ(fuses.cmd, 0x0C);
  EXPECT_EQ(hex(fuses.payload), "00");
  // 2. PARAMS_CON: R = byte 6 (vector 5).
  const LuclFrame con = lucl_exchange(fd, lucl_frame(0x02), 11, stats, "PARAMS_CON", 1.0);
  ASSERT_EQ(con.payload.size(), 7u);
  EXPECT_EQ(hex(con.payload), "32 00 20 4e 00 00 c8");
  cal.resolution = static_cast<std::uint8_t>(con.payload[6]);
  // 3. PARAMS_EFF: E-[i] at bytes 18.., E+[i] at 26.. (vector 7); both non-zero and summed > 0.
  const LuclFrame eff = lucl_exchange(fd, lucl_frame(0x04), 46, stats, "PARAMS_EFF", 1.0);
  ASSERT_EQ(eff.payload.size(), 42u);
  for (int i = 0; i < 4; ++i) {
    cal.e_minus[i] = le16(eff.payload, 18 + 2 * static_cast<std::size_t>(i));
    cal.e_plus[i] = le16(eff.payload, 26 + 2 * static_cast<std::size_t>(i));
    EXPECT_GT(cal.e_minus[i], 0);
    EXPECT_GT(cal.e_plus[i], 0);
  }
  for (std::uint8_t i = 0; i < 4; ++i) write_all(fd, lucl_frame(0x09, {i, cal.demand_for(i, 0.0)}));  // centre
  EXPECT_EQ(cal.demand_for(0, 0.0), 100);  // vector 8
  // 4. STATE [10]: a 0x01 frame within 1 s.
  const double t_rate = write_all(fd, lucl_frame(0x01, {10}));
  first = read_exactly_timed(fd, 52, 1.0 + kReplyTimeout_s);
  ASSERT_EQ(total_bytes(first), 52u);
  EXPECT_EQ(static_cast<std::uint8_t>(joined(first)[2]), 0x01);
  EXPECT_LE(first.back().t_wall_s - t_rate, 1.0 + kReplyTimeout_s);  // "within 1 s": in virtual time below
}

// Periodic: the allocator commands all four fins at 20 Hz (80 SERVO_SET/s) for 10 s, a
// slow sine of 10 deg amplitude, a quarter period apart; the device streams STATE.
void command_the_fins_for_10_s(int fd, const ServoCalibration& cal, const std::vector<TimedBytes>& first, StampedStream& stream) {
  struct Command {
    double t_wall_s;
    double angle_rad[4];
  };
  std::vector<Command> commands;
  std::atomic<bool> done{false};
  const auto angle_at = [](int i, double t_s) { return 10.0 / kDegPerRad * std::sin(2 * std::numbers::pi * 0.25 * t_s + i * std::numbers::pi / 2); };
  std::thread allocator([&] {
    const double t0 = wall_now_s();
    for (int k = 0; k < 200; ++k) {
      while (wall_now_s() < t0 + 0.05 * k) std::this_thread::sleep_for(std::chrono::microseconds(500));
      Command c{};
      std::vector<std::uint8_t> burst;
      for (int i = 0; i < 4; ++i) {
        c.angle_rad[i] = angle_at(i, 0.05 * k);
        const auto f = lucl_frame(0x09, {static_cast<std::uint8_t>(i), cal.demand_for(i, c.angle_rad[i])});
        burst.insert(burst.end(), f.begin(), f.end());
      }
      c.t_wall_s = write_all(fd, burst);
      commands.push_back(c);
    }
    done = true;
  });
  stream.add(first);
  while (!done) stream.add(read_chunks_for(fd, 0.2));
  allocator.join();
  stream.add(read_chunks_for(fd, 0.15));
}

// The same frames as the daemon logged them, with its virtual time: the k-th STATE the
// driver read is the k-th the twin sent. The twin computed each in the step holding its
// nominal time on the stream's 100 ms grid. Frames leave on time or late (a loaded host),
// never early: the grid's phase is the most common phase of the send times (to 1 ms), and
// a frame's nominal time is the last grid point at or before it (less the timer's jitter).
// state_sim_s: when the twin sent each STATE (the decoded log).
void expect_the_states_as_logged_and_true(const BridgeRun& run, const std::vector<LuclFrame>& frames, const TruthLog& truth,
                                          const ServoCalibration& cal, TimingStats& stats, std::vector<double>& state_sim_s) {
  std::string log_problem;
  std::vector<LuclFrame> logged_states;
  for (const auto& f : lucl_frames(logged_stream(run.run_path("serial-scrtv4.log"), true), log_problem))
    if (f.cmd == 0x01 && f.payload.size() == 48u) logged_states.push_back(f);
  EXPECT_TRUE(log_problem.empty()) << log_problem;
  ASSERT_GE(logged_states.size(), frames.size()) << "the test read more STATE frames than the daemon logged";
  // When the twin sent each STATE in its own time (serial-scrtv4.decoded.log: the scheduled
  // departure, never moved by a late wake), the k-th line for the k-th frame.
  {
    std::istringstream decoded(run.run_file("serial-scrtv4.decoded.log"));
    std::string line;
    while (std::getline(decoded, line))
      if (line.find(" dev>D STATE P=") != std::string::npos) state_sim_s.push_back(std::strtod(line.c_str(), nullptr));
  }
  // The twin reports a STATE when it queues it for the line: at the stop, the last one or two
  // may still have been waiting for the line (in the decoded log, not on the wire).
  ASSERT_GE(state_sim_s.size(), logged_states.size()) << "STATE lines in the decoded log vs frames in the traffic log";
  ASSERT_LE(state_sim_s.size(), logged_states.size() + 2) << "STATE lines in the decoded log vs frames in the traffic log";
  const auto truth_envelope_sim = [&](double t0_sim_s, double t1_sim_s, int i) {
    Envelope e{1e300, -1e300};
    for (const auto& r : truth.rows())
      if (r.t_sim_s >= t0_sim_s && r.t_sim_s <= t1_sim_s) {
        e.lo = std::min(e.lo, r.fin_rad[static_cast<std::size_t>(i)]);
        e.hi = std::max(e.hi, r.fin_rad[static_cast<std::size_t>(i)]);
      }
    if (e.lo > e.hi) e.lo = e.hi = truth.nearest_sim(0.5 * (t0_sim_s + t1_sim_s)).fin_rad[static_cast<std::size_t>(i)];
    return e;
  };
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const LuclFrame& f = frames[k];
    ASSERT_EQ(f.cmd, 0x01) << "only STATE frames: SERVO_SET has no reply";
    ASSERT_EQ(f.payload.size(), 48u);
    ASSERT_EQ(hex(f.payload), hex(logged_states[k].payload)) << "STATE " << k << ": what the driver read is what the twin sent";
    const double nominal_sim_s = state_sim_s[k];
    // Pacing of the 52-byte frame (the 10 Hz period: below, on the daemon's clock).
    ReplyTiming t;
    t.first_byte_s = f.first_byte_s, t.last_byte_s = f.last_byte_s, t.bytes = f.length;
    stats.check_pacing(t, fmt::format("STATE {}", k));
    for (int i = 0; i < 4; ++i) {
      const std::size_t b = 12 * static_cast<std::size_t>(i);
      // DUNE: theta = rad(P - E-) x dir; current mA / 1000.
      const double reported_rad = (le16(f.payload, b + 4) - cal.e_minus[i]) / kDegPerRad * cal.direction[i];
      // The truth rows around the step that computed it (the one holding its departure).
      const Envelope fin = truth_envelope_sim(nominal_sim_s - 2 * kBridgeStep_s, nominal_sim_s + kBridgeStep_s + 0.001, i);
      EXPECT_LE(fin.distance(reported_rad) * kDegPerRad, 0.5 + 0.05)  // P is whole degrees
          << "servo " << i << " STATE " << k << ": " << reported_rad * kDegPerRad << " deg vs truth ["
          << fin.lo * kDegPerRad << ", " << fin.hi * kDegPerRad << "]";
      stats.value_error(fin.distance(reported_rad) * kDegPerRad);
      const int current_mA = le16(f.payload, b + 10);
      EXPECT_GE(current_mA, 90);
      EXPECT_LE(current_mA, 400);
    }
  }
}

// The fins follow the commands (the vehicle's 12 deg position-fault check): the truth fin
// angle 50 ms after a SERVO_SET took effect is within the demand's 0.4 deg step and the slew
// of the sine, in the daemon's virtual time (serial-scrtv4.log's intake, truth.csv's t_sim).
void expect_the_fins_to_follow_the_commands(const BridgeRun& run, const TruthLog& truth, const ServoCalibration& cal,
                                            double& worst_deg) {
  std::size_t servo_sets = 0;
  {
    std::string driver_problem;
    const auto requests = lucl_frames(logged_stream(run.run_path("serial-scrtv4.log"), false), driver_problem);
    EXPECT_TRUE(driver_problem.empty()) << driver_problem;
    std::vector<const LuclFrame*> sets;
    for (const auto& f : requests)
      if (f.cmd == 0x09 && f.payload.size() == 2) sets.push_back(&f);
    servo_sets = sets.size();
    // A burst judged needs its servo's previous command 40-60 ms before and the next one no
    // sooner than 45 ms after it (the driver's cadence; a driver delayed by its host sends a
    // bigger step, or several at once, and the servo's slew shows, not the bridge).
    std::size_t judged = 0;
    for (std::size_t n = 4 + 4 * 10; n < sets.size(); ++n) {  // after the centring and the first 10 bursts
      const LuclFrame& f = *sets[n];
      const int i = static_cast<std::uint8_t>(f.payload[0]);
      ASSERT_LT(i, 4);
      const auto same_servo = [&](std::size_t m) { return static_cast<std::uint8_t>(sets[m]->payload[0]) == i; };
      // The servo has been tracking: its last four commands came on the cadence (after a
      // stalled driver it first slews to catch up), and the next comes no sooner than 45 ms.
      bool on_cadence = true;
      std::size_t at = n;
      for (int back = 0; back < 4 && on_cadence; ++back) {
        std::size_t prev = at;
        while (prev > 0 && !same_servo(--prev)) {
        }
        const double gap_s = sets[at]->first_byte_s - sets[prev]->first_byte_s;
        on_cadence = prev != at && gap_s >= 0.04 && gap_s <= 0.06;
        at = prev;
      }
      std::size_t next = n;
      while (next + 1 < sets.size() && !same_servo(++next)) {
      }
      const double after_s = next == n ? 1.0 : sets[next]->first_byte_s - f.first_byte_s;
      if (!on_cadence || after_s < 0.045) continue;
      ++judged;
      const double demand = static_cast<std::uint8_t>(f.payload[1]);
      const double device_deg = demand * (cal.e_minus[i] + cal.e_plus[i]) / cal.resolution - cal.e_minus[i];
      const double commanded_rad = cal.direction[i] * device_deg / kDegPerRad;
      const TruthRow& r = truth.nearest_sim(f.first_byte_s + 0.05);
      worst_deg = std::max(worst_deg, std::abs(r.fin_rad[static_cast<std::size_t>(i)] - commanded_rad) * kDegPerRad);
    }
    EXPECT_GE(judged, 50u) << "commands on the driver's 20 Hz cadence";
  }
  EXPECT_GE(servo_sets, 4u + 4u * 190u) << "SERVO_SET frames in serial-scrtv4.log";
  EXPECT_LT(worst_deg, 1.5) << "fins do not follow SERVO_SET";
}

// The stream's 10 Hz and the start-up's "within 1 s", in the daemon's virtual time
// (serial-scrtv4.log): every STATE frame the twin sent, from the first.
void expect_states_at_10_hz_in_virtual_time(const BridgeRun& run, const std::vector<double>& state_sim_s, std::size_t frames_read) {
  const std::vector<double>& state_starts = state_sim_s;  // scheduled departures (decoded log)
  ASSERT_GE(state_starts.size(), frames_read) << "the test read more STATE frames than the daemon logged";
  expect_periodic(state_starts, 0.1, "STATE");
  const StampedStream requests = logged_stream(run.run_path("serial-scrtv4.log"), false);
  const std::string rate_10 = as_string(lucl_frame(0x01, {10}));
  const auto at = requests.bytes.find(rate_10);
  ASSERT_NE(at, std::string::npos) << "no STATE [10] in serial-scrtv4.log";
  EXPECT_LE(state_starts.front() - requests.t[at], 1.0) << "first STATE after STATE [10], virtual time";
}

TEST(SerialDevicesEndToEnd, Scrtv4StartupThenFinCommandsAt80HzAndStateAt10Hz) {
  BridgeRun run("lauv-e2e-serial-scrtv4", {.devices = {"scrtv4"}});
  // scrtv4.md: start-up replies within 1 s; the twin answers in 1 ms.
  TimingStats stats("scrtv4", 115200, 0.001);
  const int fd = open_like_a_driver(run.tty("scrtv4"), B115200);
  ASSERT_GE(fd, 0) << run.output();
  run.wait_past_boot(0.2);
  ServoCalibration cal;
  std::vector<TimedBytes> first;
  ASSERT_NO_FATAL_FAILURE(start_up(fd, stats, cal, first));
  StampedStream stream;
  ASSERT_NO_FATAL_FAILURE(command_the_fins_for_10_s(fd, cal, first, stream));
  ::close(fd);
  const TruthLog truth = run.stop_and_read_truth();
  ASSERT_FALSE(truth.empty());

  std::string problem;
  const auto frames = lucl_frames(stream, problem);
  EXPECT_TRUE(problem.empty()) << problem;
  ASSERT_GE(frames.size(), 95u);  // 10 s at 10 Hz
  std::vector<double> state_sim_s;
  ASSERT_NO_FATAL_FAILURE(expect_the_states_as_logged_and_true(run, frames, truth, cal, stats, state_sim_s));
  double worst_deg = 0;
  ASSERT_NO_FATAL_FAILURE(expect_the_fins_to_follow_the_commands(run, truth, cal, worst_deg));
  ASSERT_NO_FATAL_FAILURE(expect_states_at_10_hz_in_virtual_time(run, state_sim_s, frames.size()));
  stats.expect_latency(3);
  stats.expect_long_replies(90);
  expect_paced_in_log(run, "serial-scrtv4.log", 115200, false, 90);
  std::printf("%s; fin tracking 50 ms after a command: max %.2f deg\n", stats.summary().c_str(), worst_deg);
  const std::string decoded = run.run_file("serial-scrtv4.decoded.log");
  EXPECT_NE(decoded.find("D>dev SERVO_SET servo 0 demand 100 -> device +0.0 deg, fin +0.0 deg"), std::string::npos);
  EXPECT_NE(decoded.find("dev>D STATE P="), std::string::npos);
}

}  // namespace
}  // namespace lauv::test
