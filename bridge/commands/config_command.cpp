#include "config_command.h"

#include <memory>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "config/bridge_config.h"
#include "config/world_config.h"
#include "runtime/exit_status.h"

namespace lauv::bridge {

void add_config_command(CLI::App& app, int& exit_code) {
  struct Options {
    std::string check;
    bool describe = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("config", "Check a config file, or describe every key with its unit and range");
  cmd->add_option("--check", opt->check, "validate this file (a vehicle config or a world file) and report the first error with its line");
  cmd->add_flag("--describe", opt->describe, "print every key, unit, range and meaning");
  cmd->callback([opt, &exit_code] {
    if (opt->check.empty() && !opt->describe) throw CLI::ValidationError("config", "give --check FILE or --describe");
    if (opt->describe) {
      BridgeConfig scratch;
      fmt::print("{}", bridge_schema(scratch).describe());
    }
    // A world file (its `vehicles:` list) is checked as a world: every vehicle and what they share.
    if (!opt->check.empty() && is_world_file(opt->check)) {
      const WorldConfig world = load_world_config(opt->check);
      fmt::print("{}: ok (a world of {} vehicles)\n", opt->check, world.vehicles.size());
      for (const auto& v : world.vehicles)
        fmt::print("  {}: {}, devices on {}{}\n", v.name, v.config.simulation.vehicle.name, to_string(v.config.devices_on),
                   v.config.devices_on == DevicesOn::kSerial ? " (ptys in " + v.config.serial.tty_dir + ")" : " (" + v.config.can.interface + ")");
    } else if (!opt->check.empty()) {
      const BridgeConfig bridge = load_bridge_config(opt->check);
      const SimulationConfig& c = bridge.simulation;
      fmt::print("{}: ok ({}, {} fins, step {} s)\n", opt->check, c.vehicle.name, c.vehicle.tail.fins.size(), c.step_s);
      // The chain of extends as read, each file once.
      if (bridge.files.size() > 1) fmt::print("extends: {}\n", fmt::join(bridge.files, " -> "));
    }
    exit_code = kExitOk;
  });
}

}  // namespace lauv::bridge
