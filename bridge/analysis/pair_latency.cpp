#include "analysis/pair_latency.h"

#include <algorithm>
#include <charconv>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "analysis/period_statistics.h"
#include "dbc.h"

namespace lauv::bridge::analysis {

FrameSelector parse_frame_selector(const std::string& text, const can::Database* dbc) {
  if (text.empty()) throw std::invalid_argument("empty message in --pair");
  if (dbc) {
    if (const can::MessageDef* m = dbc->find_message(text)) return {m->id, m->extended, m->name};
  }
  std::string_view hex = text;
  if (hex.size() > 2 && hex[0] == '0' && (hex[1] == 'x' || hex[1] == 'X')) hex.remove_prefix(2);
  std::uint32_t id = 0;
  const auto [end, ec] = std::from_chars(hex.data(), hex.data() + hex.size(), id, 16);
  if (hex.empty() || hex.size() > 8 || ec != std::errc() || end != hex.data() + hex.size() || id > 0x1FFFFFFFu) {
    throw std::invalid_argument(fmt::format("'{}' is neither {} nor a hex CAN ID (e.g. 012 or 0x12)", text,
                                            dbc ? "a message of " + dbc->source() : std::string("a message name (no --dbc given)")));
  }
  const bool extended = hex.size() == 8 || id > 0x7FFu;
  FrameSelector selector{id, extended, text};
  if (dbc) {
    if (const can::MessageDef* m = dbc->find_message(id, extended)) selector.label = m->name;
  }
  return selector;
}

PairSpec parse_pair_spec(const std::string& text, const can::Database* dbc) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos || text.find(':', colon + 1) != std::string::npos) {
    throw std::invalid_argument(fmt::format("--pair '{}': expected REQUEST:REPLY", text));
  }
  PairSpec spec{parse_frame_selector(text.substr(0, colon), dbc), parse_frame_selector(text.substr(colon + 1), dbc)};
  if (spec.request.id == spec.reply.id && spec.request.extended == spec.reply.extended) {
    throw std::invalid_argument(fmt::format("--pair '{}': request and reply are the same message", text));
  }
  return spec;
}

PairLatency compute_pair_latency(const Capture& capture, const std::vector<CaptureFrame>& frames, const PairSpec& spec) {
  PairLatency result;
  result.spec = spec;
  std::vector<std::optional<std::int64_t>> pending(capture.interfaces.size());
  std::vector<std::int64_t> latencies_ns;
  for (const CaptureFrame& f : frames) {
    auto& open = pending[f.interface_index];
    if (spec.request.matches(f)) {
      ++result.requests;
      if (open) ++result.unanswered;
      open = f.time_ns;
    } else if (spec.reply.matches(f)) {
      if (open) {
        latencies_ns.push_back(f.time_ns - *open);
        open.reset();
      } else {
        ++result.unsolicited_replies;
      }
    }
  }
  for (const auto& open : pending) {
    if (open) ++result.unanswered;
  }
  result.answered = latencies_ns.size();
  if (latencies_ns.empty()) return result;
  std::sort(latencies_ns.begin(), latencies_ns.end());
  double sum_s = 0.0;
  for (const std::int64_t l : latencies_ns) sum_s += static_cast<double>(l) * 1e-9;
  result.mean_s = sum_s / static_cast<double>(latencies_ns.size());
  result.p50_s = static_cast<double>(nearest_rank(latencies_ns, 0.5)) * 1e-9;
  result.p99_s = static_cast<double>(nearest_rank(latencies_ns, 0.99)) * 1e-9;
  result.max_s = static_cast<double>(latencies_ns.back()) * 1e-9;
  return result;
}

}  // namespace lauv::bridge::analysis
