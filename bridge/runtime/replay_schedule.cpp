#include "runtime/replay_schedule.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "faults/fault_limits.h"

namespace lauv::bridge {
namespace {

// The DBC's transmitters, in the order the DBC names them (BO_ lines).
std::vector<std::string> transmitters_of(const can::Database& dbc) {
  std::vector<std::string> names;
  for (const auto& m : dbc.messages())
    if (!m.transmitter.empty() && std::find(names.begin(), names.end(), m.transmitter) == names.end())
      names.push_back(m.transmitter);
  return names;
}

}  // namespace

std::vector<std::string> split_node_list(const std::vector<std::string>& texts) {
  std::vector<std::string> nodes;
  for (const auto& text : texts) {
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = text.find(',', start);
      const std::string name = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (name.empty()) throw ReplayError(fmt::format("--nodes '{}': an empty node name", text));
      if (std::find(nodes.begin(), nodes.end(), name) == nodes.end()) nodes.push_back(name);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  return nodes;
}

ReplaySchedule::ReplaySchedule(const analysis::Capture& capture, const can::Database& dbc, const ReplayRequest& request)
    : source_(capture.source), loop_(request.loop) {
  skipped_.bad_lines = capture.bad_lines;
  const std::vector<std::string> transmitters = transmitters_of(dbc);
  if (request.nodes.empty())
    throw ReplayError(fmt::format("--nodes: name one or more of the DBC's transmitters: {}", fmt::join(transmitters, ", ")));
  for (const auto& node : request.nodes) {
    if (node == "OBC")
      throw ReplayError(
          "--nodes OBC: OBC is the on-board software's own node, the one the HIL tests: run it live (lauv-onboard-demo, the "
          "vehicle's software); its recorded commands would not reach the twins either (a socket does not hear its own frames)");
    if (std::find(transmitters.begin(), transmitters.end(), node) == transmitters.end())
      throw ReplayError(fmt::format("--nodes: '{}' transmits nothing in {} (its transmitters: {})", node, dbc.source(),
                                    fmt::join(transmitters, ", ")));
    nodes_.push_back(node);
  }
  if (capture.payloads.size() != capture.frames.size())
    throw std::logic_error("ReplaySchedule: the capture was read without keep_payloads");

  // The interface: the one asked for, or the capture's only one.
  std::size_t interface_index = 0;
  if (!request.log_interface.empty()) {
    const auto it = std::find(capture.interfaces.begin(), capture.interfaces.end(), request.log_interface);
    if (it == capture.interfaces.end())
      throw ReplayError(fmt::format("--log-interface {}: {} has no frame on it (its interfaces: {})", request.log_interface,
                                    capture.source, capture.interfaces.empty() ? "none" : fmt::format("{}", fmt::join(capture.interfaces, ", "))));
    interface_index = static_cast<std::size_t>(it - capture.interfaces.begin());
  } else if (capture.interfaces.size() > 1) {
    throw ReplayError(fmt::format("{} holds frames of {} interfaces ({}): choose one with --log-interface", capture.source,
                                  capture.interfaces.size(), fmt::join(capture.interfaces, ", ")));
  }
  if (capture.interfaces.empty()) throw ReplayError(fmt::format("{}: no frames at all", capture.source));
  interface_ = capture.interfaces[interface_index];

  // Times from the interface's first frame (the log may not be in time order: its earliest).
  std::int64_t first_ns = std::numeric_limits<std::int64_t>::max(), last_ns = std::numeric_limits<std::int64_t>::min();
  std::size_t interface_frames = 0;
  for (const auto& f : capture.frames) {
    if (f.interface_index != interface_index) continue;
    first_ns = std::min(first_ns, f.time_ns);
    last_ns = std::max(last_ns, f.time_ns);
    ++interface_frames;
  }
  const std::set<std::string> named(nodes_.begin(), nodes_.end());
  for (std::size_t i = 0; i < capture.frames.size(); ++i) {
    const analysis::CaptureFrame& f = capture.frames[i];
    if (f.interface_index != interface_index) {
      ++skipped_.other_interface;
      continue;
    }
    if (f.remote) {
      ++skipped_.remote;
      continue;
    }
    const can::MessageDef* message = dbc.find_message(f.id, f.extended);
    if (message == nullptr) {
      ++skipped_.unknown_id;
      continue;
    }
    if (named.count(message->transmitter) == 0) {
      ++skipped_.other_nodes;
      ++skipped_.by_node[message->transmitter];
      continue;
    }
    can::CanFrame frame;
    frame.id = f.id;
    frame.extended = f.extended;
    frame.len = f.data_length;
    frame.data = capture.payloads[i];
    entries_.push_back({static_cast<double>(f.time_ns - first_ns) * 1e-9, frame});
  }
  if (entries_.empty()) {
    std::string others;
    for (const auto& [node, count] : skipped_.by_node) others += fmt::format("{}{} {}", others.empty() ? "" : ", ", node, count);
    throw ReplayError(fmt::format("{}: no frame of {} on {} ({} frames: {}{} of IDs the DBC does not define)", capture.source,
                                  fmt::join(nodes_, ", "), interface_, interface_frames,
                                  others.empty() ? "" : others + " of other nodes, ", skipped_.unknown_id));
  }
  std::stable_sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) { return a.t_s < b.t_s; });
  if (request.bus_bitrate_bit_s == 0) throw std::logic_error("ReplaySchedule: a bus bitrate of 0");
  const auto on_bus_s = [&](const can::CanFrame& f) { return can_frame_bits(f) / static_cast<double>(request.bus_bitrate_bit_s); };
  for (std::size_t i = 1; i < entries_.size(); ++i) {
    const double earliest_s = entries_[i - 1].t_s + on_bus_s(entries_[i - 1].frame);
    if (entries_[i].t_s < earliest_s) {
      entries_[i].t_s = earliest_s;
      ++paced_to_bus_;
    }
  }
  if (loop_) {
    if (interface_frames < 2)
      throw ReplayError(fmt::format("--loop: {} has a single frame on {}: a pass has no length", capture.source, interface_));
    const double span_s = static_cast<double>(last_ns - first_ns) * 1e-9;
    pass_length_s_ = span_s + span_s / static_cast<double>(interface_frames - 1);
    if (!(pass_length_s_ > 0.0))
      throw ReplayError(fmt::format("--loop: every frame of {} on {} has the same time: a pass has no length", capture.source, interface_));
    // The next pass's first frame after this pass's last one has left the bus.
    const double paced_span_s = entries_.back().t_s - entries_.front().t_s + on_bus_s(entries_.back().frame);
    pass_length_s_ = std::max(pass_length_s_, paced_span_s);
  } else {
    pass_length_s_ = static_cast<double>(last_ns - first_ns) * 1e-9;
  }
}

double ReplaySchedule::next_time_s() const {
  if (cursor_ >= entries_.size()) return std::numeric_limits<double>::infinity();
  return entries_[cursor_].t_s + static_cast<double>(pass_) * pass_length_s_;
}

void ReplaySchedule::pop() {
  if (cursor_ >= entries_.size()) return;
  ++taken_;
  if (++cursor_ == entries_.size() && loop_) {
    cursor_ = 0;
    ++pass_;
  }
}

}  // namespace lauv::bridge
