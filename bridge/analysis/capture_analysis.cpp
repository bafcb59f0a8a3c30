#include "analysis/capture_analysis.h"

#include <algorithm>
#include <tuple>
#include <unordered_map>

#include "dbc.h"

namespace lauv::bridge::analysis {
namespace {

std::uint64_t message_key(const CaptureFrame& f) {
  return static_cast<std::uint64_t>(f.interface_index) << 32 | static_cast<std::uint64_t>(f.extended) << 31 | f.id;
}

}  // namespace

CaptureReport analyze_capture(Capture capture, const can::Database* dbc, const AnalysisOptions& options) {
  CaptureReport report;
  report.source = capture.source;
  report.format = capture.format;
  report.lines = capture.lines;
  report.other_packets = capture.other_packets;
  report.frames = capture.frames.size();
  report.bad_lines = capture.bad_lines;
  report.bad_line_examples = capture.bad_line_examples;
  report.bitrate_bit_s = options.bitrate_bit_s;
  if (dbc) report.dbc_source = dbc->source();

  // Loggers may write lines slightly out of time order (the bridge flushes its sent frames in
  // batches): every statistic works on time order. stable_sort keeps log order on equal times.
  std::vector<CaptureFrame>& frames = capture.frames;
  const auto by_time = [](const CaptureFrame& a, const CaptureFrame& b) { return a.time_ns < b.time_ns; };
  if (!std::is_sorted(frames.begin(), frames.end(), by_time)) std::stable_sort(frames.begin(), frames.end(), by_time);
  if (!frames.empty()) {
    report.first_s = static_cast<double>(frames.front().time_ns) * 1e-9;
    report.last_s = static_cast<double>(frames.back().time_ns) * 1e-9;
    report.duration_s = static_cast<double>(frames.back().time_ns - frames.front().time_ns) * 1e-9;
  }

  std::unordered_map<std::uint64_t, std::size_t> index_of;
  for (const CaptureFrame& f : frames) {
    const auto [it, inserted] = index_of.try_emplace(message_key(f), report.messages.size());
    if (inserted) {
      MessageReport m;
      m.interface = capture.interfaces[f.interface_index];
      m.id = f.id;
      m.extended = f.extended;
      report.messages.push_back(std::move(m));
    }
    report.messages[it->second].times_ns.push_back(f.time_ns);
  }
  for (MessageReport& m : report.messages) {
    std::optional<std::int64_t> nominal_ns;
    if (dbc) {
      if (const can::MessageDef* def = dbc->find_message(m.id, m.extended)) {
        m.name = def->name;
        if (def->cycle_time_ms && *def->cycle_time_ms > 0) nominal_ns = static_cast<std::int64_t>(*def->cycle_time_ms) * 1'000'000;
      }
    }
    m.periods = compute_period_statistics(m.times_ns, nominal_ns);
  }
  std::sort(report.messages.begin(), report.messages.end(), [](const MessageReport& a, const MessageReport& b) {
    return std::tie(a.interface, a.extended, a.id) < std::tie(b.interface, b.extended, b.id);
  });

  report.bus_loads = compute_bus_load(capture, frames, options.bitrate_bit_s);
  for (const PairSpec& spec : options.pairs) report.pairs.push_back(compute_pair_latency(capture, frames, spec));
  return report;
}

}  // namespace lauv::bridge::analysis
