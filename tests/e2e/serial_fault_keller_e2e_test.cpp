// Fault injection on the Keller's serial link, seen from outside: `lauv-hil run` with the
// Keller on a pty, this test playing its on-board driver (keller.md). Each fault kind is
// switched on in its own window of one run by a scenario; the windows are read back from the
// run's events.jsonl (fault_on / fault_off, CLOCK_REALTIME t_wall) and what the driver received
// inside each is judged: replies lost (counted exactly against every_nth), late, truncated,
// buried in garbage, garbled, missing; readings biased and frozen against truth.csv; the Keller
// uninitialised after a reboot.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <numeric>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "bridge_facts.h"
#include "driver_protocols.h"
#include "keller_driver_view.h"
#include "pty_driver.h"
#include "run_logs.h"
#include "bridge_run.h"
#include "serial_driver_checks.h"
#include "test_files.h"
#include "truth_log.h"

namespace lauv::test {
namespace {

// Inside a window: keep clear of its edges by this much (the fault switches at a 10 ms step,
// a reply in flight at the edge is either side of it).
constexpr double kEdge_s = 0.05;

// The Keller run's schedule (virtual seconds): one 2 s window per fault, 0.5 s healthy between.
constexpr const char* kKellerScenario = R"(name: keller-serial-faults
description: one window per serial fault kind on the Keller link, for the end-to-end test
faults:
  - {name: k-drop, kind: drop, target: {device: keller}, params: {every_nth: 2}, trigger: {at_s: 2.0}, duration_s: 2}
  - {name: k-delay, kind: delay, target: {device: keller}, params: {delay_s: 0.2}, trigger: {at_s: 4.5}, duration_s: 2}
  - {name: k-truncate, kind: corrupt, target: {device: keller}, params: {mode: truncate, keep_bytes: 4}, trigger: {at_s: 7.0}, duration_s: 2}
  - {name: k-garbage, kind: garbage, target: {device: keller}, params: {rate_hz: 20}, trigger: {at_s: 9.5}, duration_s: 2}
  - {name: k-baud, kind: baud_mismatch, target: {device: keller}, params: {baud: 19200}, trigger: {at_s: 12.0}, duration_s: 2}
  - {name: k-silence, kind: silence, target: {device: keller}, trigger: {at_s: 14.5}, duration_s: 2}
  - {name: k-bias, kind: bias, target: {device: keller, field: depth_m}, params: {value: 1.0}, trigger: {at_s: 17.0}, duration_s: 2}
  - {name: k-frozen, kind: frozen, target: {device: keller}, trigger: {at_s: 19.5}, duration_s: 2}
  - {name: k-reboot, kind: reboot, target: {device: keller}, trigger: {at_s: 22.0}}
)";

// Polls alternate P1 and TOB1 every 0.15 s: a reply 0.2 s late lands after the next poll (the
// other channel), never after the one after it, so each reply is attributed to its own poll.
constexpr double kKellerPeriod_s = 0.15;


// What the driver sent and received through one run of kKellerScenario, and the run's logs.
struct KellerFaultRun {
  KellerFaultRun() = default;
  KellerFaultRun(const KellerFaultRun&) = delete;  // polls point into sent and items
  KellerFaultRun& operator=(const KellerFaultRun&) = delete;

  std::vector<Sent> sent;
  StampedStream stream;
  double first_exception_s = 0, second_f48_s = 0;
  std::map<std::string, FaultWindow> w;
  TruthLog truth;
  std::string marks;  // faults.log
  std::map<std::string, std::uint64_t> touched;
  std::vector<Recognised> items;
  std::vector<PollView> polls;
  std::vector<double> healthy_latency_s;  // sorted

  // The polls (not the F48s) whose request went out inside a window.
  std::vector<const PollView*> inside(const std::string& fault, double margin_before_off_s = kEdge_s) const {
    std::vector<const PollView*> v;
    const FaultWindow& win = w.at(fault);
    for (const auto& p : polls)
      if (p.sent->request != kF48 && p.sent->t_wall_s >= win.on_wall_s + kEdge_s && p.sent->t_wall_s <= win.off_wall_s - margin_before_off_s)
        v.push_back(&p);
    return v;
  }
  bool in_any_window(double t_wall_s) const {
    for (const auto& [name, win] : w)
      if (t_wall_s >= win.on_wall_s - 0.02 && t_wall_s <= (name == "k-reboot" ? second_f48_s + 0.05 : win.off_wall_s + 0.3)) return true;
    return false;
  }
};

// Activation, then polls until the reboot's exception replies have been seen for 0.6 s, then
// F48 again (as DUNE re-initialises), then 1 s more; then the run's logs.
void poll_through_the_faults(BridgeRun& run, KellerFaultRun& keller) {
  auto& sent = keller.sent;
  auto& stream = keller.stream;
  double& first_exception_s = keller.first_exception_s;
  double& second_f48_s = keller.second_f48_s;
  const int fd = open_like_a_driver(run.tty("keller"), B9600);
  ASSERT_GE(fd, 0) << run.output();
  ASSERT_TRUE(wait_for_sim_time(run.run_dir(), 0.15)) << run.output();  // boot (0.1 s), in virtual time
  flush_input(fd);

  const auto send = [&](const std::string& request) { sent.push_back({write_all(fd, request), request}); };
  // Activation: F48 (first since power-on: STAT 0).
  send(kF48);
  stream.add(read_chunks_for(fd, 0.1));
  // Polls until the reboot's exception replies have been seen for 0.6 s, then F48 again
  // (as DUNE re-initialises), then 1 s more.
  const double t_start = wall_now_s();
  for (int tick = 0; tick < 400; ++tick) {
    while (wall_now_s() < t_start + kKellerPeriod_s * tick) std::this_thread::sleep_for(std::chrono::microseconds(300));
    if (first_exception_s > 0 && second_f48_s == 0 && wall_now_s() > first_exception_s + 0.6) {
      send(kF48);
      second_f48_s = sent.back().t_wall_s;
    } else {
      send(tick % 2 == 0 ? kP1 : kTob1);
    }
    const std::size_t before = stream.bytes.size();
    stream.add(read_chunks_for(fd, t_start + kKellerPeriod_s * (tick + 1) - 0.002 - wall_now_s()));
    // An exception frame (FA C9 20 + CRC) in what just came: the device forgot its F48.
    const std::string fresh = stream.bytes.substr(before);
    if (first_exception_s == 0 && fresh.find("\xFA\xC9\x20") != std::string::npos) first_exception_s = wall_now_s();
    if (second_f48_s > 0 && wall_now_s() > second_f48_s + 1.0) break;
    if (!run.running()) break;
  }
  stream.add(read_chunks_for(fd, 0.3));
  ::close(fd);
  ASSERT_EQ(run.stop(), 0) << run.output();
  ASSERT_GT(first_exception_s, 0) << "no exception reply after the reboot";
  ASSERT_GT(second_f48_s, 0);

  keller.w = fault_windows(run.run_path("events.jsonl"));
  ASSERT_EQ(keller.w.size(), 9u) << read_file(run.run_path("events.jsonl"));
  keller.truth = TruthLog::load(run.run_path("truth.csv"));
  keller.marks = read_file(run.run_path("faults.log"));
  keller.touched = frames_touched(run.run_path("summary.json"));
  keller.items = recognise(stream);
  keller.polls = poll_views(sent, keller.items);
}

// Before any fault: each poll gets its echo at once and exactly one CRC-valid reply.
void expect_healthy_replies_before_the_faults(KellerFaultRun& keller) {
  const auto& w = keller.w;
  auto& healthy_latency_s = keller.healthy_latency_s;
  for (const auto& p : keller.polls) {
    if (p.sent->request == kF48 || p.sent->t_wall_s >= w.at("k-drop").on_wall_s - 0.02) continue;
    ASSERT_NE(p.echo(), nullptr) << "poll at " << p.sent->t_wall_s << ": " << hex(p.junk());
    ASSERT_EQ(p.of(KellerItem::kF73).size(), 1u);
    EXPECT_EQ(p.bytes(), 14u);
    healthy_latency_s.push_back(p.of(KellerItem::kF73)[0]->t_last_s - p.sent->t_wall_s);
  }
  ASSERT_GE(healthy_latency_s.size(), 8u);
  std::sort(healthy_latency_s.begin(), healthy_latency_s.end());
  // Echo (5.2 ms) + 3 ms + reply (9.4 ms) after the step that took the request (<= 10 ms).
  EXPECT_LE(healthy_latency_s[healthy_latency_s.size() / 2], 0.0052 + 0.003 + 0.0094 + 0.010 + kSchedulingTolerance_s);

}

// The local echo is the RS-485 transceiver's, not the device's: whatever the device's
// faults, every request comes back at once and intact.
void expect_every_echo_intact(KellerFaultRun& keller) {
  const auto& w = keller.w;
  const auto inside = [&](const std::string& fault) { return keller.inside(fault); };
  std::map<std::string, int> missing;
  int polls_in_windows = 0;
  for (const auto& [name, win] : w) {
    if (name == "k-reboot") continue;
    for (const PollView* p : inside(name)) {
      ++polls_in_windows;
      const Recognised* e = p->echo();
      if (e == nullptr || e->t_last_s - p->sent->t_wall_s > 0.010 + 0.0052 + kSchedulingTolerance_s) ++missing[name];
    }
  }
  std::string report;
  for (const auto& [name, n] : missing) report += fmt::format(" {}: {}", name, n);
  EXPECT_TRUE(missing.empty()) << "polls whose echo was missing, late or altered (of " << polls_in_windows << "):" << report;
}

// drop every_nth 2: "reply never" for exactly every second reply. Inside the window the
// answered and unanswered polls alternate; over the whole activation the polls left without
// a reply are exactly the chunks the fault counted and marked.
void expect_every_second_reply_dropped(KellerFaultRun& keller) {
  const auto& w = keller.w;
  const auto& polls = keller.polls;
  const auto& marks = keller.marks;
  auto& touched = keller.touched;
  const auto inside = [&](const std::string& fault) { return keller.inside(fault); };
  const auto in = inside("k-drop");
  ASSERT_GE(in.size(), 10u);
  int answered = 0, unanswered = 0, alternations = 0;
  for (std::size_t k = 0; k < in.size(); ++k) {
    const bool ok = in[k]->of(KellerItem::kF73).size() == 1;
    (ok ? answered : unanswered) += 1;
    if (k > 0 && ok != (in[k - 1]->of(KellerItem::kF73).size() == 1)) ++alternations;
    EXPECT_TRUE(in[k]->junk().empty()) << hex(in[k]->all());
  }
  EXPECT_EQ(alternations, static_cast<int>(in.size()) - 1) << answered << " answered, " << unanswered << " not";
  EXPECT_LE(std::abs(answered - unanswered), 1) << answered << " answered, " << unanswered << " not";
  int unanswered_all = 0;
  const FaultWindow& win = w.at("k-drop");
  for (const auto& p : polls)
    if (p.sent->request != kF48 && p.sent->t_wall_s > win.on_wall_s - 0.2 && p.sent->t_wall_s < win.off_wall_s + 0.2)
      unanswered_all += p.of(KellerItem::kF73).empty() ? 1 : 0;
  const auto drops = serial_fault_marks(marks, "keller", 1, "k-drop");
  EXPECT_EQ(static_cast<std::uint64_t>(unanswered_all), touched["k-drop"]);
  EXPECT_EQ(drops.size(), touched["k-drop"]);
  for (const auto& m : drops) EXPECT_EQ(m.action, "dropped");
  std::printf("drop every_nth 2: %zu polls inside, %d answered, %d unanswered; %d unanswered over the activation, "
              "frames_touched %llu\n",
              in.size(), answered, unanswered, unanswered_all, static_cast<unsigned long long>(touched["k-drop"]));
}

// delay 0.2 s: "reply late". Every poll is answered, 0.2 s after it (+ the device's 3 ms,
// the step and the bytes on the wire); its channel says which poll it answers.
void expect_every_reply_delayed(KellerFaultRun& keller) {
  const auto& w = keller.w;
  const auto& sent = keller.sent;
  const auto& items = keller.items;
  const auto& healthy_latency_s = keller.healthy_latency_s;
  const auto inside = [&](const std::string& fault) { return keller.inside(fault); };
  const FaultWindow& win = w.at("k-delay");
  std::vector<double> late_s;
  int answered = 0;
  const auto in = inside("k-delay");
  ASSERT_GE(in.size(), 10u);
  for (const auto& r : items) {
    if (r.type != KellerItem::kF73) continue;
    const bool p1 = be_float(r.bytes, 2) < 5.0f;  // bar (P1 ~1.5) vs degC (TOB1 ~18)
    const Sent* asked = nullptr;
    for (const auto& s : sent)
      if (s.request == (p1 ? kP1 : kTob1) && s.t_wall_s < r.t_first_s) asked = &s;
    if (asked == nullptr || asked->t_wall_s < win.on_wall_s + kEdge_s || asked->t_wall_s > win.off_wall_s - kEdge_s) continue;
    ++answered;
    late_s.push_back(r.t_first_s - asked->t_wall_s);
  }
  EXPECT_EQ(answered, static_cast<int>(in.size())) << "every delayed reply arrives";
  ASSERT_FALSE(late_s.empty());
  std::sort(late_s.begin(), late_s.end());
  EXPECT_GE(late_s.front(), 0.2 - 0.001);
  EXPECT_LE(late_s.back(), 0.2 + 0.003 + 0.010 + 0.0052 + 0.0011 + kSchedulingTolerance_s);
  std::printf("delay 0.2 s: %d replies, first byte %.1f..%.1f ms after the poll (median %.1f); healthy: reply complete "
              "%.1f ms after the poll (median)\n",
              answered, late_s.front() * 1e3, late_s.back() * 1e3, late_s[late_s.size() / 2] * 1e3,
              healthy_latency_s[healthy_latency_s.size() / 2] * 1e3);
}

// corrupt truncate keep_bytes 4: each reply is its first 4 bytes (FA 49 + half the float),
// which no CRC check passes; nothing else arrives but the echo.
void expect_every_reply_truncated(KellerFaultRun& keller) {
  const auto& marks = keller.marks;
  const auto inside = [&](const std::string& fault) { return keller.inside(fault); };
  const auto in = inside("k-truncate");
  ASSERT_GE(in.size(), 10u);
  int wrong = 0;
  std::string examples;
  for (const PollView* p : in) {
    const std::string junk = p->junk();
    const bool ok = p->of(KellerItem::kF73).empty() && p->bytes() == 5u + 4u && junk.size() == 4u && u8(junk, 0) == 0xFA &&
                    u8(junk, 1) == 73 && !keller_crc_ok(junk);
    if (!ok && ++wrong <= 3) examples += " [" + hex(p->all()) + "]";
  }
  EXPECT_EQ(wrong, 0) << "of " << in.size() << " polls not answered by echo + the reply's first 4 bytes:" << examples;
  for (const auto& m : serial_fault_marks(marks, "keller", 3, "k-truncate")) EXPECT_EQ(m.bytes, 4u);
}

// garbage 20 Hz: random bytes arrive between the polls, exactly 20/s x 2 s bursts of them,
// every one of their bytes on the driver's line; the replies themselves stay intact.
void expect_garbage_between_the_polls(KellerFaultRun& keller) {
  const auto& w = keller.w;
  const auto& items = keller.items;
  const auto& marks = keller.marks;
  auto& touched = keller.touched;
  const auto inside = [&](const std::string& fault) { return keller.inside(fault); };
  const FaultWindow& win = w.at("k-garbage");
  const auto in = inside("k-garbage");
  ASSERT_GE(in.size(), 10u);
  int with_junk = 0, unsolicited = 0;
  int broken = 0;
  for (const PollView* p : in) {
    broken += p->of(KellerItem::kF73).size() == 1 ? 0 : 1;
    with_junk += p->junk().empty() ? 0 : 1;
    for (const auto* r : p->items)
      if (r->type == KellerItem::kJunk && r->t_first_s - p->sent->t_wall_s > 0.04) ++unsolicited;
  }
  std::size_t junk_bytes = 0;
  for (const auto& r : items)
    if (r.type == KellerItem::kJunk && r.t_first_s >= win.on_wall_s - 0.02 && r.t_first_s <= win.off_wall_s + 0.1)
      junk_bytes += r.bytes.size();
  const auto bursts = serial_fault_marks(marks, "keller", 4, "k-garbage");
  std::size_t marked_bytes = 0;
  for (const auto& m : bursts) marked_bytes += m.bytes;
  EXPECT_EQ(broken, 0) << "garbage does not break the replies (" << in.size() << " polls)";
  EXPECT_EQ(bursts.size(), 40u) << "20 Hz during [on, on + 2 s)";
  EXPECT_EQ(touched["k-garbage"], 40u);
  EXPECT_EQ(junk_bytes, marked_bytes) << "every garbage byte reaches the driver, nothing else is junk";
  EXPECT_GE(with_junk, static_cast<int>(in.size()) / 2);
  EXPECT_GE(unsolicited, 5) << "garbage arrives after the replies, between the polls";
  std::printf("garbage 20 Hz: %zu bursts, %zu bytes marked, %zu junk bytes received; junk in %d of %zu poll windows\n",
              bursts.size(), marked_bytes, junk_bytes, with_junk, in.size());
}

// baud_mismatch: every byte of the reply garbled, none lost: each poll still brings 5 + 9
// bytes, and no reply passes the CRC.
void expect_every_reply_garbled_by_the_baud_rate(KellerFaultRun& keller) {
  const auto& marks = keller.marks;
  auto& touched = keller.touched;
  const auto inside = [&](const std::string& fault) { return keller.inside(fault); };
  const auto in = inside("k-baud");
  ASSERT_GE(in.size(), 10u);
  int wrong = 0;
  std::string examples;
  for (const PollView* p : in) {
    const std::string b = p->all();
    const bool ok = p->of(KellerItem::kF73).empty() && b.size() == 14u && !keller_crc_ok(b.substr(5));
    if (!ok && ++wrong <= 3) examples += " [" + hex(b) + "]";
  }
  EXPECT_EQ(wrong, 0) << "of " << in.size() << " polls not answered by 14 bytes without a valid frame:" << examples;
  const auto garbled = serial_fault_marks(marks, "keller", 5, "k-baud");
  EXPECT_EQ(garbled.size(), touched["k-baud"]);
  for (const auto& m : garbled) EXPECT_EQ(m.action, "garbled");
}

// silence: no reply at all, nothing but the echo.
void expect_silence(KellerFaultRun& keller) {
  const auto inside = [&](const std::string& fault) { return keller.inside(fault); };
  const auto in = inside("k-silence");
  ASSERT_GE(in.size(), 10u);
  int wrong = 0;
  for (const PollView* p : in) wrong += p->of(KellerItem::kF73).empty() && p->junk().empty() ? 0 : 1;
  EXPECT_EQ(wrong, 0) << "of " << in.size() << " polls got something from a silent device";
}

  // The device faults, on the pressure the Keller reports (P1 unzeroed: absolute, DUNE's
  // conversion 1025 kg/m^3 x 9.80665), against the cell's true depth (CB + lever arm).
// Healthy readings, then bias and frozen.
void expect_the_device_faults_in_the_depth(KellerFaultRun& keller) {
  const auto& w = keller.w;
  const auto& polls = keller.polls;
  const auto& truth = keller.truth;
  const double first_exception_s = keller.first_exception_s;
  const auto inside = [&](const std::string& fault) { return keller.inside(fault); };
  const auto in_any_window = [&](double t_wall_s) { return keller.in_any_window(t_wall_s); };
  const auto& cfg = shipped_config();
  const double lever_x_m = cfg.simulation.sensors.depth.position_m.x();
  const double p_atm_Pa = cfg.simulation.environment.atmospheric_pressure_Pa;
  const double rho_g = 1025.0 * 9.80665;
  const double sigma_m = cfg.simulation.sensors.depth.pressure_Pa.noise_std / rho_g;
  const auto cell_depth = [&](const TruthRow& r) { return r.depth_m - std::sin(r.pitch_deg / kDegPerRad) * lever_x_m; };
  struct DepthReading {
    double t_request_s, t_reply_s, depth_m, truth_lo_m, truth_hi_m;
    double error_m() const { return depth_m < truth_lo_m ? depth_m - truth_lo_m : depth_m > truth_hi_m ? depth_m - truth_hi_m : 0.0; }
  };
  const auto depth_reading = [&](const PollView& p) -> std::optional<DepthReading> {
    if (p.sent->request != kP1 || p.of(KellerItem::kF73).size() != 1) return std::nullopt;
    const Recognised* r = p.of(KellerItem::kF73)[0];
    DepthReading d{p.sent->t_wall_s, r->t_last_s, (be_float(r->bytes, 2) * 1e5 - p_atm_Pa) / rho_g, 1e300, -1e300};
    for (const auto& row : truth.between_wall(d.t_request_s - 0.03, d.t_reply_s)) {
      d.truth_lo_m = std::min(d.truth_lo_m, cell_depth(row));
      d.truth_hi_m = std::max(d.truth_hi_m, cell_depth(row));
    }
    if (d.truth_lo_m > d.truth_hi_m) d.truth_lo_m = d.truth_hi_m = cell_depth(truth.nearest_wall(d.t_reply_s));
    return d;
  };
  // Healthy (outside every window): the pressure says the truth, within 5 sigma.
  double worst_healthy_m = 0;
  int healthy_readings = 0;
  for (const auto& p : polls) {
    if (p.sent->t_wall_s > first_exception_s - 1.0 || in_any_window(p.sent->t_wall_s)) continue;
    if (const auto d = depth_reading(p)) {
      EXPECT_LE(std::abs(d->error_m()), 5 * sigma_m + 0.001) << "healthy reading at " << d->t_request_s;
      worst_healthy_m = std::max(worst_healthy_m, std::abs(d->error_m()));
      ++healthy_readings;
    }
  }
  EXPECT_GE(healthy_readings, 5);
  // bias depth_m +1.0: the pressure-derived depth is 1 m deeper than the truth.
  {
    std::vector<double> offsets;
    for (const PollView* p : inside("k-bias"))
      if (const auto d = depth_reading(*p)) {
        EXPECT_NEAR(d->error_m(), 1.0, 5 * sigma_m + 0.001) << "biased reading at " << d->t_request_s;
        offsets.push_back(d->depth_m - 0.5 * (d->truth_lo_m + d->truth_hi_m));
      }
    ASSERT_GE(offsets.size(), 5u);
    const double mean = std::accumulate(offsets.begin(), offsets.end(), 0.0) / static_cast<double>(offsets.size());
    std::printf("bias depth_m +1.0: %zu readings, mean offset vs truth %+.4f m (healthy: %d readings, worst |error| %.4f m)\n",
                offsets.size(), mean, healthy_readings, worst_healthy_m);
  }
  // frozen: the reading stays at the cell's depth at the activation (the noise of the cell
  // goes on: the device's view of the vehicle is what freezes) while the truth rises.
  {
    const FaultWindow& win = w.at("k-frozen");
    std::vector<double> depths;
    double truth_first = 0, truth_last = 0;
    for (const PollView* p : inside("k-frozen"))
      if (const auto d = depth_reading(*p)) {
        if (depths.empty()) truth_first = 0.5 * (d->truth_lo_m + d->truth_hi_m);
        truth_last = 0.5 * (d->truth_lo_m + d->truth_hi_m);
        depths.push_back(d->depth_m);
      }
    ASSERT_GE(depths.size(), 5u);
    const auto [lo, hi] = std::minmax_element(depths.begin(), depths.end());
    const double mean = std::accumulate(depths.begin(), depths.end(), 0.0) / static_cast<double>(depths.size());
    const double at_on = cell_depth(truth.nearest_wall(win.on_wall_s));
    EXPECT_GE(std::abs(truth_last - truth_first), 0.04) << "the vehicle should move during the window";
    EXPECT_LE(*hi - *lo, 8 * sigma_m) << "frozen readings spread";
    EXPECT_NEAR(mean, at_on, 3 * sigma_m + 0.002) << "frozen at the activation's depth";
    EXPECT_GE(std::abs(depths.back() - truth_last), std::abs(truth_last - at_on) - 6 * sigma_m);
    std::printf("frozen: %zu readings, spread %.4f m (%.0f Pa), mean - truth at activation %+.4f m; truth moved %+.4f m "
                "in the window\n",
                depths.size(), *hi - *lo, (*hi - *lo) * rho_g, mean - at_on, truth_last - truth_first);
  }
}

// reboot: after its boot (0.1 s) the Keller refuses every F73 with exception 32 (not
// initialised) until the driver sends F48 again, which it answers as the first since power-on.
void expect_the_reboot_to_forget_the_initialisation(KellerFaultRun& keller) {
  const auto& w = keller.w;
  const auto& polls = keller.polls;
  const double second_f48_s = keller.second_f48_s;
  const FaultWindow& win = w.at("k-reboot");
  int refused = 0, after = 0;
  bool saw_f48 = false;
  for (const auto& p : polls) {
    const double t = p.sent->t_wall_s;
    if (t >= win.on_wall_s + 0.1 + kEdge_s && t < second_f48_s) {
      const auto ex = p.of(KellerItem::kException);
      EXPECT_TRUE(p.of(KellerItem::kF73).empty()) << "F73 answered while uninitialised";
      ASSERT_EQ(ex.size(), 1u) << hex(p.junk());
      EXPECT_EQ(hex(ex[0]->bytes.substr(0, 3)), "fa c9 20");
      ++refused;
    } else if (t == second_f48_s) {
      ASSERT_EQ(p.of(KellerItem::kF48Reply).size(), 1u);
      EXPECT_EQ(hex(p.of(KellerItem::kF48Reply)[0]->bytes), kF48FirstReply) << "STAT 0: the first F48 since power-on";
      saw_f48 = true;
    } else if (t > second_f48_s) {
      EXPECT_EQ(p.of(KellerItem::kF73).size(), 1u) << "answered again after F48";
      ++after;
    }
  }
  EXPECT_TRUE(saw_f48);
  EXPECT_GE(refused, 3);
  EXPECT_GE(after, 5);
  ASSERT_FALSE(polls.empty());
  ASSERT_EQ(polls.front().of(KellerItem::kF48Reply).size(), 1u);
  EXPECT_EQ(hex(polls.front().of(KellerItem::kF48Reply)[0]->bytes), kF48FirstReply);
  std::printf("reboot: %d polls refused with exception 32 until F48, %d answered after it\n", refused, after);
}

TEST(SerialFaultEndToEnd, KellerLinkAndDeviceFaultsAsTheDriverSeesThem) {
  // Submerged at 5 m and slightly buoyant: the vehicle rises ~4 cm/s, so a frozen reading
  // parts from the truth.
  BridgeRun run("lauv-e2e-serial-faults-keller", {.devices = {"keller"}, .scenario_yaml = kKellerScenario, .initial_depth_m = 5.0});
  KellerFaultRun keller;
  ASSERT_NO_FATAL_FAILURE(poll_through_the_faults(run, keller));
  ASSERT_NO_FATAL_FAILURE(expect_healthy_replies_before_the_faults(keller));
  ASSERT_NO_FATAL_FAILURE(expect_every_echo_intact(keller));
  ASSERT_NO_FATAL_FAILURE(expect_every_second_reply_dropped(keller));
  ASSERT_NO_FATAL_FAILURE(expect_every_reply_delayed(keller));
  ASSERT_NO_FATAL_FAILURE(expect_every_reply_truncated(keller));
  ASSERT_NO_FATAL_FAILURE(expect_garbage_between_the_polls(keller));
  ASSERT_NO_FATAL_FAILURE(expect_every_reply_garbled_by_the_baud_rate(keller));
  ASSERT_NO_FATAL_FAILURE(expect_silence(keller));
  ASSERT_NO_FATAL_FAILURE(expect_the_device_faults_in_the_depth(keller));
  ASSERT_NO_FATAL_FAILURE(expect_the_reboot_to_forget_the_initialisation(keller));
  const std::string& marks = keller.marks;
  // faults.log names the device and the fault of every chunk a fault touched.
  EXPECT_NE(marks.find(" serial:keller #"), std::string::npos);
  for (const char* action : {" tx dropped fault=1:k-drop", " tx delayed fault=2:k-delay", " tx truncated fault=3:k-truncate",
                             " tx garbage fault=4:k-garbage", " tx garbled fault=5:k-baud", " tx silenced fault=6:k-silence"})
    EXPECT_NE(marks.find(action), std::string::npos) << action;
}

}  // namespace
}  // namespace lauv::test
