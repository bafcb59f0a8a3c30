// The daemon's whole configuration, from one YAML file: the simulation (vehicle, environment,
// sensors), the buses, and each device twin's section (its line and its declared params).
#pragma once

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "config/device_settings.h"
#include "config/device_wiring.h"
#include "config/runtime_dir.h"
#include "simulation_config.h"

namespace lauv::bridge {

struct CanWiring {
  std::string interface = "vcan0";
  std::string dbc_path = "can-defs/lauv.dbc";  // loaded: absolute (relative in a file: to that file's folder)
  CanBusTiming bus_timing = CanBusTiming::kAuto;
  double bit_rate_bps = 0.0;  // the bus model's; 0: the DBC's BS_ (500000 without one)
  std::string fifo_nodes;     // DBC nodes whose controller sends first in, first out ("MCU,SCU"); others by priority
};

// can.fifo_nodes as node names: split at commas, blanks around them dropped, empty ones skipped.
std::vector<std::string> fifo_node_names(const CanWiring& can);

struct SerialWiring {
  // Where the pty symlinks go (the on-board config points there): the user's private folder.
  std::string tty_dir = default_runtime_dir() + "/tty";
};

struct BridgeConfig {
  SimulationConfig simulation;
  DevicesOn devices_on = DevicesOn::kCan;  // can: the twins of can-defs/lauv.dbc; serial: the real LAUV's serial devices
  CanWiring can;
  SerialWiring serial;
  DeviceSettingsTable devices;  // each registered device's section (can.devices.*, serial.devices.*)
  std::vector<std::string> files;  // the file given, then each base it extends, each read once
};

// The simulation schema plus the optional `can:` section with each twin's declared params.
BridgeConfig load_bridge_config(const std::string& file, const std::vector<ConfigOverride>& overrides = {});
// The same from a node read from `file` (a vehicle's entry in a world file, changed in place):
// `extends` and a relative can.dbc are from that file's folder, errors name it with the node's lines.
BridgeConfig load_bridge_config_node(YAML::Node node, const std::string& file,
                                     const std::vector<ConfigOverride>& overrides = {});
ParamSchema bridge_schema(BridgeConfig& config);

}  // namespace lauv::bridge
