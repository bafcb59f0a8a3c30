#include "commands/replay_command.h"

#include <algorithm>
#include <memory>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "analysis/capture.h"
#include "commands/cli_checks.h"
#include "commands/daemon_options.h"
#include "commands/startup_signals.h"
#include "config/bridge_config.h"
#include "config/data_paths.h"
#include "control/loopback_address.h"
#include "dbc.h"
#include "devices/device_registry.h"
#include "runtime/hil_runner.h"
#include "runtime/exit_status.h"
#include "runtime/replay_schedule.h"

namespace lauv::bridge {
namespace {


struct Options {
  std::string input;
  std::vector<std::string> nodes;
  bool loop = false;
  bool skip_bad = false;
  std::string log_interface;
  std::string config;
  std::vector<std::string> overrides;
  std::string can;
  bool realtime = false;
  bool fast = false;
  DaemonArgs daemon;
  PacingArgs pacing;
  std::optional<std::uint64_t> seed;
};

// The replayed nodes' twins are off: `enabled: false` for every registry entry on those DBC
// nodes, as the user would write it with --set (so the config's own checks see it).
std::vector<std::string> twins_to_switch_off(const std::vector<std::string>& nodes) {
  std::vector<std::string> ids;
  for (const auto& e : device_registry())
    if (e.bus == DeviceBus::kCan && std::find(nodes.begin(), nodes.end(), e.dbc_node) != nodes.end()) ids.push_back(e.id);
  return ids;
}

int replay(const Options& opt) {
  stop_cleanly_on_signals_while_starting("replay");
  const std::vector<std::string> nodes = split_node_list(opt.nodes);
  std::vector<ConfigOverride> overrides = parse_overrides(opt.overrides);
  const std::vector<std::string> off = twins_to_switch_off(nodes);
  for (const auto& id : off) overrides.push_back(ConfigOverride{find_device(id)->config_path + ".enabled", "false"});
  BridgeConfig config = load_bridge_config(resolve_config_argument(opt.config), overrides);
  if (!opt.can.empty()) config.can.interface = opt.can;
  if (opt.seed) config.simulation.seed = *opt.seed;
  if (config.devices_on == DevicesOn::kSerial)
    throw ReplayError("the config's devices_on is 'serial': replay puts frames on the CAN bus (devices_on: can or both)");

  const can::Database dbc = can::Database::load_file(config.can.dbc_path);
  analysis::CaptureReadOptions read_options;
  read_options.skip_bad_lines = opt.skip_bad;
  read_options.keep_payloads = true;
  const analysis::Capture capture = analysis::read_capture_file(opt.input, read_options);
  ReplayRequest request{nodes, opt.loop, opt.log_interface};
  if (dbc.bitrate_bit_s() > 0) request.bus_bitrate_bit_s = static_cast<std::uint32_t>(dbc.bitrate_bit_s());
  auto schedule = std::make_shared<ReplaySchedule>(capture, dbc, request);
  if (schedule->paced_to_bus() > 0)
    fmt::print(stderr, "lauv-hil replay: {} of {} frames are closer in {} than the bus carries at {} bit/s: each of those "
                       "goes when the one before it has left the bus\n",
               schedule->paced_to_bus(), schedule->entries().size(), opt.input, request.bus_bitrate_bit_s);

  // A named node without a frame in the log: its twin is off and nothing stands in for it.
  for (const auto& node : nodes) {
    const bool has_frames = std::any_of(schedule->entries().begin(), schedule->entries().end(), [&](const auto& e) {
      const can::MessageDef* m = dbc.find_message(e.frame.id, e.frame.extended);
      return m != nullptr && m->transmitter == node;
    });
    if (!has_frames)
      fmt::print(stderr, "lauv-hil replay: warning: {} has no frame of {}: its twin is off and none of its frames will be on the bus\n",
                 opt.input, node);
  }
  for (const auto& example : capture.bad_line_examples) fmt::print(stderr, "lauv-hil replay: skipped {}\n", example);
  if (!opt.daemon.quiet) {
    const ReplaySkipped& s = schedule->skipped();
    fmt::print(stderr,
               "lauv-hil: replaying {} frames of {} from {} ({}, {:.3f} s{}); skipped {} of other nodes, {} of unknown IDs, {} "
               "remote, {} of other interfaces, {} malformed lines; twins off: {}\n",
               schedule->entries().size(), fmt::join(nodes, ","), opt.input, schedule->interface(), schedule->pass_length_s(),
               opt.loop ? ", looped" : "", s.other_nodes, s.unknown_id, s.remote, s.other_interface, s.bad_lines,
               off.empty() ? "none" : fmt::format("{}", fmt::join(off, ", ")));
  }

  WorldConfig world;
  world.vehicles.push_back(WorldVehicle{"", std::move(config)});
  RunOptions run;
  run.realtime = true;
  apply_daemon_options(opt.daemon, run);
  apply_pacing_options(opt.pacing, world, run);
  run.replay = std::move(schedule);
  HilRunner runner(std::move(world), run);
  return runner.run();
}

}  // namespace

void add_replay_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "replay", "Restbus replay: the recorded frames of some DBC nodes from a candump -l log (or pcap) on the bus at their "
                "recorded times, while the twins of the other nodes run live (as in run); the replayed nodes' twins are off");
  cmd->add_option("input", opt->input, "candump -l log (lauv-hil's can.log, with or without the T/R flag), pcap or pcapng")
      ->required();
  cmd->add_option("--nodes", opt->nodes,
                  "the DBC transmitters to replay, comma-separated (MCU, SCU, AHRS, DEPTH, LBL, GPS in can-defs/lauv.dbc; OBC "
                  "is refused: the on-board software runs live)")
      ->expected(1)
      ->required();
  cmd->add_flag("--loop", opt->loop,
                "start over at the end: each pass is the log's span plus its mean frame interval (E2E counters restart "
                "with each pass: a receiver counts a jump)");
  cmd->add_flag("--skip-bad", opt->skip_bad, "count and skip malformed lines (pcap: packets) instead of stopping at the first");
  cmd->add_option("--log-interface", opt->log_interface, "the log's interface to replay (default: its only one)");
  cmd->add_option("--config", opt->config,
                  "vehicle, environment and bus wiring (YAML): FILE, or NAME for config/NAME.yaml; default config/lauv.yaml");
  cmd->add_option("--set", opt->overrides, "override a config value, KEY=VALUE (repeatable)");
  cmd->add_option("--can", opt->can, "CAN interface to replay on (default: the config's can.interface, vcan0)");
  cmd->add_flag("--realtime", opt->realtime, "pace virtual time to the wall clock (the default, and the only mode)");
  cmd->add_flag("--fast", opt->fast,
                "refused: replay is for a live bus, where the recorded times are wall-clock times and the on-board "
                "software must keep pace; in fast mode no twin reads the replayed frames and nothing live can keep up");
  cmd->add_option("--seed", opt->seed, "run seed for every random stream, faults included (default: the config's)")
      ->check(whole_number_64());
  add_daemon_options(*cmd, opt->daemon, "; the twins go on after the log ends", "faults act on the live twins only");
  add_pacing_options(*cmd, opt->pacing);  // --speedup F: the log's times pass F times faster too
  cmd->callback([opt, &exit_code] {
    if (opt->fast)
      throw CLI::ValidationError("--fast", "replay runs in real time only: the recorded times are wall-clock times on a live "
                                           "bus; in fast mode no twin reads the replayed frames and no on-board software keeps pace");
    try {
      exit_code = replay(*opt);
    } catch (const ReplayError& e) {
      fmt::print(stderr, "lauv-hil replay: {}\n", e.what());
      exit_code = kExitBadArguments;
    } catch (const analysis::CaptureError& e) {
      fmt::print(stderr, "lauv-hil replay: {}\n", e.what());
      exit_code = kExitRuntimeError;
    }
  });
}

}  // namespace lauv::bridge
