// Each serial twin driven through its pty by this test process playing the on-board driver,
// from the protocol spec alone (/work/shared/protocols/*.md): the spec's start-up sequence in
// order, then ~10 s of the driver's periodic traffic at the spec's rate. Every reply is
// checked for framing and checksum, latency (the spec's device latency + the bytes' time on
// the wire + a scheduling tolerance for a shared host), byte pacing (a long reply cannot
// arrive faster than the baud rate allows) and physical values against the run's truth.csv
// (matched by CLOCK_REALTIME receive time). One `lauv-hil run --realtime` per test with only
// that device enabled, so ctest runs the tests in parallel.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "bridge_facts.h"
#include "child_process.h"
#include "driver_protocols.h"
#include "config/bridge_config.h"
#include "micromodem_twin.h"
#include "nmea_gps_twin.h"
#include "pty_driver.h"
#include "run_command.h"
#include "serial_traffic_log.h"
#include "test_paths.h"
#include "truth_log.h"

namespace lauv::test {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
// The bridge takes the driver's bytes in at its next 10 ms physics step.
constexpr double kBridgeStep_s = 0.01;
// A shared 2-core host: generous, but far below any of the drivers' own timeouts. Judged on
// the median over all replies (expect_latency()), never on a single reply: how late the
// slowest replies are on a loaded host is tools/rt-report's business, not a test verdict.
constexpr double kSchedulingTolerance_s = 0.030;
// How long the test waits for a reply before calling it missing (far above any latency).
constexpr double kReplyTimeout_s = 2.0;
// Latencies in the daemon's virtual time (serial-<device>.log t_sim): its step quantises them.
constexpr double kVirtualTimeSlack_s = kBridgeStep_s + 1e-6;
// A stamp of this process can be late by a scheduling slice: a reply may look this much shorter.
constexpr double kReaderSlack_s = 0.001;
// A reply whose bytes take at least this long on the wire has its pacing checked.
constexpr double kMinPacedSpan_s = 0.002;

const char* const kDevices[] = {"broom", "scrtv4", "keller", "ahrs", "umodem", "gps"};

const bridge::BridgeConfig& shipped_config() {
  static const bridge::BridgeConfig c = bridge::load_bridge_config(source_path("config/lauv.yaml"));
  return c;
}

// `lauv-hil run --realtime` with devices_on: serial and only `device` enabled.
class BridgeRun {
 public:
  BridgeRun(const std::string& device, const std::vector<std::string>& extra_sets = {})
      : dir_(::testing::TempDir() + "/lauv-e2e-serial-" + device), tty_(dir_ + "/tty") {
    run_command("rm -rf " + dir_ + " && mkdir -p " + dir_);
    std::vector<std::string> argv = {binary_path("lauv-hil"), "run", "--config", source_path("config/lauv.yaml"),
                                     "--realtime", "--log-dir", dir_ + "/run", "--quiet",
                                     "--set", "devices_on=serial", "--set", "serial.tty_dir=" + tty_};
    for (const char* other : kDevices)
      if (device != other) {
        argv.push_back("--set");
        argv.push_back(fmt::format("serial.devices.{}.enabled=false", other));
      }
    for (const auto& s : extra_sets) {
      argv.push_back("--set");
      argv.push_back(s);
    }
    bridge_ = std::make_unique<ChildProcess>(argv, dir_ + "/bridge.out");
  }
  std::string tty(const std::string& name) const { return tty_ + "/" + name; }
  std::string output() const { return read_file(dir_ + "/bridge.out"); }
  std::string run_file(const std::string& name) const { return read_file(dir_ + "/run/" + name); }
  std::string run_dir() const { return dir_ + "/run"; }
  // The fact a driver waits for instead of sleeping through the device's boot: the daemon's
  // virtual time is past it (the twins boot in virtual time; a loaded host takes longer).
  void wait_past_boot(double boot_s) const {
    ASSERT_TRUE(wait_for_sim_time(run_dir(), boot_s + 0.05)) << "the bridge never reached t = " << boot_s << " s\n" << output();
  }
  // Stops the bridge (SIGTERM) and reads its truth.
  TruthLog stop() {
    EXPECT_EQ(bridge_->stop(SIGTERM), 0) << output();
    return TruthLog::load(dir_ + "/run/truth.csv");
  }

 private:
  std::string dir_, tty_;
  std::unique_ptr<ChildProcess> bridge_;
};

// What a reply did on the wire.
struct ReplyTiming {
  double request_s = 0;      // wall time the request was written
  double first_byte_s = 0;   // receive stamps
  double last_byte_s = 0;
  std::size_t bytes = 0;
};

ReplyTiming timing_of(double request_s, const std::vector<TimedBytes>& chunks) {
  ReplyTiming t;
  t.request_s = request_s;
  t.bytes = total_bytes(chunks);
  if (!chunks.empty()) {
    t.first_byte_s = chunks.front().t_wall_s;
    t.last_byte_s = chunks.back().t_wall_s;
  }
  return t;
}

// Collects per-device timing numbers, asserts each reply, and prints a summary.
class TimingStats {
 public:
  TimingStats(std::string device, int baud, double device_latency_s)
      : device_(std::move(device)), byte_time_s_(byte_time_s(baud)), device_latency_s_(device_latency_s) {}

  // The whole reply is in within the device's latency + its time on the wire (+ tolerance):
  // recorded here, judged over all replies by expect_latency().
  void check_latency(const ReplyTiming& t, const std::string& what) {
    const double latency_s = t.last_byte_s - t.request_s;
    const double limit_s = device_latency_s_ + kBridgeStep_s + static_cast<double>(t.bytes) * byte_time_s_ + kSchedulingTolerance_s;
    latencies_s_.push_back(latency_s);
    excess_s_.push_back(latency_s - limit_s);
    if (latency_s > limit_s) late_.push_back(fmt::format("{}: {:.1f} ms (limit {:.1f} ms)", what, latency_s * 1e3, limit_s * 1e3));
  }
  // The median reply is within its limit: a twin that answered a step or more too late every
  // time fails; a loaded host delaying some replies (this process's reads included) does not.
  void expect_latency(std::size_t at_least) const {
    ASSERT_GE(excess_s_.size(), std::max<std::size_t>(at_least, 1)) << device_ << ": too few replies to judge the latency";
    std::vector<double> sorted = excess_s_;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_LE(sorted[sorted.size() / 2], 0.0) << device_ << ": the median reply is late; late replies:\n"
                                              << fmt::format("{}", fmt::join(late_, "\n"));
  }
  // A long reply's bytes arrive no faster than the baud rate: first to last byte at least
  // 0.8 x bytes x 10 / baud (- 1 ms for this process's stamps). On a shared host a descheduled reader (or a late bridge wake)
  // sometimes takes a reply in one gulp: printed in summary(), not judged (see expect_long_replies()).
  void check_pacing(const ReplyTiming& t, const std::string& what) {
    const double wire_s = static_cast<double>(t.bytes) * byte_time_s_;
    if (wire_s < kMinPacedSpan_s) return;
    const double span_s = t.last_byte_s - t.first_byte_s;
    pacing_ratio_.push_back(span_s / wire_s);
    if (span_s < 0.8 * wire_s - kReaderSlack_s)
      too_fast_.push_back(fmt::format("{}: {} bytes in {:.2f} ms (line: {:.2f} ms)", what, t.bytes, span_s * 1e3, wire_s * 1e3));
  }
  // Only counts the long replies: their pacing is judged on the bridge's log
  // (expect_paced_in_log). As this process saw them is printed, not judged: a descheduled
  // reader on a loaded host takes whole frames in one read (39 % of the Keller's at load 6,
  // nearly all SCRTv4 STATE frames at load 11), however well the bridge paced them.
  void expect_long_replies(std::size_t at_least) const {
    EXPECT_GE(pacing_ratio_.size(), at_least) << device_ << ": too few long replies";
  }
  void value_error(double e) { value_errors_.push_back(std::abs(e)); }
  std::string summary() const {
    const auto stats = [](std::vector<double> v, double scale) {
      if (v.empty()) return std::string("-");
      std::sort(v.begin(), v.end());
      return fmt::format("median {:.2f} p95 {:.2f} max {:.2f}", v[v.size() / 2] * scale,
                         v[std::min(v.size() - 1, v.size() * 95 / 100)] * scale, v.back() * scale);
    };
    return fmt::format("{}: {} replies; latency [ms] {} ({} over the limit); pacing span/wire {} ({} of {} under 0.8); |value error| {}",
                       device_, latencies_s_.size(), stats(latencies_s_, 1e3), late_.size(), stats(pacing_ratio_, 1.0),
                       too_fast_.size(), pacing_ratio_.size(), stats(value_errors_, 1.0));
  }

 private:
  std::string device_;
  double byte_time_s_;
  double device_latency_s_;
  std::vector<double> latencies_s_, excess_s_, pacing_ratio_, value_errors_;
  std::vector<std::string> too_fast_, late_;
};

// The envelope of a truth quantity over the rows around a receive time: the device sampled
// somewhere in there (the step it answered in, plus scheduling).
struct Envelope {
  double lo = 0, hi = 0;
  double distance(double v) const { return v < lo ? lo - v : (v > hi ? v - hi : 0.0); }
};

template <class Get>
Envelope envelope(const TruthLog& truth, double t0_wall_s, double t1_wall_s, Get get) {
  auto rows = truth.between_wall(t0_wall_s, t1_wall_s);
  Envelope e;
  if (rows.empty()) {
    const double v = get(truth.nearest_wall(0.5 * (t0_wall_s + t1_wall_s)));
    return {v, v};
  }
  e.lo = e.hi = get(rows.front());
  for (const auto& r : rows) {
    e.lo = std::min(e.lo, get(r));
    e.hi = std::max(e.hi, get(r));
  }
  return e;
}

// Rows the reply's values come from: from one step before the request was taken in to the
// reply's arrival (plus scheduling slack).
constexpr double kSampleWindowBefore_s = 0.03;

// ---------------------------------------------------------------- LUCL (BROOM, SCRTv4)

std::string as_string(const std::vector<std::uint8_t>& b) { return std::string(b.begin(), b.end()); }

// A LUCL frame from a byte stream: sync, SIZE 1..127, CMD, payload, checksum.
struct LuclFrame {
  std::uint8_t cmd = 0;
  std::string payload;
  std::size_t length = 0;
  double first_byte_s = 0, last_byte_s = 0;
};

// Splits `stream` (bytes with per-byte stamps) into frames; problem says why it stopped.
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

// The twin's (or the driver's) bytes as the daemon logged them, stamped with its t_sim.
StampedStream logged_stream(const BridgeRun& run, const std::string& log, bool from_device) {
  const SimStampedBytes b = serial_stream(load_serial_log(run.run_dir() + "/" + log), from_device);
  StampedStream s;
  s.bytes = b.bytes;
  s.t = b.t_sim_s;
  return s;
}

// A periodic stream judged in the daemon's virtual time (its log's t_sim, where a frame's
// bytes left: a loaded host makes some late, never early), over all of it: the frames fill
// the period's grid from the first to the last, at most one per slot (one extra for a late
// frame at an edge) and at most 5 % of the slots empty (a twin whose stream was stalled
// resumes on its grid rather than bursting the missed frames out), and the mean period over
// the whole span is the nominal one within 1 %.
void expect_periodic(const std::vector<double>& starts_sim_s, double period_s, const std::string& what) {
  ASSERT_GE(starts_sim_s.size(), 3u) << what;
  const double span_s = starts_sim_s.back() - starts_sim_s.front();
  const long slots = std::max(1L, std::lround(span_s / period_s));
  const long intervals = static_cast<long>(starts_sim_s.size()) - 1;
  EXPECT_LE(intervals, slots + 1) << what << ": " << starts_sim_s.size() << " frames in " << slots << " periods";
  EXPECT_GE(static_cast<double>(intervals), 0.95 * static_cast<double>(slots) - 1.0)
      << what << ": " << starts_sim_s.size() << " frames in " << slots << " periods";
  EXPECT_NEAR(span_s / static_cast<double>(slots), period_s, 0.01 * period_s) << what << " mean period";
}

// The bridge paces what it writes, judged on its own clock (serial-<device>.log, whose virtual
// time of a device block is when its first byte was due): no block starts before the line has
// carried the previous one (start >= previous start + its bytes x the byte time), and for a
// request/reply device no reply starts before its request arrived. Load only makes the writes
// later, never the line faster. A bridge that wrote a long reply at once fails.
void expect_paced_in_log(const BridgeRun& run, const std::string& log, int baud, bool replies_follow_requests,
                         std::size_t at_least_blocks) {
  const double bt = byte_time_s(baud);
  double line_idle_at = -1, t_request = -1;
  std::size_t blocks = 0;
  std::vector<std::string> too_early;
  for (const auto& b : load_serial_log(run.run_dir() + "/" + log)) {
    if (!b.from_device) {
      t_request = b.t_sim_s;
      continue;
    }
    if (b.t_sim_s < line_idle_at - 2e-6 && too_early.size() < 5)  // the log's 1-us rounding
      too_early.push_back(fmt::format("t_sim {:.6f}: {} bytes while the line still carried the previous block (until {:.6f})",
                                      b.t_sim_s, b.bytes.size(), line_idle_at));
    if (replies_follow_requests && t_request >= line_idle_at && b.t_sim_s < t_request - 2e-6 && too_early.size() < 5)
      too_early.push_back(fmt::format("t_sim {:.6f}: a reply before its request at {:.6f}", b.t_sim_s, t_request));
    line_idle_at = std::max(line_idle_at, b.t_sim_s) + static_cast<double>(b.bytes.size()) * bt;
    ++blocks;
  }
  EXPECT_GE(blocks, at_least_blocks) << log;
  EXPECT_TRUE(too_early.empty()) << log << ": blocks faster than " << baud << " baud (first 5):\n"
                                 << fmt::format("{}", fmt::join(too_early, "\n"));
}

// Where each line of a text stream that starts with `prefix` begins (NMEA devices).
std::vector<std::size_t> line_positions(const StampedStream& s, const std::string& prefix) {
  std::vector<std::size_t> out;
  for (std::size_t at = s.bytes.find(prefix); at != std::string::npos; at = s.bytes.find(prefix, at + 1))
    if (at == 0 || s.bytes[at - 1] == '\n') out.push_back(at);
  return out;
}
// Their stamps (t_sim for a logged stream).
std::vector<double> logged_line_starts(const StampedStream& s, const std::string& prefix) {
  std::vector<double> out;
  for (std::size_t at : line_positions(s, prefix)) out.push_back(s.t[at]);
  return out;
}

// The first of `times` after t (or -1).
double first_after(const std::vector<double>& times, double t) {
  for (double x : times)
    if (x > t) return x;
  return -1.0;
}

std::vector<LuclFrame> lucl_frames(const StampedStream& s, std::string& problem) {
  std::vector<LuclFrame> out;
  std::size_t i = 0;
  const auto u = [&](std::size_t k) { return static_cast<std::uint8_t>(s.bytes[k]); };
  while (i < s.bytes.size()) {
    if (u(i) != 0x2A) {
      problem = fmt::format("byte {} is {:02x}, not a sync", i, u(i));
      return out;
    }
    if (i + 2 > s.bytes.size()) break;
    const std::size_t size = u(i + 1);
    if (size == 0 || size > 127) {
      problem = fmt::format("SIZE {} at byte {}", size, i);
      return out;
    }
    const std::size_t n = size + 3;
    if (i + n > s.bytes.size()) {
      // The capture ends where the test stopped reading: a frame still on the wire then is
      // cut by the test, not by the device (every earlier frame is whole, or this would have
      // failed at the next sync). Only a cut frame followed by more bytes is the device's.
      break;
    }
    std::uint8_t x = 0;
    for (std::size_t k = i; k + 1 < i + n; ++k) x = static_cast<std::uint8_t>(x ^ u(k));
    if (u(i + n - 1) != (x | 0x80)) {
      problem = fmt::format("bad checksum at byte {}", i);
      return out;
    }
    out.push_back({u(i + 2), s.bytes.substr(i + 3, size - 1), n, s.t[i], s.t[i + n - 1]});
    i += n;
  }
  return out;
}

std::int16_t be16(const std::string& p, std::size_t i) {
  return static_cast<std::int16_t>((static_cast<std::uint8_t>(p[i]) << 8) | static_cast<std::uint8_t>(p[i + 1]));
}
int le16(const std::string& p, std::size_t i) {
  return static_cast<std::uint8_t>(p[i]) | (static_cast<std::uint8_t>(p[i + 1]) << 8);
}

// One request/reply exchange with a LUCL device: the reply must be exactly one frame.
LuclFrame lucl_exchange(int fd, const std::vector<std::uint8_t>& request, std::size_t reply_bytes, TimingStats& stats,
                        const std::string& what, double timeout_s = kReplyTimeout_s) {
  const double t_request = write_all(fd, request);
  const auto chunks = read_exactly_timed(fd, reply_bytes, timeout_s);
  StampedStream s;
  s.add(chunks);
  std::string problem;
  const auto frames = lucl_frames(s, problem);
  EXPECT_TRUE(problem.empty()) << what << ": " << problem << " in " << hex(s.bytes);
  EXPECT_EQ(frames.size(), 1u) << what << ": " << hex(s.bytes);
  if (frames.size() != 1) return {};
  const ReplyTiming t = timing_of(t_request, chunks);
  stats.check_latency(t, what);
  stats.check_pacing(t, what);
  return frames.front();
}

// ---------------------------------------------------------------- BROOM

TEST(SerialDevicesEndToEnd, BroomStartupThenActuateAt10HzMatchesTruthRpm) {
  BridgeRun run("broom");
  // broom.md: the device answers within about 40-50 ms; the twin's own latency is 1 ms.
  TimingStats stats("broom", 115200, 0.040);
  const std::string path = run.tty("broom");

  // Start-up 0: the baud probe at 115200 (the first candidate): ten 0x00, wait 100 ms,
  // discard; one 0x00, wait 100 ms, read one byte, which must be 0x2A.
  int fd = open_like_a_driver(path, B115200);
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

  // 3. Periodic: ACTUATE every 100 ms for 10 s (u = +0.5 for 5 s, then u = -0.25), STATE
  //    (mask of the previous reply) every 2 s after the ACTUATE exchange.
  struct ActuateReply {
    double request_s, received_s;
    double volts, amps;
    long rpm;
  };
  std::vector<ActuateReply> actuate;
  std::uint8_t state_mask = 0;
  int states = 0;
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
  ::close(fd);
  const TruthLog truth = run.stop();
  ASSERT_FALSE(truth.empty());
  EXPECT_EQ(actuate.size(), 100u);
  EXPECT_EQ(states, 5);
  {
    // The baud probe's answer in the daemon's time: the single 0x00 taken in -> the first
    // byte of the twin's answer, within about 50 ms (broom.md).
    const auto blocks = load_serial_log(run.run_dir() + "/serial-broom.log");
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
  stats.expect_latency(100);
  expect_paced_in_log(run, "serial-broom.log", 115200, true, 100);
  std::printf("%s\n", stats.summary().c_str());
  // The decoded log understood the same frames.
  const std::string decoded = run.run_file("serial-broom.decoded.log");
  EXPECT_NE(decoded.find("D>dev ACTUATE mode=rpm a=-150 -> +1250 rpm"), std::string::npos);
  EXPECT_NE(decoded.find("dev>D ACTUATE reply "), std::string::npos);
  EXPECT_NE(decoded.find("dev>D VERSION 1.2.0"), std::string::npos);
}

// ---------------------------------------------------------------- SCRTv4

TEST(SerialDevicesEndToEnd, Scrtv4StartupThenFinCommandsAt80HzAndStateAt10Hz) {
  BridgeRun run("scrtv4");
  // scrtv4.md: start-up replies within 1 s; the twin answers in 1 ms.
  TimingStats stats("scrtv4", 115200, 0.001);
  const int fd = open_like_a_driver(run.tty("scrtv4"), B115200);
  ASSERT_GE(fd, 0) << run.output();
  run.wait_past_boot(0.2);

  // 1. STATE [0], then CHECK_FUSES: a 0x0C frame, fuses OK (vectors 1-3; no reply to rate 0).
  write_all(fd, lucl_frame(0x01, {0x00}));
  const LuclFrame fuses = lucl_exchange(fd, lucl_frame(0x0C), 5, stats, "CHECK_FUSES", 1.0);
  EXPECT_EQ(fuses.cmd, 0x0C);
  EXPECT_EQ(hex(fuses.payload), "00");
  // 2. PARAMS_CON: R = byte 6 (vector 5).
  const LuclFrame con = lucl_exchange(fd, lucl_frame(0x02), 11, stats, "PARAMS_CON", 1.0);
  ASSERT_EQ(con.payload.size(), 7u);
  EXPECT_EQ(hex(con.payload), "32 00 20 4e 00 00 c8");
  const int resolution = static_cast<std::uint8_t>(con.payload[6]);
  // 3. PARAMS_EFF: E-[i] at bytes 18.., E+[i] at 26.. (vector 7); both non-zero and summed > 0.
  const LuclFrame eff = lucl_exchange(fd, lucl_frame(0x04), 46, stats, "PARAMS_EFF", 1.0);
  ASSERT_EQ(eff.payload.size(), 42u);
  double e_minus[4], e_plus[4];
  for (int i = 0; i < 4; ++i) {
    e_minus[i] = le16(eff.payload, 18 + 2 * static_cast<std::size_t>(i));
    e_plus[i] = le16(eff.payload, 26 + 2 * static_cast<std::size_t>(i));
    EXPECT_GT(e_minus[i], 0);
    EXPECT_GT(e_plus[i], 0);
  }
  // DUNE's Servo Directions on lauv-xplore-1.
  const double direction[4] = {-1, +1, -1, +1};
  const auto demand_for = [&](int i, double angle_rad) {
    const double device_deg = std::clamp(direction[i] * angle_rad * kDegPerRad, -e_minus[i], e_plus[i]);
    const double d = std::round((device_deg + e_minus[i]) * resolution / (e_minus[i] + e_plus[i]));  // half away from zero
    return static_cast<std::uint8_t>(std::min<double>(d, resolution));
  };
  for (std::uint8_t i = 0; i < 4; ++i) write_all(fd, lucl_frame(0x09, {i, demand_for(i, 0.0)}));  // centre
  EXPECT_EQ(demand_for(0, 0.0), 100);  // vector 8
  // 4. STATE [10]: a 0x01 frame within 1 s.
  const double t_rate = write_all(fd, lucl_frame(0x01, {10}));
  const auto first = read_exactly_timed(fd, 52, 1.0 + kReplyTimeout_s);
  ASSERT_EQ(total_bytes(first), 52u);
  EXPECT_EQ(static_cast<std::uint8_t>(joined(first)[2]), 0x01);
  EXPECT_LE(first.back().t_wall_s - t_rate, 1.0 + kReplyTimeout_s);  // "within 1 s": in virtual time below

  // Periodic: the allocator commands all four fins at 20 Hz (80 SERVO_SET/s) for 10 s, a
  // slow sine of 10 deg amplitude, a quarter period apart; the device streams STATE.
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
        const auto f = lucl_frame(0x09, {static_cast<std::uint8_t>(i), demand_for(i, c.angle_rad[i])});
        burst.insert(burst.end(), f.begin(), f.end());
      }
      c.t_wall_s = write_all(fd, burst);
      commands.push_back(c);
    }
    done = true;
  });
  StampedStream stream;
  stream.add(first);
  while (!done) stream.add(read_chunks_for(fd, 0.2));
  allocator.join();
  stream.add(read_chunks_for(fd, 0.15));
  ::close(fd);
  const TruthLog truth = run.stop();
  ASSERT_FALSE(truth.empty());

  std::string problem;
  const auto frames = lucl_frames(stream, problem);
  EXPECT_TRUE(problem.empty()) << problem;
  ASSERT_GE(frames.size(), 95u);  // 10 s at 10 Hz
  // The same frames as the daemon logged them, with its virtual time: the k-th STATE the
  // driver read is the k-th the twin sent. The twin computed each in the step holding its
  // nominal time on the stream's 100 ms grid. Frames leave on time or late (a loaded host),
  // never early: the grid's phase is the most common phase of the send times (to 1 ms), and
  // a frame's nominal time is the last grid point at or before it (less the timer's jitter).
  std::string log_problem;
  std::vector<LuclFrame> logged_states;
  for (const auto& f : lucl_frames(logged_stream(run, "serial-scrtv4.log", true), log_problem))
    if (f.cmd == 0x01 && f.payload.size() == 48u) logged_states.push_back(f);
  EXPECT_TRUE(log_problem.empty()) << log_problem;
  ASSERT_GE(logged_states.size(), frames.size()) << "the test read more STATE frames than the daemon logged";
  // When the twin sent each STATE in its own time (serial-scrtv4.decoded.log: the scheduled
  // departure, never moved by a late wake), the k-th line for the k-th frame.
  std::vector<double> state_sim_s;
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
      const double reported_rad = (le16(f.payload, b + 4) - e_minus[i]) / kDegPerRad * direction[i];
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
  // The fins follow the commands (the vehicle's 12 deg position-fault check): the truth fin
  // angle 50 ms after a SERVO_SET took effect is within the demand's 0.4 deg step and the slew
  // of the sine, in the daemon's virtual time (serial-scrtv4.log's intake, truth.csv's t_sim).
  double worst_deg = 0;
  std::size_t servo_sets = 0;
  {
    std::string driver_problem;
    const auto requests = lucl_frames(logged_stream(run, "serial-scrtv4.log", false), driver_problem);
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
      const double device_deg = demand * (e_minus[i] + e_plus[i]) / resolution - e_minus[i];
      const double commanded_rad = direction[i] * device_deg / kDegPerRad;
      const TruthRow& r = truth.nearest_sim(f.first_byte_s + 0.05);
      worst_deg = std::max(worst_deg, std::abs(r.fin_rad[static_cast<std::size_t>(i)] - commanded_rad) * kDegPerRad);
    }
    EXPECT_GE(judged, 50u) << "commands on the driver's 20 Hz cadence";
  }
  EXPECT_GE(servo_sets, 4u + 4u * 190u) << "SERVO_SET frames in serial-scrtv4.log";
  EXPECT_LT(worst_deg, 1.5) << "fins do not follow SERVO_SET";
  {
    // The stream's 10 Hz and the start-up's "within 1 s", in the daemon's virtual time
    // (serial-scrtv4.log): every STATE frame the twin sent, from the first.
    const std::vector<double>& state_starts = state_sim_s;  // scheduled departures (decoded log)
    ASSERT_GE(state_starts.size(), frames.size()) << "the test read more STATE frames than the daemon logged";
    expect_periodic(state_starts, 0.1, "STATE");
    const StampedStream requests = logged_stream(run, "serial-scrtv4.log", false);
    const std::string rate_10 = as_string(lucl_frame(0x01, {10}));
    const auto at = requests.bytes.find(rate_10);
    ASSERT_NE(at, std::string::npos) << "no STATE [10] in serial-scrtv4.log";
    EXPECT_LE(state_starts.front() - requests.t[at], 1.0) << "first STATE after STATE [10], virtual time";
  }
  stats.expect_latency(3);
  stats.expect_long_replies(90);
  expect_paced_in_log(run, "serial-scrtv4.log", 115200, false, 90);
  std::printf("%s; fin tracking 50 ms after a command: max %.2f deg\n", stats.summary().c_str(), worst_deg);
  const std::string decoded = run.run_file("serial-scrtv4.decoded.log");
  EXPECT_NE(decoded.find("D>dev SERVO_SET servo 0 demand 100 -> device +0.0 deg, fin +0.0 deg"), std::string::npos);
  EXPECT_NE(decoded.find("dev>D STATE P="), std::string::npos);
}

// ---------------------------------------------------------------- Keller

TEST(SerialDevicesEndToEnd, KellerStartupZeroingThenP1AndTob1At10HzMatchTruthDepth) {
  BridgeRun run("keller");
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
  const TruthLog truth = run.stop();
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

// ---------------------------------------------------------------- 3DM-GX3

TEST(SerialDevicesEndToEnd, Gx3StartupThenCcPollsAt50HzMatchTruthAttitudeAndRates) {
  // A heading that makes yaw non-trivial (the device reports it magnetic).
  BridgeRun run("ahrs", {"simulation.initial.heading_deg=30"});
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
  struct Sample {
    std::string frame;
    ReplyTiming t;
  };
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
  const TruthLog truth = run.stop();
  ASSERT_FALSE(truth.empty());

  const auto& env = shipped_config().simulation.environment;
  const double declination_deg = std::atan2(env.magnetic_field_ned_T.y(), env.magnetic_field_ned_T.x()) * kDegPerRad;
  const auto wrap180 = [](double deg) { return std::remainder(deg, 360.0); };
  double worst_euler_deg = 0, worst_rate = 0;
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
  stats.expect_latency(500);
  stats.expect_long_replies(500);
  expect_paced_in_log(run, "serial-ahrs.log", 115200, true, 500);
  std::printf("%s; worst Euler %.3f deg, worst rate %.5f rad/s\n", stats.summary().c_str(), worst_euler_deg, worst_rate);
  const std::string decoded = run.run_file("serial-ahrs.decoded.log");
  EXPECT_NE(decoded.find("D>dev CC poll"), std::string::npos);
  EXPECT_NE(decoded.find("dev>D CC accel=("), std::string::npos);
}

// ---------------------------------------------------------------- NMEA (Micro-Modem, GPS)

struct NmeaLine {
  std::string text;  // without CR LF
  double first_byte_s = 0, last_byte_s = 0;
  std::size_t bytes = 0;  // with CR LF
};

// Splits a stream into CR LF lines; every byte must belong to a complete "$...*HH\r\n".
std::vector<NmeaLine> nmea_lines(const StampedStream& s, std::vector<std::string>& problems) {
  std::vector<NmeaLine> out;
  std::size_t start = 0;
  while (start < s.bytes.size()) {
    const std::size_t end = s.bytes.find("\r\n", start);
    if (end == std::string::npos) {
      problems.push_back("unterminated tail: " + s.bytes.substr(start, 60));
      break;
    }
    NmeaLine l{s.bytes.substr(start, end - start), s.t[start], s.t[end + 1], end + 2 - start};
    const std::size_t star = l.text.rfind('*');
    if (l.text.empty() || l.text[0] != '$' || star == std::string::npos || star + 3 != l.text.size()) {
      problems.push_back("malformed: " + l.text);
    } else {
      std::uint8_t x = 0;
      for (std::size_t i = 1; i < star; ++i) x = static_cast<std::uint8_t>(x ^ static_cast<std::uint8_t>(l.text[i]));
      if (fmt::format("{:02X}", x) != l.text.substr(star + 1)) problems.push_back("bad checksum: " + l.text);
      if (l.bytes > 255) problems.push_back("longer than 255 bytes: " + l.text);
    }
    out.push_back(l);
    start = end + 2;
  }
  return out;
}

std::vector<std::string> fields_of(const std::string& text) {
  std::vector<std::string> f;
  const std::size_t star = text.rfind('*');
  std::stringstream in(text.substr(1, star == std::string::npos ? std::string::npos : star - 1));
  std::string field;
  while (std::getline(in, field, ',')) f.push_back(field);
  if (!text.empty() && text[star == std::string::npos ? text.size() - 1 : star - 1] == ',') f.push_back("");
  return f;
}

std::string with_checksum(const std::string& body) {
  std::uint8_t x = 0;
  for (const char c : body) x = static_cast<std::uint8_t>(x ^ static_cast<std::uint8_t>(c));
  return fmt::format("${}*{:02X}\r\n", body, x);
}

TEST(SerialDevicesEndToEnd, MicroModemConfigurationThenTransponderPingsMatchGeometry) {
  BridgeRun run("umodem");
  // micromodem-lbl.md: "A real modem echoes each command in well under 100 ms."
  TimingStats stats("umodem", 19200, 0.100);
  const int fd = open_like_a_driver(run.tty("umodem"), B19200);
  ASSERT_GE(fd, 0) << run.output();
  run.wait_past_boot(0.5);
  flush_input(fd);  // 1. DUNE flushes at open
  StampedStream stream;
  struct Sent {
    std::string text;
    double t_wall_s;
  };
  std::vector<Sent> sent;
  const auto send = [&](const std::string& line) {
    sent.push_back({line, write_all(fd, line)});
    return sent.back().t_wall_s;
  };
  // 2. The five NVRAM parameters, in order, each followed by a fixed 4 s listening window.
  const char* config[] = {"$CCCFG,SRC,1*31\r\n", "$CCCFG,NRV,0*38\r\n", "$CCCFG,CTO,10*1B\r\n", "$CCCFG,TAT,20*01\r\n",
                          "$CCCFG,XST,0*2D\r\n"};
  for (const char* line : config) {
    send(line);
    stream.add(read_chunks_for(fd, 4.0));
  }
  // Ping cycle: benthos1 and benthos2 (25000 and 27000 Hz replies) every 3 s + 0.5 s of
  // blocking; a range report for beacon 0 after the first ping.
  const auto& cfg = shipped_config();
  // The fact a driver waits for: the line it expects has come in whole (not a fixed window).
  const auto read_until_heard = [&](const std::string& prefix, std::size_t from, double timeout_s) {
    const double give_up = wall_now_s() + timeout_s;
    const auto heard = [&] {
      const auto at = stream.bytes.find(prefix, from);
      return at != std::string::npos && stream.bytes.find("\r\n", at) != std::string::npos;
    };
    while (!heard() && wall_now_s() < give_up) stream.add(read_chunks_for(fd, 0.05));
    EXPECT_TRUE(heard()) << "no " << prefix << " line";
  };
  const double t_pings = wall_now_s();
  std::string report;
  for (int ping = 0; ping < 3; ++ping) {
    while (wall_now_s() < t_pings + 3.5 * ping) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const std::size_t from = stream.bytes.size();
    send("$CCPNT,26000,5,5,2000,25000,27000,0,0,1\r\n");
    read_until_heard("$SNTTA", from, 2.3 + kReplyTimeout_s);
    if (ping == 0) {
      // The range of beacon 0 from the $SNTTA just heard, as DUNE reports it (integer metres).
      std::vector<std::string> problems;
      for (const auto& l : nmea_lines(stream, problems)) {
        const auto f = fields_of(l.text);
        if (f[0] == "SNTTA" && f.size() >= 2 && !f[1].empty())
          report = with_checksum(fmt::format("CCMUC,1,15,{:04X}", 0x1000 | static_cast<int>(std::strtod(f[1].c_str(), nullptr) * 1500.0)));
      }
      ASSERT_FALSE(report.empty());
      const std::size_t report_from = stream.bytes.size();
      send(report);
      read_until_heard("$CATXF", report_from, 1.4 + kReplyTimeout_s);
    }
  }
  stream.add(read_chunks_for(fd, 0.2));
  ::close(fd);
  const TruthLog truth = run.stop();
  ASSERT_FALSE(truth.empty());

  std::vector<std::string> problems;
  const auto lines = nmea_lines(stream, problems);
  EXPECT_TRUE(problems.empty()) << fmt::format("{}", fmt::join(problems, "\n"));
  // Each command: the modem's lines between it and the next command.
  const auto replies_to = [&](std::size_t k) {
    std::vector<NmeaLine> out;
    const double until = k + 1 < sent.size() ? sent[k + 1].t_wall_s : 1e300;
    for (const auto& l : lines)
      if (l.first_byte_s > sent[k].t_wall_s && l.first_byte_s < until && l.text.rfind("$CAREV,", 0) != 0) out.push_back(l);
    return out;
  };
  for (std::size_t k = 0; k < 5; ++k) {
    const auto r = replies_to(k);
    ASSERT_EQ(r.size(), 1u) << sent[k].text;
    // The echo $CACFG with the same name and value (vector 2-3).
    std::string expected = sent[k].text.substr(0, sent[k].text.find('*'));
    expected.replace(1, 2, "CA");
    EXPECT_EQ(r[0].text.substr(0, r[0].text.find('*')), expected);
    const ReplyTiming t{sent[k].t_wall_s, r[0].first_byte_s, r[0].last_byte_s, r[0].bytes};
    stats.check_latency(t, expected);
    stats.check_pacing(t, expected);
  }
  // Geometry: slant range from the transducer (the CB plus its offset) to each beacon.
  const auto& umodem = cfg.devices.params<shim::MicroModemParams>("serial/umodem");
  const auto range_to = [&](int beacon_id, const TruthRow& r) {
    for (const auto& b : cfg.simulation.environment.lbl_beacons)
      if (b.id == beacon_id) {
        const double psi = r.heading_deg / kDegPerRad;  // afloat: roll and pitch are small; the offset is 0 on the LAUV
        const double n = r.x_m + std::cos(psi) * umodem.transducer_x_m - std::sin(psi) * umodem.transducer_y_m;
        const double e = r.y_m + std::sin(psi) * umodem.transducer_x_m + std::cos(psi) * umodem.transducer_y_m;
        const double d = r.depth_m + umodem.transducer_z_m;
        return std::hypot(b.position_ned_m.x() - n, b.position_ned_m.y() - e, b.position_ned_m.z() - d);
      }
    return std::nan("");
  };
  int pings_checked = 0;
  for (std::size_t k = 5; k < sent.size(); ++k) {
    const auto r = replies_to(k);
    if (sent[k].text.rfind("$CCMUC", 0) == 0) {
      // Range report: the echo, $CATXP and $CATXF, all within 1.4 s (vector 12).
      ASSERT_EQ(r.size(), 3u);
      EXPECT_EQ(r[0].text.substr(0, r[0].text.find('*')), "$CAMUC" + report.substr(6, report.find('*') - 6));
      EXPECT_EQ(fields_of(r[1].text)[0], "CATXP");
      EXPECT_EQ(fields_of(r[2].text)[0], "CATXF");
      // "All within 1.4 s": in virtual time below.
      stats.check_latency({sent[k].t_wall_s, r[0].first_byte_s, r[0].last_byte_s, r[0].bytes}, "CAMUC");
      continue;
    }
    ASSERT_EQ(r.size(), 2u) << sent[k].text;
    // $SNPNT at once (vector 5), $SNTTA after the 2 s listening window: 2.0-2.3 s.
    EXPECT_EQ(r[0].text.substr(0, r[0].text.find('*')), "$SNPNT,26000,5,5,2000,25000,27000,0,0,1");
    stats.check_latency({sent[k].t_wall_s, r[0].first_byte_s, r[0].last_byte_s, r[0].bytes}, "SNPNT");
    stats.check_pacing({sent[k].t_wall_s, r[0].first_byte_s, r[0].last_byte_s, r[0].bytes}, "SNPNT");
    const auto f = fields_of(r[1].text);
    ASSERT_EQ(f.size(), 6u) << r[1].text;
    ASSERT_EQ(f[0], "SNTTA");
    EXPECT_GE(r[1].first_byte_s - sent[k].t_wall_s, 2.0);
    // At most 2.3 s: in virtual time below.
    EXPECT_TRUE(f[3].empty() && f[4].empty()) << "channels C and D have no transponder";
    for (int beacon = 0; beacon < 2; ++beacon) {
      ASSERT_FALSE(f[1 + static_cast<std::size_t>(beacon)].empty()) << r[1].text;
      const double measured_m = std::strtod(f[1 + static_cast<std::size_t>(beacon)].c_str(), nullptr) * 1500.0;  // DUNE's c
      // The vehicle during the acoustic exchange (a few tenths of a second after the query).
      const Envelope geometry = envelope(truth, sent[k].t_wall_s, sent[k].t_wall_s + 0.5,
                                         [&](const TruthRow& row) { return range_to(beacon, row); });
      // 4-decimal travel time: +-0.075 m; detection jitter 20 us: 0.015 m per sigma.
      EXPECT_LE(geometry.distance(measured_m), 0.075 + 5 * 0.015 + 0.02)
          << "beacon " << beacon << ": " << measured_m << " m vs geometry [" << geometry.lo << ", " << geometry.hi << "]";
      stats.value_error(geometry.distance(measured_m));
    }
    ++pings_checked;
  }
  EXPECT_EQ(pings_checked, 3);
  // The heartbeat keeps DUNE's 15 s line watchdog quiet: $CAREV at least every 10 s.
  std::vector<double> revs;
  for (const auto& l : lines)
    if (l.text.rfind("$CAREV,", 0) == 0) revs.push_back(l.first_byte_s);
  ASSERT_GE(revs.size(), 5u);
  {
    // The daemon's virtual time (serial-umodem.log): $SNTTA 2.0-2.3 s after each $CCPNT was
    // taken in, the range report's $CATXF within 1.4 s, $CAREV at least every 10 s.
    const StampedStream modem = logged_stream(run, "serial-umodem.log", true);
    const StampedStream driver = logged_stream(run, "serial-umodem.log", false);
    const auto pings = logged_line_starts(driver, "$CCPNT,");
    const auto sntta = logged_line_starts(modem, "$SNTTA,");
    ASSERT_EQ(pings.size(), 3u);
    for (double t_ping : pings) {
      const double t_reply = first_after(sntta, t_ping);
      ASSERT_GE(t_reply, 0.0) << "no $SNTTA after the $CCPNT at t_sim " << t_ping;
      EXPECT_GE(t_reply - t_ping, 2.0) << "t_sim " << t_ping;
      EXPECT_LE(t_reply - t_ping, 2.3 + kVirtualTimeSlack_s) << "t_sim " << t_ping;
    }
    const auto mucs = logged_line_starts(driver, "$CCMUC,");
    ASSERT_EQ(mucs.size(), 1u);
    const double t_txf = first_after(logged_line_starts(modem, "$CATXF,"), mucs.front());
    ASSERT_GE(t_txf, 0.0);
    EXPECT_LE(t_txf - mucs.front(), 1.4 + kVirtualTimeSlack_s);
    const auto logged_revs = logged_line_starts(modem, "$CAREV,");
    ASSERT_GE(logged_revs.size(), revs.size());
    for (std::size_t i = 1; i < logged_revs.size(); ++i)
      EXPECT_LE(logged_revs[i] - logged_revs[i - 1], 10.0 + kVirtualTimeSlack_s) << "$CAREV " << i;
  }
  stats.expect_latency(8);
  stats.expect_long_replies(8);
  expect_paced_in_log(run, "serial-umodem.log", 19200, false, 8);
  std::printf("%s (range error in m)\n", stats.summary().c_str());
  const std::string decoded = run.run_file("serial-umodem.decoded.log");
  EXPECT_NE(decoded.find("D>dev $CCCFG,SRC,1*31 config SRC=1"), std::string::npos);
  EXPECT_NE(decoded.find("dev>D $SNTTA,"), std::string::npos);
  EXPECT_NE(decoded.find(" ranges "), std::string::npos);
}

TEST(SerialDevicesEndToEnd, GpsRateCommandsThenEpochsAt1HzWithTheFixAtTheSurface) {
  BridgeRun run("gps");
  const int baud = 57600;  // the vehicle's wiring (gps-lc2m.ini)
  TimingStats stats("gps", baud, 0.0);
  const int fd = open_like_a_driver(run.tty("gps"), B57600);
  ASSERT_GE(fd, 0) << run.output();
  flush_input(fd);
  // Activation: the nine $PUBX,40 lines back to back, no checksum, no reply expected.
  const char* rates[] = {"VTG,0,0,0,1,0,0", "ZDA,0,0,0,1,0,0", "00,0,0,0,1,0,0", "GLL,0,0,0,0,0,0", "GSA,0,0,0,0,0,0",
                         "GSV,0,0,0,0,0,0", "RMC,0,0,0,0,0,0", "GGA,0,0,0,0,0,0", "GLL,0,0,0,0,0,0"};
  std::string activation;
  for (const char* r : rates) activation += fmt::format("$PUBX,40,{}\r\n", r);
  write_all(fd, activation);
  // Boot (1 s) + 3 s dry before the first fix + 10 s of epochs.
  StampedStream stream;
  stream.add(read_chunks_for(fd, 14.5));
  ::close(fd);
  const TruthLog truth = run.stop();
  ASSERT_FALSE(truth.empty());

  std::vector<std::string> problems;
  const auto lines = nmea_lines(stream, problems);
  EXPECT_TRUE(problems.empty()) << fmt::format("{}", fmt::join(problems, "\n"));
  // Epochs: $GPVTG, $GPZDA, $PUBX,00 in that order and nothing else (no reply to PUBX,40).
  std::size_t first = 0;
  while (first < lines.size() && lines[first].text.rfind("$GPVTG,", 0) != 0) ++first;
  ASSERT_LE(first, 2u) << "lines before the first epoch";
  const std::size_t epochs = (lines.size() - first) / 3;
  ASSERT_GE(epochs, 13u);
  const auto& cfg = shipped_config();
  const auto& gps = cfg.simulation.sensors.gps;
  const auto& env = cfg.simulation.environment;
  const double utc_at_t0_s = cfg.devices.params<shim::NmeaGpsParams>("serial/gps").utc_at_t0_s;
  int fixes = 0;
  double first_fix_t_sim = -1, worst_horizontal_m = 0, worst_height_m = 0;
  for (std::size_t e = 0; e < epochs; ++e) {
    const NmeaLine& vtg = lines[first + 3 * e];
    const NmeaLine& zda = lines[first + 3 * e + 1];
    const NmeaLine& pubx = lines[first + 3 * e + 2];
    ASSERT_EQ(vtg.text.rfind("$GPVTG,", 0), 0u) << vtg.text;
    ASSERT_EQ(zda.text.rfind("$GPZDA,", 0), 0u) << zda.text;
    ASSERT_EQ(pubx.text.rfind("$PUBX,00,", 0), 0u) << pubx.text;
    // One epoch per second, back to back on the wire at 57600 baud: judged below on the
    // daemon's clock (serial-gps.log); the pacing here, over all epochs.
    const ReplyTiming burst{vtg.first_byte_s, vtg.first_byte_s, pubx.last_byte_s, vtg.bytes + zda.bytes + pubx.bytes};
    stats.check_pacing(burst, fmt::format("epoch {}", e));
    // The epoch's UTC is whole seconds of the virtual clock; its sentences leave 50 ms later.
    const auto z = fields_of(zda.text);
    ASSERT_EQ(z.size(), 7u);
    EXPECT_EQ(z[2] + "/" + z[3] + "/" + z[4], "13/12/2026");
    const double utc_of_day = std::stod(z[1].substr(0, 2)) * 3600 + std::stod(z[1].substr(2, 2)) * 60 + std::stod(z[1].substr(4));
    EXPECT_DOUBLE_EQ(utc_of_day, std::round(utc_of_day));
    const double t_epoch_sim = utc_of_day - std::fmod(utc_at_t0_s, 86400.0);
    const TruthRow& at_epoch = truth.nearest_sim(t_epoch_sim + cfg.devices.params<shim::NmeaGpsParams>("serial/gps").output_latency_s);
    stats.check_latency({at_epoch.t_wall_s, vtg.first_byte_s, pubx.last_byte_s, burst.bytes}, fmt::format("epoch {}", e));
    const auto p = fields_of(pubx.text);
    ASSERT_EQ(p.size(), 21u) << pubx.text;
    const auto v = fields_of(vtg.text);
    if (p[8] == "NF") {
      EXPECT_EQ(p[18], "0") << "no fix: satellites 0 (DUNE drops the position)";
      EXPECT_EQ(v[1], "") << vtg.text;
      EXPECT_EQ(fixes, 0) << "the antenna stays dry: the fix is never lost";
      continue;
    }
    ++fixes;
    if (first_fix_t_sim < 0) first_fix_t_sim = t_epoch_sim;
    EXPECT_EQ(p[8], "G3");
    EXPECT_EQ(p[18], std::to_string(gps.satellites));
    EXPECT_EQ(v[9], "A");
    // Position: the antenna (lever arm through the attitude) on the flat earth around the origin.
    const TruthRow& r = truth.nearest_sim(t_epoch_sim);
    const double psi = r.heading_deg / kDegPerRad, theta = r.pitch_deg / kDegPerRad, phi = r.roll_deg / kDegPerRad;
    const auto& a = gps.antenna_position_m;
    const double north = r.x_m + std::cos(psi) * std::cos(theta) * a.x() - std::sin(psi) * a.y();
    const double east = r.y_m + std::sin(psi) * std::cos(theta) * a.x() + std::cos(psi) * a.y();
    const double antenna_depth = r.depth_m - std::sin(theta) * a.x() + std::cos(theta) * std::sin(phi) * a.y() +
                                 std::cos(theta) * std::cos(phi) * a.z();
    constexpr double kEarthRadius_m = 6378137.0;
    const double lat = (std::stod(p[3].substr(0, 2)) + std::stod(p[3].substr(2)) / 60.0) * (p[4] == "S" ? -1 : 1);
    const double lon = (std::stod(p[5].substr(0, 3)) + std::stod(p[5].substr(3)) / 60.0) * (p[6] == "W" ? -1 : 1);
    const double north_err = (lat - env.origin_latitude_deg) / kDegPerRad * kEarthRadius_m - north;
    const double east_err =
        (lon - env.origin_longitude_deg) / kDegPerRad * kEarthRadius_m * std::cos(env.origin_latitude_deg / kDegPerRad) - east;
    // 5 sigma of the receiver's 1.5 m noise per axis, plus its random walk.
    const double horizontal_tol_m = 5 * gps.horizontal_position_m.noise_std + 1.0;
    EXPECT_LE(std::abs(north_err), horizontal_tol_m) << pubx.text;
    EXPECT_LE(std::abs(east_err), horizontal_tol_m) << pubx.text;
    worst_horizontal_m = std::max({worst_horizontal_m, std::abs(north_err), std::abs(east_err)});
    stats.value_error(std::hypot(north_err, east_err));
    // Height above the ellipsoid: the sea surface's 52 m minus the antenna's depth (printed to 1 mm).
    const double height_err = std::stod(p[7]) - (cfg.devices.params<shim::NmeaGpsParams>("serial/gps").sea_surface_height_m - antenna_depth);
    EXPECT_LE(std::abs(height_err), 0.01) << pubx.text;
    worst_height_m = std::max(worst_height_m, std::abs(height_err));
    EXPECT_NEAR(std::stod(p[9]), std::max(0.5, std::sqrt(2.0) * gps.horizontal_position_m.noise_std), 0.051);  // hAcc
  }
  // The antenna is dry from the start: the first fix after the 3 s reacquisition time.
  EXPECT_GE(fixes, 9);
  EXPECT_GE(first_fix_t_sim, gps.reacquire_time_s - 1e-9);
  EXPECT_LE(first_fix_t_sim, gps.reacquire_time_s + 1.0 + 1e-9);
  {
    // On the daemon's clock (serial-gps.log): an epoch every second, and each epoch's three
    // sentences back to back (the last byte leaves within the burst's wire time + a step).
    const StampedStream logged = logged_stream(run, "serial-gps.log", true);
    const auto vtg_starts = logged_line_starts(logged, "$GPVTG,");
    // (Once, at load 11, this log read back 10 epochs where the driver had read 14.)
    EXPECT_GE(vtg_starts.size(), epochs) << "serial-gps.log holds fewer epochs than the driver read";
    expect_periodic(vtg_starts, 1.0, "epoch");
    const auto vtg_at = line_positions(logged, "$GPVTG,");
    for (std::size_t e = 0; e < vtg_at.size(); ++e) {
      const auto pubx_at = logged.bytes.find("$PUBX,00,", vtg_at[e]);
      const auto end = pubx_at == std::string::npos ? pubx_at : logged.bytes.find("\r\n", pubx_at);
      if (end == std::string::npos) break;  // the run stopped mid-epoch
      const double wire_s = static_cast<double>(end + 2 - vtg_at[e]) * byte_time_s(baud);
      EXPECT_LE(logged.t[end + 1] - logged.t[vtg_at[e]], wire_s + kVirtualTimeSlack_s) << "epoch " << e;
    }
  }
  stats.expect_long_replies(13);
  expect_paced_in_log(run, "serial-gps.log", baud, false, 13);
  std::printf("%s (epoch: latency vs truth wall time of the epoch + 50 ms; horizontal error in m); worst height error %.4f m, "
              "worst axis %.2f m, first fix at t_sim %.1f s\n",
              stats.summary().c_str(), worst_height_m, worst_horizontal_m, first_fix_t_sim);
  const std::string decoded = run.run_file("serial-gps.decoded.log");
  EXPECT_NE(decoded.find("D>dev $PUBX,40,VTG,0,0,0,1,0,0 rate VTG"), std::string::npos);
  EXPECT_NE(decoded.find("dev>D $PUBX,00 fix G3 lat 41.18"), std::string::npos);
}

}  // namespace
}  // namespace lauv::test
