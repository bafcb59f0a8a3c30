// The bus model on the CAN runtime's interface (can.bus_timing): which timing the run uses and
// why, each DBC node's transmit queue, and what the model measured (per ID: queueing delay,
// from release to SOF, and response time, from release to the end of the frame; the bus load
// per 100 ms window). See bus/can_bus_model.h for what is and is not modelled.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

#include "bus/can_bus_model.h"
#include "config/device_wiring.h"
#include "dbc.h"
#include "timing/latency_histogram.h"
#include "transport/can_interface_info.h"

namespace lauv::bridge {

struct BusTimingChoice {
  bool classic = false;
  std::string why;  // "vcan0 is a virtual interface", "can.bus_timing: ideal", ...
};
// auto: classic on a virtual interface (vcan, vxcan; by its name when ip says nothing), ideal
// on a real controller, whose hardware arbitrates and times the bus itself.
BusTimingChoice choose_bus_timing(CanBusTiming configured, const std::optional<CanInterfaceInfo>& info,
                                  const std::string& interface);

class CanBusTimingModel {
 public:
  // fifo_nodes: DBC nodes whose queue is first in, first out (the config checked them against
  // the DBC; std::invalid_argument for one it does not have).
  CanBusTimingModel(const can::Database& dbc, double bit_rate_bps, const std::vector<std::string>& fifo_nodes);
  static constexpr std::size_t kNodeQueueFrames = 32;
  CanBusModel& bus() { return bus_; }
  const CanBusModel& bus() const { return bus_; }
  // The node whose controller sends the frame: its DBC transmitter; frames no node of ours
  // sends (a fault's injected ID, the OBC's ID replayed) from a node "faults" of their own.
  int node_of(const can::CanFrame& frame) const;
  // Replayed frames (`lauv-hil replay`) from one first-in-first-out node: a recording keeps
  // its order on the model's bus, as it was on the bus it was recorded from.
  int replay_node() const { return replay_node_; }
  void record(const CanTransmission& t);
  nlohmann::ordered_json json(const BusTimingChoice& choice, double elapsed_s) const;

 private:
  struct PerId {
    std::uint64_t frames = 0;
    double queueing_sum_s = 0.0;
    double queueing_max_s = 0.0;
    double queueing_max_at_s = 0.0;  // the release (virtual time) of the frame that waited longest
    double response_max_s = 0.0;
    std::uint64_t errors = 0;  // failed attempts (bus_error)
    LatencyHistogram response;  // release to the end of the frame, every frame
  };
  CanBusModel bus_;
  std::unordered_map<std::uint32_t, int> node_by_id_;
  int faults_node_ = -1;
  int replay_node_ = -1;
  std::map<std::uint32_t, PerId> per_id_;
  long long window_ = -1;  // the 100 ms window being summed
  std::uint64_t window_bits_ = 0;
  std::uint64_t max_window_bits_ = 0;
};

}  // namespace lauv::bridge
