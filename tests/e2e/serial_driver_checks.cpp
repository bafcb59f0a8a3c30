#include "serial_driver_checks.h"

#include <cmath>

#include <fmt/format.h>
#include <gtest/gtest.h>

namespace lauv::test {

const bridge::BridgeConfig& shipped_config() {
  static const bridge::BridgeConfig c = bridge::load_bridge_config(source_path("config/lauv.yaml"));
  return c;
}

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

TimingStats::TimingStats(std::string device, int baud, double device_latency_s)
    : device_(std::move(device)), byte_time_s_(byte_time_s(baud)), device_latency_s_(device_latency_s) {}

void TimingStats::check_latency(const ReplyTiming& t, const std::string& what) {
  const double latency_s = t.last_byte_s - t.request_s;
  const double limit_s = device_latency_s_ + kBridgeStep_s + static_cast<double>(t.bytes) * byte_time_s_ + kSchedulingTolerance_s;
  latencies_s_.push_back(latency_s);
  excess_s_.push_back(latency_s - limit_s);
  if (latency_s > limit_s) late_.push_back(fmt::format("{}: {:.1f} ms (limit {:.1f} ms)", what, latency_s * 1e3, limit_s * 1e3));
}

void TimingStats::expect_latency(std::size_t at_least) const {
  ASSERT_GE(excess_s_.size(), std::max<std::size_t>(at_least, 1)) << device_ << ": too few replies to judge the latency";
  std::vector<double> sorted = excess_s_;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_LE(sorted[sorted.size() / 2], 0.0) << device_ << ": the median reply is late; late replies:\n"
                                            << fmt::format("{}", fmt::join(late_, "\n"));
}

void TimingStats::check_pacing(const ReplyTiming& t, const std::string& what) {
  const double wire_s = static_cast<double>(t.bytes) * byte_time_s_;
  if (wire_s < kMinPacedSpan_s) return;
  const double span_s = t.last_byte_s - t.first_byte_s;
  pacing_ratio_.push_back(span_s / wire_s);
  if (span_s < 0.8 * wire_s - kReaderSlack_s)
    too_fast_.push_back(fmt::format("{}: {} bytes in {:.2f} ms (line: {:.2f} ms)", what, t.bytes, span_s * 1e3, wire_s * 1e3));
}

void TimingStats::expect_long_replies(std::size_t at_least) const {
  EXPECT_GE(pacing_ratio_.size(), at_least) << device_ << ": too few long replies";
}

void TimingStats::value_error(double e) { value_errors_.push_back(std::abs(e)); }

std::string TimingStats::summary() const {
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

std::int16_t be16(const std::string& p, std::size_t i) {
  return static_cast<std::int16_t>((static_cast<std::uint8_t>(p[i]) << 8) | static_cast<std::uint8_t>(p[i + 1]));
}
int le16(const std::string& p, std::size_t i) {
  return static_cast<std::uint8_t>(p[i]) | (static_cast<std::uint8_t>(p[i + 1]) << 8);
}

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

void expect_paced_in_log(const BridgeRun& run, const std::string& log, int baud, bool replies_follow_requests,
                         std::size_t at_least_blocks) {
  const double bt = byte_time_s(baud);
  double line_idle_at = -1, t_request = -1;
  std::size_t blocks = 0;
  std::vector<std::string> too_early;
  for (const auto& b : load_serial_log(run.run_path(log))) {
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

std::vector<std::size_t> line_positions(const StampedStream& s, const std::string& prefix) {
  std::vector<std::size_t> out;
  for (std::size_t at = s.bytes.find(prefix); at != std::string::npos; at = s.bytes.find(prefix, at + 1))
    if (at == 0 || s.bytes[at - 1] == '\n') out.push_back(at);
  return out;
}
std::vector<double> logged_line_starts(const StampedStream& s, const std::string& prefix) {
  std::vector<double> out;
  for (std::size_t at : line_positions(s, prefix)) out.push_back(s.t[at]);
  return out;
}
double first_after(const std::vector<double>& times, double t) {
  for (double x : times)
    if (x > t) return x;
  return -1.0;
}

}  // namespace lauv::test
