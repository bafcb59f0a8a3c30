#include "commands/jitter_command.h"

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "analysis/capture.h"
#include "analysis/capture_analysis.h"
#include "analysis/capture_report_output.h"
#include "analysis/pair_latency.h"
#include "analysis/period_plots.h"
#include "analysis/bus_response_view.h"
#include "analysis/timing_file.h"
#include "config/data_paths.h"
#include "dbc.h"
#include "runtime/exit_status.h"

namespace lauv::bridge {
namespace {

constexpr std::uint32_t kDefaultBitrateBitS = 500000;

// Exit statuses as documented for every command: 1 runtime error (unreadable or malformed
// input, gnuplot), 2 bad arguments.
struct ArgumentError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Options {
  std::string input;
  std::string dbc;
  std::string png_dir;
  bool json = false;
  std::optional<std::uint32_t> bitrate_bit_s;
  std::vector<std::string> pairs;
  bool skip_bad = false;
};

// A run folder means its timing.json (or, from older runs, summary.json); a .json file or a
// file starting with '{' is a timing file; anything else a candump log.
std::optional<std::string> timing_file_of(const std::string& input) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(input, ec)) {
    for (const char* name : {"timing.json", "summary.json"}) {
      if (fs::exists(fs::path(input) / name, ec)) return (fs::path(input) / name).string();
    }
    throw std::runtime_error(fmt::format("{}: a folder without timing.json or summary.json (give a capture file or a run folder)", input));
  }
  if (!fs::exists(input, ec)) throw std::runtime_error(fmt::format("{}: no such file", input));
  if (fs::path(input).extension() == ".json") return input;
  std::ifstream in(input, std::ios::binary);
  char c = 0;
  while (in.get(c) && (c == ' ' || c == '\n' || c == '\r' || c == '\t')) {
  }
  if (in && c == '{') return input;
  return std::nullopt;
}

void report_timing(const std::string& path, const Options& opt) {
  if (!opt.png_dir.empty() || opt.bitrate_bit_s || !opt.pairs.empty() || opt.skip_bad) {
    throw ArgumentError("--png, --bitrate, --pair and --skip-bad apply to CAN captures, not to timing files");
  }
  const analysis::TimingReport report = analysis::read_timing_file(path);
  // A run with the bus model: its response times beside the DBC's bounds (--dbc, or the
  // shipped one, as `bus-analysis` takes).
  std::optional<can::Database> dbc;
  analysis::BusResponseOptions bus;
  if (report.counters.contains("can_bus_timing")) {
    bus.dbc_name = opt.dbc.empty() ? require_data_file("can-defs/lauv.dbc") : opt.dbc;
    try {
      dbc = can::Database::load_file(bus.dbc_name);
    } catch (const std::exception& e) {
      throw ArgumentError(fmt::format("--dbc: {}", e.what()));
    }
    bus.dbc = &*dbc;
  }
  if (opt.json) {
    nlohmann::ordered_json j = analysis::timing_report_json(report);
    if (const auto view = analysis::bus_response_json(report.counters, bus)) j["bus_response"] = *view;
    fmt::print("{}\n", j.dump(2));
  } else {
    fmt::print("{}", analysis::timing_report_table(report));
    if (const auto view = analysis::bus_response_table(report.counters, bus)) fmt::print("{}", *view);
  }
}

void report_capture(const Options& opt) {
  std::optional<can::Database> dbc;
  if (!opt.dbc.empty()) {
    try {
      dbc = can::Database::load_file(opt.dbc);
    } catch (const std::exception& e) {
      throw ArgumentError(fmt::format("--dbc: {}", e.what()));
    }
    for (const auto& warning : dbc->warnings()) fmt::print(stderr, "lauv-hil jitter: warning: {}\n", warning);
  }
  analysis::AnalysisOptions analysis_options;
  if (opt.bitrate_bit_s) {
    analysis_options.bitrate_bit_s = *opt.bitrate_bit_s;
  } else {
    analysis_options.bitrate_bit_s = dbc && dbc->bitrate_bit_s() > 0 ? dbc->bitrate_bit_s() : kDefaultBitrateBitS;
  }
  for (const auto& text : opt.pairs) {
    try {
      analysis_options.pairs.push_back(analysis::parse_pair_spec(text, dbc ? &*dbc : nullptr));
    } catch (const std::invalid_argument& e) {
      throw ArgumentError(e.what());
    }
  }
  analysis::CaptureReadOptions read_options;
  read_options.skip_bad_lines = opt.skip_bad;
  analysis::Capture capture = analysis::read_capture_file(opt.input, read_options);
  const analysis::CaptureReport report = analysis::analyze_capture(std::move(capture), dbc ? &*dbc : nullptr, analysis_options);

  std::vector<std::string> plots;
  if (!opt.png_dir.empty()) plots = analysis::write_period_plots(report, opt.png_dir);
  if (opt.json) {
    auto j = analysis::capture_report_json(report);
    if (!opt.png_dir.empty()) j["plots"] = plots;
    fmt::print("{}\n", j.dump(2));
  } else {
    fmt::print("{}", analysis::capture_report_table(report));
    if (!opt.png_dir.empty()) fmt::print("\nwrote {} plots to {}\n", plots.size(), opt.png_dir);
  }
}

}  // namespace

void add_jitter_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "jitter", "Timing jitter of a CAN capture, candump -l or pcap/pcapng (periods, gaps, bursts, bus load, "
                "request->reply latency), or of the bridge's own RUN/timing.json");
  cmd->add_option("input", opt->input,
                  "candump -l log, pcap or pcapng capture of SocketCAN frames (told by its magic), or a run's timing.json / "
                  "summary.json, or a run folder")
      ->required();
  cmd->add_option("--dbc", opt->dbc,
                  "DBC for message names and nominal cycle times (GenMsgCycleTime); with a run's timing: the response-time "
                  "bounds (default the shipped can-defs/lauv.dbc)");
  cmd->add_option("--png", opt->png_dir, "write per-message period histogram and period-over-time PNGs here (gnuplot)");
  cmd->add_flag("--json", opt->json, "one JSON document on stdout instead of the table");
  cmd->add_option("--bitrate", opt->bitrate_bit_s,
                  "bus bitrate for the load estimate [bit/s] (default: the DBC's BS_ or BA_ \"Baudrate\", else 500000)")
      ->check(CLI::Range(1u, 10'000'000u));
  cmd->add_option("--pair", opt->pairs, "REQUEST:REPLY message names (with --dbc) or hex IDs: request->reply latency (repeatable)");
  cmd->add_flag("--skip-bad", opt->skip_bad, "count and skip malformed lines (pcap: packets) instead of stopping at the first");
  cmd->callback([opt, &exit_code] {
    try {
      if (const auto timing = timing_file_of(opt->input)) {
        report_timing(*timing, *opt);
      } else {
        report_capture(*opt);
      }
      exit_code = kExitOk;
    } catch (const ArgumentError& e) {
      fmt::print(stderr, "lauv-hil jitter: {}\n", e.what());
      exit_code = kExitBadArguments;
    } catch (const std::exception& e) {
      fmt::print(stderr, "lauv-hil jitter: {}\n", e.what());
      exit_code = kExitRuntimeError;
    }
  });
}

}  // namespace lauv::bridge
