// lauv-rt-probe: the measuring side of tools/rt-report (see there). Two jobs:
//   serial-poll   a 50 Hz 3DM-GX3 poller at random phases on the AHRS pty
//   can-commands  OBC_ThrusterCmd at a fixed rate, random phases, after the MCU is Operational
// Each writes one JSON document (--json FILE, else stdout). Exit status: 0 ok, 1 the device
// or link never answered / failed, 2 bad arguments or config.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "can_commander.h"
#include "config/bridge_config.h"
#include "config/config_error.h"
#include "microstrain_3dm_gx3_twin.h"
#include "serial_poller.h"

namespace {

int write_json(const nlohmann::ordered_json& j, const std::string& path) {
  if (path.empty()) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  out.close();
  if (!out) {
    std::fprintf(stderr, "lauv-rt-probe: error: cannot write %s\n", path.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lauv-rt-probe: precise driver-side timing for tools/rt-report"};
  app.require_subcommand(1);
  std::string json_path, config_path = "config/lauv.yaml";
  std::vector<std::string> sets;
  std::uint64_t seed = std::random_device{}();

  lauv::rt_probe::SerialPollSettings poll;
  auto* serial = app.add_subcommand("serial-poll", "poll the 3DM-GX3 twin with CC at random phases");
  serial->add_option("--tty", poll.tty, "the AHRS pty (serial.tty_dir/ahrs)")->required();
  serial->add_option("--config", config_path, "the daemon's config: device latency, baud, step")->check(CLI::ExistingFile);
  serial->add_option("--set", sets, "the daemon's --set overrides (KEY=VALUE), to read the same values");
  serial->add_option("--rate", poll.rate_hz, "polls per second asked")->check(CLI::Range(1.0, 200.0));
  serial->add_option("--duration", poll.duration_s, "seconds of polling")->check(CLI::Range(0.5, 86400.0));
  serial->add_option("--boot-timeout", poll.boot_timeout_s, "seconds to wait for the first whole reply")
      ->check(CLI::Range(0.1, 600.0));
  serial->add_option("--seed", seed, "random phases' seed");
  serial->add_option("--json", json_path, "write the report here (default: stdout)");

  lauv::rt_probe::CanCommandSettings cmd;
  auto* can = app.add_subcommand("can-commands", "send OBC_ThrusterCmd at random phases once the MCU is Operational");
  can->add_option("--interface", cmd.interface, "SocketCAN interface");
  can->add_option("--dbc", cmd.dbc_path, "the bus's DBC (can-defs/lauv.dbc)")->required()->check(CLI::ExistingFile);
  can->add_option("--rate", cmd.rate_hz, "commands per second")->check(CLI::Range(1.0, 1000.0));
  can->add_option("--phase-spread", cmd.phase_spread_s, "random phase range within each period [s]")
      ->check(CLI::Range(0.0, 1.0));
  can->add_option("--duration", cmd.duration_s, "seconds of commands")->check(CLI::Range(0.5, 86400.0));
  can->add_option("--rpm", cmd.rpm, "the set-point")->check(CLI::Range(-2000.0, 2000.0));
  can->add_option("--boot-timeout", cmd.boot_timeout_s, "seconds to wait for MCU Operational")->check(CLI::Range(0.1, 600.0));
  can->add_option("--seed", seed, "random phases' seed");
  can->add_option("--json", json_path, "write the report here (default: stdout)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (serial->parsed()) {
      std::vector<lauv::bridge::ConfigOverride> overrides;
      for (const auto& s : sets) overrides.push_back(lauv::bridge::parse_override(s));
      const auto config = lauv::bridge::load_bridge_config(config_path, overrides);
      poll.device_latency_s = config.devices.params<lauv::shim::Microstrain3dmGx3Params>("serial/ahrs").reply_latency_s;
      poll.baud = config.devices.link("serial/ahrs").baud > 0 ? config.devices.link("serial/ahrs").baud : 115200;
      poll.phase_spread_s = config.simulation.step_s;
      poll.seed = seed;
      return write_json(lauv::rt_probe::run_serial_poller(poll), json_path);
    }
    cmd.seed = seed;
    return write_json(lauv::rt_probe::run_can_commander(cmd), json_path);
  } catch (const lauv::bridge::ConfigError& e) {
    std::fprintf(stderr, "lauv-rt-probe: error: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "lauv-rt-probe: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lauv-rt-probe: error: %s\n", e.what());
    return 1;
  }
}
