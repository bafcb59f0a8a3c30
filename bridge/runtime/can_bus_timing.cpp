#include "runtime/can_bus_timing.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace lauv::bridge {

BusTimingChoice choose_bus_timing(CanBusTiming configured, const std::optional<CanInterfaceInfo>& info,
                                  const std::string& interface) {
  if (configured == CanBusTiming::kClassic) return {true, "can.bus_timing: classic"};
  if (configured == CanBusTiming::kIdeal) return {false, "can.bus_timing: ideal"};
  if (info && !info->kind.empty()) {
    const bool virtual_bus = info->kind == "vcan" || info->kind == "vxcan";
    return {virtual_bus, virtual_bus ? fmt::format("{} is a virtual interface ({})", interface, info->kind)
                                     : fmt::format("{} is a {} controller: its hardware times the bus", interface, info->kind)};
  }
  const bool by_name = interface.rfind("vcan", 0) == 0 || interface.rfind("vxcan", 0) == 0;
  return {by_name, by_name ? fmt::format("{} is named as a virtual interface", interface)
                           : fmt::format("{}: ip says nothing of it, taken as a real controller", interface)};
}

CanBusTimingModel::CanBusTimingModel(const can::Database& dbc, double bit_rate_bps, const std::vector<std::string>& fifo_nodes)
    : bus_(bit_rate_bps) {
  std::map<std::string, CanQueuePolicy> policy;
  for (const auto& m : dbc.messages()) policy.emplace(m.transmitter, CanQueuePolicy::kPriority);
  for (const auto& name : fifo_nodes) {
    auto it = policy.find(name);
    if (it == policy.end()) throw std::invalid_argument(fmt::format("can.fifo_nodes: no node '{}' transmits in the DBC", name));
    it->second = CanQueuePolicy::kFifo;
  }
  std::map<std::string, int> node;
  // An emulated controller holds kNodeQueueFrames (its mailboxes and its firmware's queue): a
  // node bus-off for long refuses frames, counted. The faults' and the replay's are unbounded.
  for (const auto& [name, p] : policy) node[name] = bus_.add_node(name, p, kNodeQueueFrames);
  for (const auto& m : dbc.messages())
    if (!m.extended) node_by_id_[m.id] = node.at(m.transmitter);
  faults_node_ = bus_.add_node("faults", CanQueuePolicy::kPriority, CanBusModel::kUnbounded, false);
  replay_node_ = bus_.add_node("replay", CanQueuePolicy::kFifo, CanBusModel::kUnbounded, false);
}

int CanBusTimingModel::node_of(const can::CanFrame& frame) const {
  if (frame.extended) return faults_node_;
  const auto it = node_by_id_.find(frame.id);
  return it != node_by_id_.end() ? it->second : faults_node_;
}

void CanBusTimingModel::record(const CanTransmission& t) {
  PerId& p = per_id_[t.frame.id];
  const auto window = static_cast<long long>(std::floor(t.t_start_s / 0.1));
  if (window != window_) {
    window_ = window;
    window_bits_ = 0;
  }
  window_bits_ += static_cast<std::uint64_t>(t.bits);
  max_window_bits_ = std::max(max_window_bits_, window_bits_);
  if (t.error) {  // a failed attempt: its bus time counts, its timing is the retransmission's
    ++p.errors;
    return;
  }
  ++p.frames;
  const double queueing_s = t.t_start_s - t.t_release_s;
  p.queueing_sum_s += queueing_s;
  if (queueing_s > p.queueing_max_s) {
    p.queueing_max_s = queueing_s;
    p.queueing_max_at_s = t.t_release_s;
  }
  const double response_s = t.t_start_s + t.bits / bus_.bit_rate_bps() - t.t_release_s;
  p.response_max_s = std::max(p.response_max_s, response_s);
  p.response.record(response_s);
}

nlohmann::ordered_json CanBusTimingModel::json(const BusTimingChoice& choice, double elapsed_s) const {
  const CanBusCounters& c = bus_.counters();
  nlohmann::ordered_json j{{"mode", "classic"},
                           {"why", choice.why},
                           {"bit_rate_bps", bus_.bit_rate_bps()},
                           {"frames", c.frames},
                           {"outside_frames", c.outside_frames},
                           {"bits", c.bits},
                           {"load", elapsed_s > 0.0 ? static_cast<double>(c.bits) / (bus_.bit_rate_bps() * elapsed_s) : 0.0},
                           {"max_load_100ms", static_cast<double>(max_window_bits_) / (bus_.bit_rate_bps() * 0.1)},
                           {"waiting", bus_.waiting()},
                           {"requeued_behind_outside", c.requeued_behind_outside},
                           {"outside_overlaps", c.outside_overlaps},
                           {"error_frames", c.error_frames}};
  // Each node's controller: its fault-confinement state and counters (bus/can_bus_model.h).
  nlohmann::ordered_json nodes = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < bus_.node_count(); ++i) {
    const CanNodeStatus s = bus_.node_status(static_cast<int>(i));
    nodes.push_back({{"node", bus_.node_name(static_cast<int>(i))},
                     {"controller", static_cast<int>(i) != faults_node_ && static_cast<int>(i) != replay_node_},
                     {"state", to_string(s.state)},
                     {"tec", s.tec},
                     {"rec", s.rec},
                     {"tx_errors", s.tx_errors},
                     {"bus_off_count", s.bus_off_count},
                     {"queue_full_drops", s.queue_full_drops},
                     {"queued", s.queued}});
  }
  j["nodes"] = std::move(nodes);
  nlohmann::ordered_json ids = nlohmann::ordered_json::object();
  for (const auto& [id, p] : per_id_)
    ids[fmt::format("0x{:03X}", id)] = {{"frames", p.frames},
                                        {"queueing_mean_s", p.frames ? p.queueing_sum_s / static_cast<double>(p.frames) : 0.0},
                                        {"queueing_max_s", p.queueing_max_s},
                                        {"queueing_max_at_s", p.queueing_max_at_s},
                                        {"response_p50_s", p.response.quantile_s(0.5)},
                                        {"response_p99_s", p.response.quantile_s(0.99)},
                                        {"response_max_s", p.response_max_s},
                                        {"errors", p.errors}};
  j["ids"] = std::move(ids);
  return j;
}

}  // namespace lauv::bridge
