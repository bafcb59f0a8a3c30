// A flood on a command ID (cangen with no gap, as the issue reproduced it) against
// `lauv-hil run` in real time on vcan0 (User-Mode Linux through tools/with-vcan where the
// kernel has no CAN): the bridge keeps stepping, takes its receive budget per step and lets
// the kernel's queue overflow (SO_RXQ_OVFL), and accounts for every frame that reached its
// socket: received (each in can.log) + kernel overflow = frames sent.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <iostream>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_run.h"
#include "child_process.h"
#include "dbc.h"
#include "run_command.h"
#include "test_can_socket.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

constexpr int kFloodFrames = 100000;

nlohmann::json links(const std::string& run) {
  const auto r = run_command(fmt::format("{} ctl --socket {}/control.sock links", binary_path("lauv-hil"), run));
  if (r.exit_code != 0) return {};
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  return j.is_discarded() ? nlohmann::json() : j["links"][0];
}

// Waits until the CAN link's rx_frames stops changing for `quiet_s` (the backlog drained).
std::uint64_t wait_until_received_settles(const std::string& run, double quiet_s, double timeout_s) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::uint64_t last = ~0ull;
  auto since = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < give_up) {
    const auto l = links(run);
    const std::uint64_t now = l.is_null() ? ~0ull : l["rx_frames"].get<std::uint64_t>();
    if (now != last) {
      last = now;
      since = std::chrono::steady_clock::now();
    } else if (std::chrono::steady_clock::now() - since > std::chrono::duration<double>(quiet_s)) {
      return now;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return last;
}

std::size_t count_lines_with(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) n += line.find(needle) != std::string::npos ? 1 : 0;
  return n;
}

TEST(CanFloodEndToEnd, AFloodOnACommandIdIsBudgetedCountedAndLoggedWhileTheBridgeKeepsStepping) {
  const std::string dir = ::testing::TempDir() + "/lauv-e2e-can-flood";
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string run = dir + "/run";
  const can::Database dbc = can::Database::load_file(source_path("can-defs/lauv.dbc"));
  BridgeRun bridge(ExistingFolder{dir}, BridgeRunOptions{});
  TestCanSocket bus("vcan0");
  ASSERT_TRUE(bus.receive_id(dbc.message("AHRS_Euler").id, 20.0)) << read_file(dir + "/bridge.out");  // it is up

  // cangen on OBC_ThrusterCmd (0x010) with no gap and random payloads, a fixed number of frames.
  const auto flood = run_command(fmt::format("cangen vcan0 -g 0 -I 010 -L 8 -D r -n {} 2>&1", kFloodFrames));
  ASSERT_EQ(flood.exit_code, 0) << flood.out;
  ASSERT_TRUE(bridge.running()) << read_file(dir + "/bridge.out");
  // The backlog drains; then one probe (OBC_FinCmd) carries the kernel's final drop count.
  wait_until_received_settles(run, 0.5, 60.0);
  can::CanFrame probe = can::make_frame(dbc.message("OBC_FinCmd"));
  bus.send(probe);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  nlohmann::json l;
  do {
    l = links(run);
  } while (std::chrono::steady_clock::now() < give_up &&
           (l.is_null() || l["rx_frames"].get<std::uint64_t>() + l["rx_kernel_overflow"].get<std::uint64_t>() < kFloodFrames + 1u));

  const auto stop_start = std::chrono::steady_clock::now();
  EXPECT_EQ(bridge.stop(), 0) << bridge.output();
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - stop_start).count();
  EXPECT_LT(stop_s, 5.0);

  const auto summary = nlohmann::json::parse(read_file(run + "/summary.json"));
  const auto& b = summary["bus"];
  const auto received = b["rx_frames"].get<std::uint64_t>();
  const auto overflow = b["rx_kernel_overflow"].get<std::uint64_t>();
  std::cout << fmt::format("cangen sent {} frames: received {}, kernel overflow {}, budget deferrals {}; SIGTERM to exit {:.2f} s\n",
                           kFloodFrames, received, overflow, b["rx_budget_deferrals"].get<std::uint64_t>(), stop_s);
  // Every frame that reached the socket: received or dropped by the kernel's full queue.
  EXPECT_EQ(received + overflow, kFloodFrames + 1u) << b.dump();
  EXPECT_GT(b["rx_budget_deferrals"].get<std::uint64_t>(), 0u) << "the flood never exceeded the budget: " << b.dump();
  // Every received frame is in can.log.
  const std::string can_log = read_file(run + "/can.log");
  EXPECT_EQ(count_lines_with(can_log, " vcan0 010#") + count_lines_with(can_log, " vcan0 011#"), received);
  EXPECT_EQ(count_lines_with(can_log, " vcan0 011#"), 1u);  // the probe
  // issue 10: every flood frame received (R), and can.log in time order but for the lines
  // summary.json counts as too late for the reorder window (each late line makes at most one
  // step back in the file).
  EXPECT_EQ(count_lines_with(can_log, " vcan0 010#") + count_lines_with(can_log, " vcan0 011#"),
            count_lines_with(can_log, " R"));
  std::istringstream lines(can_log);
  std::string line, last_stamp;
  std::uint64_t steps_back = 0;
  while (std::getline(lines, line)) {
    const std::string stamp = line.substr(1, line.find(')') - 1);  // "SECONDS.MICROS": same width, compared as text
    if (!last_stamp.empty() && stamp < last_stamp) ++steps_back;
    last_stamp = stamp;
  }
  const auto out_of_order = summary["can_log_out_of_order"].get<std::uint64_t>();
  std::cout << fmt::format("can.log: {} steps back in time, {} lines later than the 1-s window\n", steps_back, out_of_order);
  EXPECT_LE(steps_back, out_of_order);
  EXPECT_EQ(can_log.back(), '\n');

  const auto timing = nlohmann::json::parse(read_file(run + "/timing.json"));
  const double lateness_max_s = timing["metrics"]["step_lateness"]["max_s"].get<double>();
  std::cout << fmt::format("step lateness max under the flood: {:.1f} ms (p99 {:.1f} ms)\n", lateness_max_s * 1e3,
                           timing["metrics"]["step_lateness"]["p99_s"].get<double>() * 1e3);
  RecordProperty("step_lateness_max_ms", std::to_string(lateness_max_s * 1e3));
  // Generous: inside UML cangen and the bridge share one virtual CPU (0.1-0.8 s measured on a
  // loaded 2-core host; the unbudgeted loop stalled 34 s).
  EXPECT_LT(lateness_max_s, 2.0);
}

}  // namespace
}  // namespace lauv::test
