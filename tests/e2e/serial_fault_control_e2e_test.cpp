// The control socket live on a run with serial twins on ptys, this test playing the BROOM's
// and the GPS's on-board drivers: add-fault, faults, clear-fault, pause/resume and bad
// requests, judged in the replies and on the wire (the drop counted exactly, nothing during
// the pause); error_reply through the socket as the Keller's driver sees it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_facts.h"
#include "driver_protocols.h"
#include "pty_driver.h"
#include "run_command.h"
#include "run_logs.h"
#include "bridge_run.h"
#include "serial_driver_checks.h"
#include "test_files.h"
#include "test_paths.h"
#include "truth_log.h"

namespace lauv::test {
namespace {

// Inside a window: keep clear of its edges by this much (the fault switches at a 10 ms step,
// a reply in flight at the edge is either side of it).
constexpr double kEdge_s = 0.05;

struct CtlResult {
  int exit_code = -1;
  std::string out, err;
  nlohmann::json reply;  // with --json: the reply line
  double t_before_s = 0, t_after_s = 0;
};

CtlResult ctl(const std::string& socket, const std::string& words) {
  CtlResult r;
  r.t_before_s = wall_now_s();
  const auto c = run_command(fmt::format("{} ctl --socket {} {}", binary_path("lauv-hil"), socket, words));
  r.t_after_s = wall_now_s();
  r.exit_code = c.exit_code;
  r.out = c.out;
  r.err = c.err;
  r.reply = nlohmann::json::parse(c.out, nullptr, false);
  return r;
}

// The driver: ACTUATE every 100 ms (DUNE's rate), the reply read until the next tick.
struct Exchange {
  double request_s;
  std::vector<TimedBytes> rx;
  int replies = 0;  // complete 10-byte ACTUATE replies
};

// What the drivers received and the control client was answered through the session.
struct LiveSession {
  std::vector<Exchange> exchanges;
  std::vector<TimedBytes> gps_rx;
  CtlResult added, listed, cleared, listed_after, bad_kind, bad_device, bad_id, set_period, paused, status_1, status_2, resumed;
};

// The drivers on both lines while the control client adds, lists and clears a drop on the
// BROOM, sends bad requests, pauses and resumes.
void drive_and_control(BridgeRun& run, LiveSession& s) {
  auto& exchanges = s.exchanges;
  auto& gps_rx = s.gps_rx;
  const std::string socket = run.run_path("control.sock");
  const int broom = open_like_a_driver(run.tty("broom"), B115200);
  const int gps = open_like_a_driver(run.tty("gps"), B57600);
  ASSERT_GE(broom, 0) << run.output();
  ASSERT_GE(gps, 0) << run.output();
  ASSERT_TRUE(wait_for_sim_time(run.run_dir(), 0.25)) << run.output();  // the BROOM boots (0.2 s)
  flush_input(broom);

  std::mutex gps_mutex;
  std::atomic<bool> done{false};
  const auto actuate = lucl_frame(0x02, {0xC3, 0x6A});
  std::thread driver([&] {
    const double t0 = wall_now_s();
    for (int tick = 0; !done; ++tick) {
      while (wall_now_s() < t0 + 0.1 * tick) std::this_thread::sleep_for(std::chrono::microseconds(300));
      Exchange e{write_all(broom, actuate), {}, 0};
      e.rx = read_chunks_for(broom, t0 + 0.1 * (tick + 1) - 0.002 - wall_now_s());
      const std::string got = joined(e.rx);
      for (std::size_t i = 0; i + 10 <= got.size(); i += 10) e.replies += got.compare(i, 3, "\x2A\x07\x02") == 0 ? 1 : 0;
      exchanges.push_back(std::move(e));
    }
  });
  std::thread gps_reader([&] {
    while (!done) {
      auto chunks = read_chunks_for(gps, 0.1);
      std::lock_guard<std::mutex> lock(gps_mutex);
      gps_rx.insert(gps_rx.end(), chunks.begin(), chunks.end());
    }
  });
  const auto at = [&](double t_s) {
    const double until = wall_now_s() + t_s;
    while (wall_now_s() < until) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  };

  at(1.5);
  // Every 2nd BROOM reply lost, from now until cleared.
  s.added = ctl(socket, R"(--json add-fault --json '{"name": "live-drop", "kind": "drop", "target": {"device": "broom"}, "params": {"every_nth": 2}}')");
  at(1.5);
  s.listed = ctl(socket, "--json faults");
  at(0.5);
  s.cleared = ctl(socket, "--json clear-fault 1");
  at(0.5);
  s.listed_after = ctl(socket, "--json faults");
  // Bad requests: exit status 1, the reason on stderr, the run goes on.
  s.bad_kind = ctl(socket, R"(add-fault --json '{"kind": "explode", "target": {"device": "broom"}}')");
  s.bad_device = ctl(socket, R"(add-fault --json '{"kind": "drop", "target": {"device": "sonar"}}')");
  s.bad_id = ctl(socket, "clear-fault 99");
  s.set_period = ctl(socket, "--json set status_period_s 0.5");
  at(1.0);
  s.paused = ctl(socket, "--json pause");
  at(1.0);
  s.status_1 = ctl(socket, "--json status");
  at(0.5);
  s.status_2 = ctl(socket, "--json status");
  at(0.5);
  s.resumed = ctl(socket, "--json resume");
  at(2.0);
  done = true;
  driver.join();
  gps_reader.join();
  ::close(broom);
  ::close(gps);
  ASSERT_EQ(run.stop(), 0) << run.output();
}

// The control replies.
void expect_the_control_replies(const LiveSession& s) {
  const CtlResult& added = s.added;
  const CtlResult& listed = s.listed;
  const CtlResult& cleared = s.cleared;
  const CtlResult& listed_after = s.listed_after;
  const CtlResult& bad_kind = s.bad_kind;
  const CtlResult& bad_device = s.bad_device;
  const CtlResult& bad_id = s.bad_id;
  const CtlResult& set_period = s.set_period;
  const CtlResult& paused = s.paused;
  const CtlResult& status_1 = s.status_1;
  const CtlResult& status_2 = s.status_2;
  const CtlResult& resumed = s.resumed;
  ASSERT_EQ(added.exit_code, 0) << added.err;
  ASSERT_TRUE(added.reply.is_object()) << added.out;
  EXPECT_EQ(added.reply["result"]["ids"], nlohmann::json::array({1})) << added.out;
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  const auto& live = listed.reply["result"]["faults"];
  ASSERT_EQ(live.size(), 1u) << listed.out;
  EXPECT_EQ(live[0]["name"], "live-drop");
  EXPECT_EQ(live[0]["kind"], "drop");
  EXPECT_EQ(live[0]["state"], "active");
  EXPECT_EQ(live[0]["origin"].get<std::string>().rfind("control socket", 0), 0u) << listed.out;
  // 1.5 s at 10 Hz: every 2nd of ~15 replies so far.
  EXPECT_GE(live[0]["frames_touched"].get<int>(), 5) << listed.out;
  EXPECT_LE(live[0]["frames_touched"].get<int>(), 10) << listed.out;
  EXPECT_EQ(cleared.exit_code, 0) << cleared.err;
  const auto& after = listed_after.reply["result"]["faults"];
  ASSERT_EQ(after.size(), 1u) << listed_after.out;
  EXPECT_EQ(after[0]["state"], "cleared");
  EXPECT_EQ(bad_kind.exit_code, 1);
  EXPECT_NE(bad_kind.err.find("unknown fault kind 'explode'"), std::string::npos) << bad_kind.err;
  EXPECT_EQ(bad_device.exit_code, 1);
  EXPECT_NE(bad_device.err.find("this run has no device 'sonar'"), std::string::npos) << bad_device.err;
  EXPECT_NE(bad_device.err.find("broom"), std::string::npos) << "names the devices it has: " << bad_device.err;
  EXPECT_EQ(bad_id.exit_code, 1);
  EXPECT_NE(bad_id.err.find("no fault with id 99"), std::string::npos) << bad_id.err;
  EXPECT_EQ(set_period.exit_code, 0) << set_period.err;
  ASSERT_EQ(paused.exit_code, 0) << paused.err;
  EXPECT_EQ(paused.reply["result"]["paused"], true);
  EXPECT_EQ(status_1.reply["result"]["paused"], true) << status_1.out;
  EXPECT_EQ(status_1.reply["result"]["t_sim_s"], status_2.reply["result"]["t_sim_s"]) << "virtual time stands still";
  EXPECT_EQ(status_1.reply["result"]["t_sim_s"], paused.reply["result"]["t_sim_s"]);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(resumed.reply["result"]["paused"], false);

}

// The drop on the wire: before, every ACTUATE answered; while active, answered and
// unanswered alternate and the unanswered ones are exactly frames_touched; after the
// clear, every one answered again (up to the pause).
void expect_the_drop_on_the_wire(const BridgeRun& run, const LiveSession& s) {
  const auto& exchanges = s.exchanges;
  const CtlResult& cleared = s.cleared;
  const CtlResult& paused = s.paused;
  const auto& live = s.listed.reply["result"]["faults"];
  const int touched = s.listed_after.reply["result"]["faults"][0]["frames_touched"].get<int>();
  const auto w = fault_windows(run.run_path("events.jsonl"));
  ASSERT_EQ(w.count("live-drop"), 1u);
  const FaultWindow& drop = w.at("live-drop");
  int before_ok = 0, before_n = 0, in_ok = 0, in_n = 0, alternations = 0, unanswered_all = 0, after_ok = 0, after_n = 0;
  int previous = -1;
  for (const auto& e : exchanges) {
    const double t = e.request_s;
    if (t < drop.on_wall_s - 0.1) {
      ++before_n;
      before_ok += e.replies == 1 ? 1 : 0;
    } else if (t > drop.on_wall_s - 0.1 && t < drop.off_wall_s + 0.1) {
      unanswered_all += e.replies == 0 ? 1 : 0;
      if (drop.contains(t, kEdge_s)) {
        ++in_n;
        in_ok += e.replies == 1 ? 1 : 0;
        if (previous >= 0 && (e.replies == 1) != (previous == 1)) ++alternations;
        previous = e.replies;
      }
    } else if (t > drop.off_wall_s + 0.1 && t < paused.t_before_s - 0.1) {
      ++after_n;
      after_ok += e.replies == 1 ? 1 : 0;
    }
  }
  EXPECT_GE(before_n, 10);
  EXPECT_EQ(before_ok, before_n);
  EXPECT_GE(in_n, 15);
  EXPECT_EQ(alternations, in_n - 1) << in_ok << " of " << in_n << " answered";
  EXPECT_EQ(unanswered_all, touched);
  EXPECT_EQ(serial_fault_marks(read_file(run.run_path("faults.log")), "broom", 1, "live-drop").size(), static_cast<std::size_t>(touched));
  EXPECT_GE(after_n, 10);
  EXPECT_EQ(after_ok, after_n);
  EXPECT_GE(drop.off_wall_s, cleared.t_before_s - 0.02);
  EXPECT_LE(drop.off_wall_s, cleared.t_after_s + 0.02);
  std::printf("live drop: %d of %d ACTUATEs answered while active, %d unanswered in all, frames_touched %d (listed %d while "
              "active)\n",
              in_ok, in_n, unanswered_all, touched, live[0]["frames_touched"].get<int>());
}

// pause: no step, so no truth row and not one byte on either line (the GPS's 1 Hz epochs
// stop too) until resume; virtual time goes on from where it stood.
void expect_nothing_during_the_pause(const BridgeRun& run, const LiveSession& s) {
  const auto& exchanges = s.exchanges;
  const auto& gps_rx = s.gps_rx;
  const CtlResult& paused = s.paused;
  const CtlResult& resumed = s.resumed;
  const double quiet_from = paused.t_after_s + 0.02, quiet_to = resumed.t_before_s;
  ASSERT_GT(quiet_to - quiet_from, 1.5);
  for (const auto& e : exchanges)
    for (const auto& c : e.rx) EXPECT_FALSE(c.t_wall_s > quiet_from && c.t_wall_s < quiet_to) << "BROOM bytes during the pause";
  int gps_before = 0, gps_during = 0, gps_after = 0;
  for (const auto& c : gps_rx) {
    gps_before += c.t_wall_s < paused.t_before_s ? 1 : 0;
    gps_during += c.t_wall_s > quiet_from && c.t_wall_s < quiet_to ? 1 : 0;
    gps_after += c.t_wall_s > resumed.t_after_s ? 1 : 0;
  }
  EXPECT_GT(gps_before, 0);
  EXPECT_EQ(gps_during, 0);
  EXPECT_GT(gps_after, 0);
  const TruthLog truth = TruthLog::load(run.run_path("truth.csv"));
  const auto& rows = truth.rows();
  std::size_t gaps = 0, rows_in_pause = 0, uneven_steps = 0;
  ASSERT_GT(rows.size(), 500u);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    rows_in_pause += rows[i].t_wall_s > quiet_from && rows[i].t_wall_s < quiet_to ? 1 : 0;
    uneven_steps += std::abs(rows[i].t_sim_s - rows[i - 1].t_sim_s - 0.01) > 1e-6 ? 1 : 0;
    if (rows[i].t_wall_s - rows[i - 1].t_wall_s > 1.0) {
      ++gaps;
      EXPECT_GE(rows[i].t_wall_s - rows[i - 1].t_wall_s, quiet_to - quiet_from);
      EXPECT_NEAR(rows[i - 1].t_sim_s, paused.reply["result"]["t_sim_s"].get<double>(), 0.0105);
      std::printf("pause: t_wall gap %.3f s between truth rows at t_sim %.2f and %.2f\n", rows[i].t_wall_s - rows[i - 1].t_wall_s,
                  rows[i - 1].t_sim_s, rows[i].t_sim_s);
    }
  }
  EXPECT_EQ(gaps, 1u);
  EXPECT_EQ(rows_in_pause, 0u) << "truth rows during the pause";
  EXPECT_EQ(uneven_steps, 0u) << "t_sim advances by one 10 ms step per row, the pause included";
  // After the resume the BROOM answers again.
  int answered_after_resume = 0;
  for (const auto& e : exchanges) answered_after_resume += e.request_s > resumed.t_after_s + 0.2 && e.replies == 1 ? 1 : 0;
  EXPECT_GE(answered_after_resume, 10);
}

TEST(SerialFaultEndToEnd, LiveControlAddsListsAndClearsASerialFaultPausesAndRejectsBadRequests) {
  BridgeRun run("lauv-e2e-serial-faults-live", {.devices = {"broom", "gps"}});
  LiveSession s;
  ASSERT_NO_FATAL_FAILURE(drive_and_control(run, s));
  ASSERT_NO_FATAL_FAILURE(expect_the_control_replies(s));
  ASSERT_NO_FATAL_FAILURE(expect_the_drop_on_the_wire(run, s));
  ASSERT_NO_FATAL_FAILURE(expect_nothing_during_the_pause(run, s));
}

// error_reply through the control socket, as the Keller driver sees it: every F73 answered
// with the exception (keller.md's vector `FA C9 02 60 86`), the local echo untouched; after
// clear-fault the readings come back. The GX3's protocol has no error replies: refused.
TEST(SerialFaultEndToEnd, ErrorReplyFaultGivesTheProtocolsExceptionUntilCleared) {
  BridgeRun run("lauv-e2e-serial-faults-error-reply", {.devices = {"keller", "ahrs"}});
  const std::string socket = run.run_path("control.sock");
  const int keller = open_like_a_driver(run.tty("keller"), B9600);
  ASSERT_GE(keller, 0) << run.output();
  ASSERT_TRUE(wait_for_sim_time(run.run_dir(), 0.5)) << run.output();  // the cell powers up
  const std::vector<std::uint8_t> f48{0xFA, 0x30, 0x04, 0x43}, p1{0xFA, 0x49, 0x01, 0xA1, 0xA7};
  auto exchange = [&](const std::vector<std::uint8_t>& request, std::size_t reply_bytes) {
    write_all(keller, request);
    return read_exactly(keller, request.size() + reply_bytes, 2.0);
  };
  ASSERT_EQ(exchange(f48, 10).size(), 14u);
  const std::string normal = exchange(p1, 9);
  ASSERT_EQ(normal.size(), 14u);
  EXPECT_EQ(static_cast<std::uint8_t>(normal[6]), 0x49);

  const CtlResult added = ctl(socket, R"(--json add-fault --json '{"kind": "error_reply", "target": {"device": "keller"}}')");
  ASSERT_EQ(added.exit_code, 0) << added.err << added.out;
  ASSERT_TRUE(wait_for_sim_time_to_advance(run.run_dir(), 0.02));  // takes effect at the next step
  const std::string refused = exchange(p1, 5);
  const std::string expected = std::string("\xFA\x49\x01\xA1\xA7", 5) + std::string("\xFA\xC9\x02\x60\x86", 5);
  EXPECT_EQ(refused, expected);

  const CtlResult cleared = ctl(socket, "--json clear-fault 1");
  ASSERT_EQ(cleared.exit_code, 0) << cleared.err;
  ASSERT_TRUE(wait_for_sim_time_to_advance(run.run_dir(), 0.02));
  const std::string back = exchange(p1, 9);
  ASSERT_EQ(back.size(), 14u);
  EXPECT_EQ(static_cast<std::uint8_t>(back[6]), 0x49);

  const CtlResult gx3 = ctl(socket, R"(add-fault --json '{"kind": "error_reply", "target": {"device": "ahrs"}}')");
  EXPECT_EQ(gx3.exit_code, 1);
  EXPECT_NE(gx3.err.find("has no error replies"), std::string::npos) << gx3.err;
  ::close(keller);
  EXPECT_EQ(run.stop(), 0) << run.output();
}

}  // namespace
}  // namespace lauv::test
