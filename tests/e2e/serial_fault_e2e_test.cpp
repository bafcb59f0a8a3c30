// Fault injection on the serial links, seen from outside: `lauv-hil run` as a child process
// with its serial twins on ptys, this test playing the on-board drivers (the specs in
// /work/shared/protocols/). Each fault kind is switched on in its own window of one run by a
// scenario file this test writes; the windows are read back from the run's events.jsonl
// (fault_on / fault_off, CLOCK_REALTIME t_wall) and what the driver received inside each is
// judged: replies lost (counted exactly against every_nth), late, truncated, garbled, buried
// in garbage, missing; readings biased, frozen, spiky, noisy against truth.csv; the Keller
// uninitialised after a reboot. A second part drives the control socket live (add-fault,
// faults, clear-fault, pause/resume, bad requests), a third checks that fast runs with random
// serial faults are byte-identical for one seed.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_facts.h"
#include "child_process.h"
#include "driver_protocols.h"
#include "config/bridge_config.h"
#include "pty_driver.h"
#include "run_command.h"
#include "test_paths.h"
#include "truth_log.h"
#include "test_files.h"

namespace lauv::test {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
// A shared 2-core host: how late a stamp of this process or a wake of the bridge may be.
constexpr double kSchedulingTolerance_s = 0.030;
// Inside a window: keep clear of its edges by this much (the fault switches at a 10 ms step,
// a reply in flight at the edge is either side of it).
constexpr double kEdge_s = 0.05;

const char* const kDevices[] = {"broom", "scrtv4", "keller", "ahrs", "umodem", "gps"};

const bridge::BridgeConfig& shipped_config() {
  static const bridge::BridgeConfig c = bridge::load_bridge_config(source_path("config/lauv.yaml"));
  return c;
}

std::string fresh_dir(const std::string& name) { return lauv::test::fresh_test_dir("lauv-e2e-serial-faults-" + name); }

using lauv::test::write_file;

// `lauv-hil run` with devices_on: serial and only the given devices enabled.
std::vector<std::string> run_argv(const std::string& dir, const std::vector<std::string>& devices,
                                  const std::vector<std::string>& sets, const std::string& config = source_path("config/lauv.yaml")) {
  std::vector<std::string> argv = {binary_path("lauv-hil"), "run", "--config", config, "--log-dir",
                                   dir + "/run", "--quiet", "--set", "devices_on=serial", "--set", "serial.tty_dir=" + dir + "/tty"};
  for (const char* d : kDevices)
    if (std::find(devices.begin(), devices.end(), d) == devices.end()) {
      argv.push_back("--set");
      argv.push_back(fmt::format("serial.devices.{}.enabled=false", d));
    }
  for (const auto& s : sets) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  return argv;
}

class BridgeRun {
 public:
  // initial_depth_m: the shipped config with the vehicle starting at that depth (--set takes
  // no vectors, so the test writes a copy of config/lauv.yaml).
  BridgeRun(const std::string& name, const std::vector<std::string>& devices, const std::string& scenario_yaml,
            const std::vector<std::string>& sets = {}, std::optional<double> initial_depth_m = std::nullopt)
      : dir_(fresh_dir(name)) {
    std::string config = source_path("config/lauv.yaml");
    if (initial_depth_m) {
      std::string text = read_file(config);
      const std::string afloat = "position_ned_m: [0.0, 0.0, 0.0716]";
      const auto at = text.find(afloat);
      if (at == std::string::npos) throw std::runtime_error("config/lauv.yaml: no '" + afloat + "' to replace");
      text.replace(at, afloat.size(), fmt::format("position_ned_m: [0.0, 0.0, {}]", *initial_depth_m));
      config = dir_ + "/lauv.yaml";
      write_file(config, text);
    }
    std::vector<std::string> argv = run_argv(dir_, devices, sets, config);
    if (initial_depth_m) argv.insert(argv.end(), {"--set", "can.dbc=" + source_path("can-defs/lauv.dbc")});
    argv.push_back("--realtime");
    if (!scenario_yaml.empty()) {
      write_file(dir_ + "/scenario.yaml", scenario_yaml);
      argv.push_back("--scenario");
      argv.push_back(dir_ + "/scenario.yaml");
    }
    bridge_ = std::make_unique<ChildProcess>(argv, dir_ + "/bridge.out");
  }
  std::string tty(const std::string& device) const { return dir_ + "/tty/" + device; }
  std::string run_path(const std::string& file) const { return dir_ + "/run/" + file; }
  std::string output() const { return read_file(dir_ + "/bridge.out"); }
  int stop() { return bridge_->stop(SIGTERM); }
  bool running() { return bridge_->running(); }

 private:
  std::string dir_;
  std::unique_ptr<ChildProcess> bridge_;
};

// ---------------------------------------------------------------- run logs read back

struct Window {
  double on_wall_s = 1e300, off_wall_s = 1e300;
  double on_sim_s = 1e300, off_sim_s = 1e300;
  bool contains(double t_wall_s, double margin_s = kEdge_s) const {
    return t_wall_s >= on_wall_s + margin_s && t_wall_s <= off_wall_s - margin_s;
  }
};

// fault name -> its first activation, from the bridge's events log ("1:name kind=...").
std::map<std::string, Window> fault_windows(const std::string& events_path) {
  std::map<std::string, Window> out;
  std::ifstream in(events_path);
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("event")) continue;
    const std::string kind = j["event"];
    if (kind != "fault_on" && kind != "fault_off") continue;
    const std::string detail = j["detail"];
    const auto colon = detail.find(':');
    const std::string name = detail.substr(colon + 1, detail.find(' ') - colon - 1);
    Window& w = out[name];
    if (kind == "fault_on" && w.on_wall_s > 1e299) {
      w.on_wall_s = j["t_wall"].get<double>();
      w.on_sim_s = j["t_sim"].get<double>();
    }
    if (kind == "fault_off" && w.off_wall_s > 1e299) {
      w.off_wall_s = j["t_wall"].get<double>();
      w.off_sim_s = j["t_sim"].get<double>();
    }
  }
  return out;
}

// faults.log lines of one fault ("... fault=ID:name t_sim=...") and the bytes each marked.
struct Mark {
  std::string action;
  std::size_t bytes = 0;
};
std::vector<Mark> marks_of(const std::string& faults_log, const std::string& device, int id, const std::string& name) {
  std::vector<Mark> out;
  std::istringstream in(faults_log);
  const std::string tag = fmt::format(" fault={}:{} ", id, name);
  for (std::string line; std::getline(in, line);) {
    if (line.find(tag) == std::string::npos || line.find(" serial:" + device + " #") == std::string::npos) continue;
    const auto hash = line.find(" #");
    const auto space = line.find(' ', hash + 2);
    const auto action_end = line.find(" fault=");
    const auto dir_end = line.find(' ', space + 1);
    out.push_back({line.substr(dir_end + 1, action_end - dir_end - 1), (space - hash - 2) / 2});
  }
  return out;
}

// summary.json: frames_touched per fault name.
std::map<std::string, std::uint64_t> frames_touched(const std::string& summary_path) {
  std::map<std::string, std::uint64_t> out;
  const auto j = nlohmann::json::parse(read_file(summary_path), nullptr, false);
  if (j.is_discarded() || !j.contains("faults")) return out;
  for (const auto& f : j["faults"]) out[f["name"].get<std::string>()] = f["frames_touched"].get<std::uint64_t>();
  return out;
}

// Every byte the driver received, with its read()'s stamp.
struct StampedStream {
  std::string bytes;
  std::vector<double> t;
  void add(const std::vector<TimedBytes>& chunks) {
    for (const auto& c : chunks)
      for (char b : c.bytes) {
        bytes.push_back(b);
        t.push_back(c.t_wall_s);
      }
  }
};

std::uint8_t u8(const std::string& s, std::size_t i) { return static_cast<std::uint8_t>(s[i]); }

// ---------------------------------------------------------------- Keller


const std::string kF48 = "\xFA\x30\x04\x43";
const std::string kP1 = "\xFA\x49\x01\xA1\xA7";
const std::string kTob1 = "\xFA\x49\x04\xA2\x67";
// F48's reply on the first F48 since power-on: class 5, group 20, firmware 10/20, STAT 0.
constexpr const char* kF48FirstReply = "fa 30 05 14 0a 14 0a 00 19 8a";

// What the driver recognises in the received bytes.
enum class KellerItem { kEcho, kF73, kF48Reply, kException, kJunk };

struct Recognised {
  KellerItem type = KellerItem::kJunk;
  std::string bytes;
  double t_first_s = 0, t_last_s = 0;
  std::string echo_of;  // kEcho: the request
};

// Scans the stream the way a driver resynchronises: an echo of a request, a CRC-valid F73 /
// F48 / exception frame, else a junk byte (runs of junk are one item).
std::vector<Recognised> recognise(const StampedStream& s) {
  std::vector<Recognised> out;
  const std::string& b = s.bytes;
  std::size_t i = 0;
  const auto add = [&](KellerItem type, std::size_t n, const std::string& echo_of = {}) {
    out.push_back({type, b.substr(i, n), s.t[i], s.t[i + n - 1], echo_of});
    i += n;
  };
  while (i < b.size()) {
    const std::size_t left = b.size() - i;
    bool matched = false;
    for (const std::string* request : {&kP1, &kTob1, &kF48})
      if (!matched && left >= request->size() && b.compare(i, request->size(), *request) == 0) {
        add(KellerItem::kEcho, request->size(), *request);
        matched = true;
      }
    if (matched) continue;
    if (left >= 9 && u8(b, i) == 0xFA && u8(b, i + 1) == 73 && keller_crc_ok(b.substr(i, 9))) {
      add(KellerItem::kF73, 9);
    } else if (left >= 10 && u8(b, i) == 0xFA && u8(b, i + 1) == 48 && keller_crc_ok(b.substr(i, 10))) {
      add(KellerItem::kF48Reply, 10);
    } else if (left >= 5 && u8(b, i) == 0xFA && (u8(b, i + 1) & 0x80) != 0 && keller_crc_ok(b.substr(i, 5))) {
      add(KellerItem::kException, 5);
    } else if (!out.empty() && out.back().type == KellerItem::kJunk && s.t[i] - out.back().t_last_s < 0.003) {
      out.back().bytes.push_back(b[i]);
      out.back().t_last_s = s.t[i];
      ++i;
    } else {
      add(KellerItem::kJunk, 1);
    }
  }
  return out;
}

struct Sent {
  double t_wall_s = 0;
  std::string request;
};

// One poll and what arrived between it and the next request.
struct PollView {
  const Sent* sent = nullptr;
  std::vector<const Recognised*> items;
  const Recognised* echo() const {  // the first echo of this poll's request
    for (const auto* r : items)
      if (r->type == KellerItem::kEcho && r->echo_of == sent->request) return r;
    return nullptr;
  }
  std::vector<const Recognised*> of(KellerItem type) const {
    std::vector<const Recognised*> v;
    for (const auto* r : items)
      if (r->type == type) v.push_back(r);
    return v;
  }
  std::size_t bytes() const {
    std::size_t n = 0;
    for (const auto* r : items) n += r->bytes.size();
    return n;
  }
  std::string all() const {
    std::string a;
    for (const auto* r : items) a += r->bytes;
    return a;
  }
  std::string junk() const {
    std::string j;
    for (const auto* r : items)
      if (r->type == KellerItem::kJunk) j += r->bytes;
    return j;
  }
};

std::vector<PollView> poll_views(const std::vector<Sent>& sent, const std::vector<Recognised>& items) {
  std::vector<PollView> out;
  for (std::size_t k = 0; k < sent.size(); ++k) {
    PollView v;
    v.sent = &sent[k];
    const double until = k + 1 < sent.size() ? sent[k + 1].t_wall_s : 1e300;
    for (const auto& r : items)
      if (r.t_first_s >= sent[k].t_wall_s && r.t_first_s < until) v.items.push_back(&r);
    out.push_back(v);
  }
  return out;
}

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

TEST(SerialFaultEndToEnd, KellerLinkAndDeviceFaultsAsTheDriverSeesThem) {
  // Submerged at 5 m and slightly buoyant: the vehicle rises ~4 cm/s, so a frozen reading
  // parts from the truth.
  BridgeRun run("keller", {"keller"}, kKellerScenario, {}, 5.0);
  const int fd = open_like_a_driver(run.tty("keller"), B9600);
  ASSERT_GE(fd, 0) << run.output();
  ASSERT_TRUE(wait_for_sim_time(run.run_path(""), 0.15)) << run.output();  // boot (0.1 s), in virtual time
  flush_input(fd);

  std::vector<Sent> sent;
  StampedStream stream;
  const auto send = [&](const std::string& request) { sent.push_back({write_all(fd, request), request}); };
  // Activation: F48 (first since power-on: STAT 0).
  send(kF48);
  stream.add(read_chunks_for(fd, 0.1));
  // Polls until the reboot's exception replies have been seen for 0.6 s, then F48 again
  // (as DUNE re-initialises), then 1 s more.
  double first_exception_s = 0, second_f48_s = 0;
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

  const auto w = fault_windows(run.run_path("events.jsonl"));
  ASSERT_EQ(w.size(), 9u) << read_file(run.run_path("events.jsonl"));
  const TruthLog truth = TruthLog::load(run.run_path("truth.csv"));
  const std::string marks = read_file(run.run_path("faults.log"));
  auto touched = frames_touched(run.run_path("summary.json"));
  const auto items = recognise(stream);
  const auto polls = poll_views(sent, items);
  // The polls (not the F48s) whose request went out inside a window.
  const auto inside = [&](const std::string& fault, double margin_before_off_s = kEdge_s) {
    std::vector<const PollView*> v;
    const Window& win = w.at(fault);
    for (const auto& p : polls)
      if (p.sent->request != kF48 && p.sent->t_wall_s >= win.on_wall_s + kEdge_s && p.sent->t_wall_s <= win.off_wall_s - margin_before_off_s)
        v.push_back(&p);
    return v;
  };
  const auto in_any_window = [&](double t_wall_s) {
    for (const auto& [name, win] : w)
      if (t_wall_s >= win.on_wall_s - 0.02 && t_wall_s <= (name == "k-reboot" ? second_f48_s + 0.05 : win.off_wall_s + 0.3)) return true;
    return false;
  };

  // Before any fault: each poll gets its echo at once and exactly one CRC-valid reply.
  std::vector<double> healthy_latency_s;
  for (const auto& p : polls) {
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

  // The local echo is the RS-485 transceiver's, not the device's: whatever the device's
  // faults, every request comes back at once and intact.
  {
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
  {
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
    const Window& win = w.at("k-drop");
    for (const auto& p : polls)
      if (p.sent->request != kF48 && p.sent->t_wall_s > win.on_wall_s - 0.2 && p.sent->t_wall_s < win.off_wall_s + 0.2)
        unanswered_all += p.of(KellerItem::kF73).empty() ? 1 : 0;
    const auto drops = marks_of(marks, "keller", 1, "k-drop");
    EXPECT_EQ(static_cast<std::uint64_t>(unanswered_all), touched["k-drop"]);
    EXPECT_EQ(drops.size(), touched["k-drop"]);
    for (const auto& m : drops) EXPECT_EQ(m.action, "dropped");
    std::printf("drop every_nth 2: %zu polls inside, %d answered, %d unanswered; %d unanswered over the activation, "
                "frames_touched %llu\n",
                in.size(), answered, unanswered, unanswered_all, static_cast<unsigned long long>(touched["k-drop"]));
  }

  // delay 0.2 s: "reply late". Every poll is answered, 0.2 s after it (+ the device's 3 ms,
  // the step and the bytes on the wire); its channel says which poll it answers.
  {
    const Window& win = w.at("k-delay");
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
  {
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
    for (const auto& m : marks_of(marks, "keller", 3, "k-truncate")) EXPECT_EQ(m.bytes, 4u);
  }

  // garbage 20 Hz: random bytes arrive between the polls, exactly 20/s x 2 s bursts of them,
  // every one of their bytes on the driver's line; the replies themselves stay intact.
  {
    const Window& win = w.at("k-garbage");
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
    const auto bursts = marks_of(marks, "keller", 4, "k-garbage");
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
  {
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
    const auto garbled = marks_of(marks, "keller", 5, "k-baud");
    EXPECT_EQ(garbled.size(), touched["k-baud"]);
    for (const auto& m : garbled) EXPECT_EQ(m.action, "garbled");
  }

  // silence: no reply at all, nothing but the echo.
  {
    const auto in = inside("k-silence");
    ASSERT_GE(in.size(), 10u);
    int wrong = 0;
    for (const PollView* p : in) wrong += p->of(KellerItem::kF73).empty() && p->junk().empty() ? 0 : 1;
    EXPECT_EQ(wrong, 0) << "of " << in.size() << " polls got something from a silent device";
  }

  // The device faults, on the pressure the Keller reports (P1 unzeroed: absolute, DUNE's
  // conversion 1025 kg/m^3 x 9.80665), against the cell's true depth (CB + lever arm).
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
    const Window& win = w.at("k-frozen");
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

  // reboot: after its boot (0.1 s) the Keller refuses every F73 with exception 32 (not
  // initialised) until the driver sends F48 again, which it answers as the first since power-on.
  {
    const Window& win = w.at("k-reboot");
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
  // faults.log names the device and the fault of every chunk a fault touched.
  EXPECT_NE(marks.find(" serial:keller #"), std::string::npos);
  for (const char* action : {" tx dropped fault=1:k-drop", " tx delayed fault=2:k-delay", " tx truncated fault=3:k-truncate",
                             " tx garbage fault=4:k-garbage", " tx garbled fault=5:k-baud", " tx silenced fault=6:k-silence"})
    EXPECT_NE(marks.find(action), std::string::npos) << action;
}

// ---------------------------------------------------------------- 3DM-GX3

constexpr const char* kGx3Scenario = R"(name: ahrs-device-faults
faults:
  - {name: a-bias, kind: bias, target: {device: ahrs, field: heading_deg}, params: {value: 20}, trigger: {at_s: 1.5}, duration_s: 2}
  - {name: a-spikes, kind: spikes, target: {device: ahrs, field: roll_deg}, params: {magnitude: 10, probability: 0.5}, trigger: {at_s: 4.0}, duration_s: 2}
  - {name: a-noise, kind: noise, target: {device: ahrs, field: pitch_deg}, params: {sigma: 2}, trigger: {at_s: 6.5}, duration_s: 2}
)";

TEST(SerialFaultEndToEnd, Gx3HeadingBiasRollSpikesAndPitchNoiseInTheOrientationMatrix) {
  BridgeRun run("ahrs", {"ahrs"}, kGx3Scenario, {"simulation.initial.heading_deg=30"});
  const int fd = open_like_a_driver(run.tty("ahrs"), B115200);
  ASSERT_GE(fd, 0) << run.output();
  ASSERT_TRUE(wait_for_sim_time(run.run_path(""), 0.55)) << run.output();  // boot (0.5 s), in virtual time
  flush_input(fd);
  struct Sample {
    double request_s, reply_s;
    double roll, pitch, yaw;  // DUNE's Euler angles from the matrix, deg (yaw magnetic)
  };
  std::vector<Sample> samples;
  const double t_start = wall_now_s();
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
  ::close(fd);
  ASSERT_EQ(run.stop(), 0) << run.output();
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

// ---------------------------------------------------------------- live control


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

TEST(SerialFaultEndToEnd, LiveControlAddsListsAndClearsASerialFaultPausesAndRejectsBadRequests) {
  BridgeRun run("live", {"broom", "gps"}, "");
  const std::string socket = run.run_path("control.sock");
  const int broom = open_like_a_driver(run.tty("broom"), B115200);
  const int gps = open_like_a_driver(run.tty("gps"), B57600);
  ASSERT_GE(broom, 0) << run.output();
  ASSERT_GE(gps, 0) << run.output();
  ASSERT_TRUE(wait_for_sim_time(run.run_path(""), 0.25)) << run.output();  // the BROOM boots (0.2 s)
  flush_input(broom);

  // The driver: ACTUATE every 100 ms (DUNE's rate), the reply read until the next tick.
  struct Exchange {
    double request_s;
    std::vector<TimedBytes> rx;
    int replies = 0;  // complete 10-byte ACTUATE replies
  };
  std::vector<Exchange> exchanges;
  std::vector<TimedBytes> gps_rx;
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
  const CtlResult added = ctl(socket, R"(--json add-fault --json '{"name": "live-drop", "kind": "drop", "target": {"device": "broom"}, "params": {"every_nth": 2}}')");
  at(1.5);
  const CtlResult listed = ctl(socket, "--json faults");
  at(0.5);
  const CtlResult cleared = ctl(socket, "--json clear-fault 1");
  at(0.5);
  const CtlResult listed_after = ctl(socket, "--json faults");
  // Bad requests: exit status 1, the reason on stderr, the run goes on.
  const CtlResult bad_kind = ctl(socket, R"(add-fault --json '{"kind": "explode", "target": {"device": "broom"}}')");
  const CtlResult bad_device = ctl(socket, R"(add-fault --json '{"kind": "drop", "target": {"device": "sonar"}}')");
  const CtlResult bad_id = ctl(socket, "clear-fault 99");
  const CtlResult set_period = ctl(socket, "--json set status_period_s 0.5");
  at(1.0);
  const CtlResult paused = ctl(socket, "--json pause");
  at(1.0);
  const CtlResult status_1 = ctl(socket, "--json status");
  at(0.5);
  const CtlResult status_2 = ctl(socket, "--json status");
  at(0.5);
  const CtlResult resumed = ctl(socket, "--json resume");
  at(2.0);
  done = true;
  driver.join();
  gps_reader.join();
  ::close(broom);
  ::close(gps);
  ASSERT_EQ(run.stop(), 0) << run.output();

  // The control replies.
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
  const int touched = after[0]["frames_touched"].get<int>();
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

  // The drop on the wire: before, every ACTUATE answered; while active, answered and
  // unanswered alternate and the unanswered ones are exactly frames_touched; after the
  // clear, every one answered again (up to the pause).
  const auto w = fault_windows(run.run_path("events.jsonl"));
  ASSERT_EQ(w.count("live-drop"), 1u);
  const Window& drop = w.at("live-drop");
  int before_ok = 0, before_n = 0, in_ok = 0, in_n = 0, alternations = 0, unanswered_all = 0, after_ok = 0, after_n = 0;
  int previous = -1;
  for (const auto& e : exchanges) {
    const double t = e.request_s;
    if (t < drop.on_wall_s - 0.1) {
      ++before_n;
      before_ok += e.replies == 1 ? 1 : 0;
    } else if (t > drop.on_wall_s - 0.1 && t < drop.off_wall_s + 0.1) {
      unanswered_all += e.replies == 0 ? 1 : 0;
      if (drop.contains(t)) {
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
  EXPECT_EQ(marks_of(read_file(run.run_path("faults.log")), "broom", 1, "live-drop").size(), static_cast<std::size_t>(touched));
  EXPECT_GE(after_n, 10);
  EXPECT_EQ(after_ok, after_n);
  EXPECT_GE(drop.off_wall_s, cleared.t_before_s - 0.02);
  EXPECT_LE(drop.off_wall_s, cleared.t_after_s + 0.02);

  // pause: no step, so no truth row and not one byte on either line (the GPS's 1 Hz epochs
  // stop too) until resume; virtual time goes on from where it stood.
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
  std::printf("live drop: %d of %d ACTUATEs answered while active, %d unanswered in all, frames_touched %d (listed %d while "
              "active)\n",
              in_ok, in_n, unanswered_all, touched, live[0]["frames_touched"].get<int>());
}

// ---------------------------------------------------------------- determinism

constexpr const char* kRandomSerialScenario = R"(name: random-serial-faults
description: random faults on the unsolicited serial traffic (GPS epochs, modem heartbeats)
faults:
  - {name: gps-drop, kind: drop, target: {device: gps}, params: {probability: 0.3}, trigger: {at_s: 2}, duration_s: 10}
  - {name: gps-bits, kind: corrupt, target: {device: gps}, params: {mode: bits, bits: 3, probability: 0.5}, trigger: {at_s: 12}, duration_s: 10}
  - {name: gps-garbage, kind: garbage, target: {device: gps}, params: {rate_hz: 3}, trigger: {at_s: 5}, duration_s: 10}
  - {name: gps-noise, kind: noise, target: {device: gps, field: x_m}, params: {sigma: 5}, trigger: {at_s: 3}, duration_s: 20}
  - {name: gps-jitter, kind: delay, target: {device: gps}, params: {delay_s: 0.01, jitter_s: 0.3}, trigger: {at_s: 22}, duration_s: 6}
  - {name: modem-garbage, kind: garbage, target: {device: micromodem}, params: {rate_hz: 2}, trigger: {at_s: 1}, duration_s: 25}
  - {name: modem-drop, kind: drop, target: {device: micromodem}, params: {probability: 0.5}, trigger: {at_s: 5}, duration_s: 2, repeat: {count: 0, every_s: 5}, chance: 0.6}
)";

TEST(SerialFaultEndToEnd, SameSeedGivesByteIdenticalSerialFaultLogsInFastMode) {
  auto run = [&](const std::string& name, int seed) {
    const std::string dir = fresh_dir(name);
    write_file(dir + "/scenario.yaml", kRandomSerialScenario);
    std::vector<std::string> argv = run_argv(dir, {"gps", "umodem"}, {});
    std::string command;
    for (const auto& a : argv) command += "'" + a + "' ";
    const auto r = run_command(fmt::format("{} --fast --duration 30 --seed {} --control none --scenario {}/scenario.yaml", command,
                                           seed, dir));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return dir + "/run";
  };
  const std::string a = run("seed-a", 7), b = run("seed-b", 7), c = run("seed-c", 8);
  for (const char* log : {"/faults.log", "/truth.csv", "/events.jsonl", "/serial-gps.log", "/serial-umodem.log"}) {
    const std::string text = read_file(a + log);
    EXPECT_GT(text.size(), 1000u) << log;
    EXPECT_EQ(text, read_file(b + log)) << log << " differs between two runs with seed 7";
  }
  // Every kind left its marks, and the other seed's random faults are other ones.
  const std::string marks = read_file(a + "/faults.log");
  for (const char* action : {" tx dropped fault=1:gps-drop", " tx corrupted fault=2:gps-bits", " tx garbage fault=3:gps-garbage",
                             " tx delayed fault=5:gps-jitter", " tx garbage fault=6:modem-garbage", " tx dropped fault=7:modem-drop"})
    EXPECT_NE(marks.find(action), std::string::npos) << action;
  EXPECT_NE(marks, read_file(c + "/faults.log")) << "another seed, other random faults";
  // The decoded logs' second column is the host's clock (not the run's): equal once it is set aside.
  const auto without_wall = [](const std::string& text) {
    std::istringstream in(text);
    std::string out;
    for (std::string line; std::getline(in, line);) {
      const auto first = line.find_first_not_of(' ');
      const auto s1 = line.find(' ', first);
      const auto s2 = line.find(' ', s1 + 1);
      out += line.substr(0, s1) + line.substr(s2) + "\n";
    }
    return out;
  };
  for (const char* log : {"/serial-gps.decoded.log", "/serial-umodem.decoded.log"}) {
    const std::string text = read_file(a + log);
    EXPECT_GT(text.size(), 100u) << log;
    EXPECT_EQ(without_wall(text), without_wall(read_file(b + log))) << log;
    if (text != read_file(b + log)) std::printf("note: %s differs in its t_wall column between the two fast runs\n", log);
  }
}

}  // namespace
}  // namespace lauv::test

namespace lauv::test {
namespace {

// error_reply through the control socket, as the Keller driver sees it: every F73 answered
// with the exception (keller.md's vector `FA C9 02 60 86`), the local echo untouched; after
// clear-fault the readings come back. The GX3's protocol has no error replies: refused.
TEST(SerialFaultEndToEnd, ErrorReplyFaultGivesTheProtocolsExceptionUntilCleared) {
  BridgeRun run("error-reply", {"keller", "ahrs"}, "");
  const std::string socket = run.run_path("control.sock");
  const int keller = open_like_a_driver(run.tty("keller"), B9600);
  ASSERT_GE(keller, 0) << run.output();
  ASSERT_TRUE(wait_for_sim_time(run.run_path(""), 0.5)) << run.output();  // the cell powers up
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
  ASSERT_TRUE(wait_for_sim_time_to_advance(run.run_path(""), 0.02));  // takes effect at the next step
  const std::string refused = exchange(p1, 5);
  const std::string expected = std::string("\xFA\x49\x01\xA1\xA7", 5) + std::string("\xFA\xC9\x02\x60\x86", 5);
  EXPECT_EQ(refused, expected);

  const CtlResult cleared = ctl(socket, "--json clear-fault 1");
  ASSERT_EQ(cleared.exit_code, 0) << cleared.err;
  ASSERT_TRUE(wait_for_sim_time_to_advance(run.run_path(""), 0.02));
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
