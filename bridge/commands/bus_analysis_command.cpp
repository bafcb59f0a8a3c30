#include "commands/bus_analysis_command.h"

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/can_response_time.h"
#include "commands/cli_checks.h"
#include "config/data_paths.h"
#include "dbc.h"
#include "runtime/exit_status.h"

namespace lauv::bridge {

namespace {

struct BusAnalysisOptions {
  std::string dbc;  // empty: the shipped can-defs/lauv.dbc
  std::optional<std::uint32_t> bitrate_bit_s;
  double jitter_ms = 0.4;  // the twins' timers: +-0.2 ms
  bool json = false;
};

int analyse(const BusAnalysisOptions& opt) {
  const std::string path = opt.dbc.empty() ? require_data_file("can-defs/lauv.dbc") : opt.dbc;
  std::optional<can::Database> loaded;
  try {
    loaded = can::Database::load_file(path);
  } catch (const std::exception& e) {
    fmt::print(stderr, "lauv-hil bus-analysis: --dbc: {}\n", e.what());
    return kExitBadArguments;
  }
  const can::Database& dbc = *loaded;
  for (const auto& warning : dbc.warnings()) fmt::print(stderr, "lauv-hil bus-analysis: warning: {}\n", warning);
  const double bitrate = opt.bitrate_bit_s ? *opt.bitrate_bit_s : (dbc.bitrate_bit_s() > 0 ? dbc.bitrate_bit_s() : 500000.0);
  std::vector<analysis::CanPeriodicMessage> periodic;
  for (const auto& m : dbc.messages())
    if (m.cycle_time_ms && *m.cycle_time_ms > 0)
      periodic.push_back({m.name, m.id, m.extended, static_cast<int>(m.length), *m.cycle_time_ms / 1000.0, opt.jitter_ms / 1000.0});
  if (periodic.empty()) {
    fmt::print(stderr, "lauv-hil bus-analysis: {} has no periodic message (BA_ \"GenMsgCycleTime\")\n", path);
    return kExitBadArguments;
  }
  const analysis::CanBusAnalysis a = analysis::analyse_can_bus(periodic, bitrate);
  bool all_met = true;
  for (const auto& m : a.messages) all_met = all_met && m.schedulable;
  if (opt.json) {
    nlohmann::ordered_json j{{"dbc", path}, {"bitrate_bit_s", bitrate}, {"jitter_s", opt.jitter_ms / 1000.0},
                             {"utilisation", a.utilisation}, {"schedulable", all_met}, {"messages", nlohmann::ordered_json::array()}};
    const auto finite_or_null = [](double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(); };
    for (const auto& m : a.messages)
      j["messages"].push_back({{"name", m.name},
                               {"id", m.id},
                               {"frame_time_s", m.frame_time_s},
                               {"blocking_s", m.blocking_s},
                               {"busy_period_s", finite_or_null(m.busy_period_s)},
                               {"instances", m.instances},
                               {"response_s", finite_or_null(m.response_s)},
                               {"schedulable", m.schedulable}});
    fmt::print("{}\n", j.dump(2));
  } else {
    fmt::print("# {} at {:g} bit/s, release jitter {:g} ms: worst-case response times (Davis et al. 2007)\n", path, bitrate,
               opt.jitter_ms);
    fmt::print("{:<22} {:>6} {:>8} {:>8} {:>9} {:>3} {:>9}  {}\n", "message", "id", "C ms", "B ms", "busy ms", "Q", "R ms", "");
    const auto ms = [](double s) { return std::isfinite(s) ? fmt::format("{:.3f}", s * 1e3) : std::string("unbounded"); };
    for (const auto& m : a.messages)
      fmt::print("{:<22} {:>6} {:>8.3f} {:>8.3f} {:>9} {:>3} {:>9}  {}\n", m.name, fmt::format("0x{:03X}", m.id),
                 m.frame_time_s * 1e3, m.blocking_s * 1e3, ms(m.busy_period_s), m.instances, ms(m.response_s),
                 m.schedulable ? "" : std::isfinite(m.response_s) ? "misses its period" : "the bus is full at this priority");
    fmt::print("utilisation {:.1f} %{}\n", a.utilisation * 100.0, all_met ? "" : "; not every message meets its period");
  }
  return all_met ? kExitOk : kExitRuntimeError;
}

}  // namespace

void add_bus_analysis_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<BusAnalysisOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bus-analysis", "Worst-case response time of each periodic CAN message by schedulability analysis (Davis, Burns, "
                      "Bril and Lukkien 2007: blocking, interference with jitter, every instance in the busy period)");
  cmd->add_option("--dbc", opt->dbc, "the DBC (GenMsgCycleTime, lengths, IDs; default the shipped can-defs/lauv.dbc)");
  cmd->add_option("--bitrate", opt->bitrate_bit_s, "bus bit rate [bit/s] (default: the DBC's BS_, else 500000)")
      ->check(CLI::Range(1u, 10'000'000u));
  cmd->add_option("--jitter-ms", opt->jitter_ms, "release jitter of every message [ms]")
      ->capture_default_str()
      ->check(finite_in(0.0, 1000.0, "ms"));
  cmd->add_flag("--json", opt->json, "one JSON document on stdout instead of the table");
  cmd->footer("Exit status: 0 every message meets its period, 1 one does not, 2 bad arguments (a DBC that cannot be read).");
  cmd->callback([opt, &exit_code] {
    try {
      exit_code = analyse(*opt);
    } catch (const std::exception& e) {
      fmt::print(stderr, "lauv-hil bus-analysis: {}\n", e.what());
      exit_code = kExitRuntimeError;
    }
  });
}

}  // namespace lauv::bridge
