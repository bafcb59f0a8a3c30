// `lauv-hil jitter RUN`'s view of the bus model: from a run's timing.json (counters.
// can_bus_timing, a run with can.bus_timing classic) each ID's measured queueing delay and
// response time (release to the end of the frame, failed attempts included) beside its
// worst-case bound by the schedulability analysis of the DBC (can_response_time.h), and each
// node's error state. Measured above the bound would mean the model or the analysis is wrong.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "dbc.h"

namespace lauv::bridge::analysis {

struct BusResponseOptions {
  const can::Database* dbc = nullptr;  // names and bounds (none: IDs only)
  std::string dbc_name;
  double jitter_s = 0.0004;  // the twins' timers: +-0.2 ms, as `bus-analysis` assumes
};

// None when the document has no classic bus timing.
std::optional<std::string> bus_response_table(const nlohmann::ordered_json& counters, const BusResponseOptions& options);
std::optional<nlohmann::ordered_json> bus_response_json(const nlohmann::ordered_json& counters, const BusResponseOptions& options);

}  // namespace lauv::bridge::analysis
