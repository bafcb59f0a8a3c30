#include "run_command.h"

#include <sched.h>

#include <memory>

#include <fmt/format.h>

#include "commands/cli_checks.h"
#include "commands/daemon_options.h"
#include "commands/startup_signals.h"
#include "config/data_paths.h"
#include "devices/device_registry.h"
#include "config/bridge_config.h"
#include "config/world_config.h"
#include "control/loopback_address.h"
#include "runtime/hil_runner.h"

namespace lauv::bridge {

void add_run_command(CLI::App& app, int& exit_code) {
  struct Options {
    std::string config;  // empty: the shipped config/lauv.yaml (data_paths.h)
    std::string world;   // a world file: several vehicles (config/worlds/)
    std::vector<std::string> overrides;
    std::string can;
    bool realtime = false;
    bool fast = false;
    DaemonArgs daemon;
    PacingArgs pacing;
    std::optional<std::uint64_t> seed;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("run", "Be the LAUV's hardware: physics + device twins on SocketCAN and serial lines");
  cmd->add_option("--config", opt->config,
                  "vehicle, environment and bus wiring (YAML): " "FILE, or NAME for config/NAME.yaml; default config/lauv.yaml, searched in the checkout, $LAUV_HIL_DATA, PREFIX/share/lauv-hil");
  auto* world = cmd->add_option("--world", opt->world,
                                 "several vehicles in one world (YAML, see config/worlds/): each with its own buses, "
                                 "run folder <run>/<name>/; FILE, or NAME for config/worlds/NAME.yaml");
  world->excludes(cmd->get_option("--config"));
  cmd->add_option("--set", opt->overrides, "override a config value, KEY=VALUE (repeatable; in a world: every vehicle's)");
  auto* can_option = cmd->add_option("--can", opt->can, "CAN interface (default: the config's can.interface, vcan0)");
  can_option->excludes(world);
  auto* rt = cmd->add_flag("--realtime", opt->realtime, "pace virtual time to the wall clock (the default)");
  auto* fast = cmd->add_flag("--fast", opt->fast, "no pacing: as fast as the CPU goes (tests, Monte Carlo)");
  rt->excludes(fast);
  cmd->add_option("--seed", opt->seed, "run seed for every random stream, faults included (default: the config's)")
      ->check(whole_number_64());
  add_daemon_options(*cmd, opt->daemon, "", "see config/scenarios/");
  add_pacing_options(*cmd, opt->pacing)->excludes(fast);
  cmd->callback([opt, &exit_code] {
    stop_cleanly_on_signals_while_starting("run");
    const std::vector<ConfigOverride> overrides = parse_overrides(opt->overrides);
    WorldConfig world_config;
    if (!opt->world.empty()) {
      world_config = load_world_config(resolve_world_argument(opt->world), overrides);
      // --seed: every vehicle's stream from the one seed and its name.
      if (opt->seed)
        for (auto& v : world_config.vehicles) v.config.simulation.seed = sim::derive_seed(*opt->seed, "vehicle/" + v.name);
    } else {
      BridgeConfig config = load_bridge_config(resolve_config_argument(opt->config), overrides);
      if (!opt->can.empty()) config.can.interface = opt->can;
      if (opt->seed) config.simulation.seed = *opt->seed;
      world_config.vehicles.push_back(WorldVehicle{"", std::move(config)});
    }
    RunOptions run;
    run.realtime = !opt->fast;
    apply_daemon_options(opt->daemon, run);
    apply_pacing_options(opt->pacing, world_config, run);
    HilRunner runner(std::move(world_config), run);
    exit_code = runner.run();
  });
}

}  // namespace lauv::bridge
