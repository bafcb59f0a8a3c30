// Input on arrival, through the user's path (`lauv-hil run --realtime`, serial twins on
// ptys, this process as the on-board driver): requests are written at random phases against
// the bridge's 10 ms physics step, and the bridge's own logs must show that
//  - a 3DM-GX3 poll's reply starts exactly the device's latency after the poll arrived
//    (the traffic log's virtual times), not at the next step;
//  - an SCRTv4 fin command moves the fin from its arrival time: in truth.csv the fin has
//    slewed for (step end - arrival) in the step the command arrived in.
// Both are facts of the virtual timeline, so they hold on a loaded host; how late the bytes
// are on the wall is the benchmark's business (tools/rt-report).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "bridge_facts.h"
#include "config/bridge_config.h"
#include "driver_protocols.h"
#include "microstrain_3dm_gx3_twin.h"
#include "pty_driver.h"
#include "bridge_run.h"
#include "serial_traffic_log.h"
#include "test_paths.h"
#include "truth_log.h"

namespace lauv::test {
namespace {

constexpr double kStep_s = 0.01;
bool on_step_grid(double t_s) {
  const double phase = std::fmod(t_s, kStep_s);
  return phase < 2e-6 || kStep_s - phase < 2e-6;
}

TEST(ArrivalTiming, Gx3PollIsAnsweredAtItsArrivalPlusTheDeviceLatencyAtAnyPhaseOfTheStep) {
  const double latency_s = bridge::load_bridge_config(source_path("config/lauv.yaml"))
                               .devices.params<shim::Microstrain3dmGx3Params>("serial/ahrs")
                               .reply_latency_s;
  BridgeRun run("lauv-e2e-arrival-ahrs", {.devices = {"ahrs"}});
  const int fd = open_like_a_driver(run.tty("ahrs"), B115200, 10.0);
  ASSERT_GE(fd, 0) << run.output();
  // The device boots silent: poll until it answers (a fact, not a sleep).
  const std::uint8_t poll = 0xCC;
  bool answering = false;
  for (int i = 0; i < 200 && !answering; ++i) {
    write_all(fd, &poll, 1);
    answering = read_exactly(fd, 79, 0.1).size() == 79;
  }
  ASSERT_TRUE(answering) << run.output();
  flush_input(fd);
  std::mt19937 random(12345);
  std::uniform_real_distribution<double> gap_s(0.011, 0.029);  // every phase of the 10 ms step
  constexpr int kPolls = 120;
  int answered = 0;
  for (int i = 0; i < kPolls; ++i) {
    std::this_thread::sleep_for(std::chrono::duration<double>(gap_s(random)));  // pacing the poller, not waiting for a result
    write_all(fd, &poll, 1);
    answered += read_exactly(fd, 79, 2.0).size() == 79 ? 1 : 0;
  }
  ::close(fd);
  EXPECT_EQ(run.stop(), 0) << run.output();
  EXPECT_EQ(answered, kPolls);

  // Every poll in the traffic log, and the reply after it: reply start - arrival = latency.
  const auto lines = load_serial_log(run.run_path("serial-ahrs.log"));
  int checked = 0, off_grid = 0;
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
    if (lines[i].from_device || lines[i].bytes != std::string(1, '\xCC') || !lines[i + 1].from_device) continue;
    ++checked;
    EXPECT_NEAR(lines[i + 1].t_sim_s - lines[i].t_sim_s, latency_s, 2.5e-6) << "poll at t = " << lines[i].t_sim_s;
    off_grid += on_step_grid(lines[i].t_sim_s) ? 0 : 1;
  }
  EXPECT_GE(checked, kPolls);
  // The arrivals are stamped when they came, not at a step: nearly all fall between steps.
  EXPECT_GE(off_grid, checked * 9 / 10) << checked << " polls";
}

TEST(ArrivalTiming, Scrtv4FinCommandMovesTheFinFromItsArrivalTimeInTheTruth) {
  const auto config = bridge::load_bridge_config(source_path("config/lauv.yaml"));
  const double slew_rad_s = config.simulation.vehicle.tail.slew_rate_rad_s;
  BridgeRun run("lauv-e2e-arrival-scrtv4", {.devices = {"scrtv4"}});
  const int fd = open_like_a_driver(run.tty("scrtv4"), B115200, 10.0);
  ASSERT_GE(fd, 0) << run.output();
  // Booted once CHECK_FUSES is answered.
  bool answering = false;
  for (int i = 0; i < 200 && !answering; ++i) {
    write_all(fd, lucl_frame(0x0C));
    answering = !read_exactly(fd, 5, 0.1).empty();
  }
  ASSERT_TRUE(answering) << run.output();
  std::mt19937 random(777);
  std::uniform_real_distribution<double> gap_s(0.40, 0.45);  // long enough for the fin to settle
  constexpr int kCommands = 12;
  for (int i = 0; i < kCommands; ++i) {
    std::this_thread::sleep_for(std::chrono::duration<double>(gap_s(random)));
    // Servo 0 to +10 / -10 deg (R 200 over E- 40 + E+ 40: demand 125 / 75).
    write_all(fd, lucl_frame(0x09, {0, static_cast<std::uint8_t>(i % 2 == 0 ? 125 : 75)}));
  }
  // Before the stop: the daemon has taken every command and stepped 0.2 s past the last (its slew).
  const auto servo_sets = [&] {
    const std::string text = run.run_file("serial-scrtv4.decoded.log");
    int n = 0;
    for (auto at = text.find("SERVO_SET servo 0"); at != std::string::npos; at = text.find("SERVO_SET servo 0", at + 1)) ++n;
    return n;
  };
  ASSERT_TRUE(wait_until([&] { return servo_sets() >= kCommands; })) << run.output();
  ASSERT_TRUE(wait_for_sim_time_to_advance(run.run_dir(), 0.2)) << run.output();
  ::close(fd);
  EXPECT_EQ(run.stop(), 0) << run.output();

  // The commands' arrival (virtual) times, from the decoded log.
  std::vector<double> arrivals_s;
  std::istringstream decoded(run.run_file("serial-scrtv4.decoded.log"));
  for (std::string line; std::getline(decoded, line);)
    if (line.find("SERVO_SET servo 0") != std::string::npos) arrivals_s.push_back(std::stod(line));
  ASSERT_EQ(arrivals_s.size(), static_cast<std::size_t>(kCommands));
  // truth.csv: t_sim and fin0_rad.
  std::vector<std::pair<double, double>> fin0;
  const TruthLog truth = TruthLog::load(run.run_path("truth.csv"));
  for (const TruthRow& r : truth.rows()) fin0.emplace_back(r.t_sim_s, r.fin_rad[0]);
  int off_grid = 0;
  for (double t_a : arrivals_s) {
    std::size_t k = 0;
    while (k + 1 < fin0.size() && fin0[k + 1].first <= t_a + 1e-9) ++k;
    ASSERT_LT(k + 1, fin0.size());
    ASSERT_GE(k, 1u);
    const double t_end = fin0[k + 1].first;
    // At rest before, then slewing for exactly (step end - arrival) in the arrival's step.
    EXPECT_NEAR(fin0[k].second, fin0[k - 1].second, 2e-5) << "t = " << t_a;
    EXPECT_NEAR(std::abs(fin0[k + 1].second - fin0[k].second), slew_rad_s * (t_end - t_a), 3e-5 + slew_rad_s * 2e-6)
        << "command at t = " << t_a << ", step end " << t_end;
    off_grid += on_step_grid(t_a) ? 0 : 1;
  }
  EXPECT_GE(off_grid, kCommands - 2);
}

}  // namespace
}  // namespace lauv::test
