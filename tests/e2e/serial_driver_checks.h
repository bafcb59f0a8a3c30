// What the serial end-to-end tests judge a device's replies by, as the on-board driver sees
// them: latency (the spec's device latency + the bytes' time on the wire + a scheduling
// tolerance for a shared host), byte pacing, values against the run's truth.csv, and periods
// and pacing on the daemon's own clock (serial-<device>.log's t_sim).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "config/bridge_config.h"
#include "pty_driver.h"
#include "run_logs.h"
#include "bridge_run.h"
#include "truth_log.h"

namespace lauv::test {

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

const bridge::BridgeConfig& shipped_config();

// What a reply did on the wire.
struct ReplyTiming {
  double request_s = 0;      // wall time the request was written
  double first_byte_s = 0;   // receive stamps
  double last_byte_s = 0;
  std::size_t bytes = 0;
};
ReplyTiming timing_of(double request_s, const std::vector<TimedBytes>& chunks);

// Collects per-device timing numbers, asserts each reply, and prints a summary.
class TimingStats {
 public:
  TimingStats(std::string device, int baud, double device_latency_s);
  // The whole reply is in within the device's latency + its time on the wire (+ tolerance):
  // recorded here, judged over all replies by expect_latency().
  void check_latency(const ReplyTiming& t, const std::string& what);
  // The median reply is within its limit: a twin that answered a step or more too late every
  // time fails; a loaded host delaying some replies (this process's reads included) does not.
  void expect_latency(std::size_t at_least) const;
  // A long reply's bytes arrive no faster than the baud rate: first to last byte at least
  // 0.8 x bytes x 10 / baud (- 1 ms for this process's stamps). On a shared host a descheduled reader (or a late bridge wake)
  // sometimes takes a reply in one gulp: printed in summary(), not judged (see expect_long_replies()).
  void check_pacing(const ReplyTiming& t, const std::string& what);
  // Only counts the long replies: their pacing is judged on the bridge's log
  // (expect_paced_in_log). As this process saw them is printed, not judged: a descheduled
  // reader on a loaded host takes whole frames in one read (39 % of the Keller's at load 6,
  // nearly all SCRTv4 STATE frames at load 11), however well the bridge paced them.
  void expect_long_replies(std::size_t at_least) const;
  void value_error(double e);
  std::string summary() const;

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

// Byte i of a received string, unsigned; big- and little-endian 16-bit words at byte i.
inline std::uint8_t u8(const std::string& s, std::size_t i) { return static_cast<std::uint8_t>(s[i]); }
std::int16_t be16(const std::string& p, std::size_t i);
int le16(const std::string& p, std::size_t i);

// A periodic stream judged in the daemon's virtual time (its log's t_sim, where a frame's
// bytes left: a loaded host makes some late, never early), over all of it: the frames fill
// the period's grid from the first to the last, at most one per slot (one extra for a late
// frame at an edge) and at most 5 % of the slots empty (a twin whose stream was stalled
// resumes on its grid rather than bursting the missed frames out), and the mean period over
// the whole span is the nominal one within 1 %.
void expect_periodic(const std::vector<double>& starts_sim_s, double period_s, const std::string& what);

// The bridge paces what it writes, judged on its own clock (serial-<device>.log, whose virtual
// time of a device block is when its first byte was due): no block starts before the line has
// carried the previous one (start >= previous start + its bytes x the byte time), and for a
// request/reply device no reply starts before its request arrived. Load only makes the writes
// later, never the line faster. A bridge that wrote a long reply at once fails.
void expect_paced_in_log(const BridgeRun& run, const std::string& log, int baud, bool replies_follow_requests,
                         std::size_t at_least_blocks);

// Where each line of a text stream that starts with `prefix` begins (NMEA devices).
std::vector<std::size_t> line_positions(const StampedStream& s, const std::string& prefix);
// Their stamps (t_sim for a logged stream).
std::vector<double> logged_line_starts(const StampedStream& s, const std::string& prefix);
// The first of `times` after t (or -1).
double first_after(const std::vector<double>& times, double t);

}  // namespace lauv::test
