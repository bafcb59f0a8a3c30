// The daemon's whole configuration: the simulation (vehicle, environment, sensors) and
// the wiring of the device twins on the CAN bus, from one YAML file.
#pragma once

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "lbl_modem_twin.h"
#include "motor_controller_twin.h"
#include "sensor_twins.h"
#include "servo_controller_twin.h"
#include "broom_twin.h"
#include "scrtv4_twin.h"
#include "micromodem_twin.h"
#include "nmea_gps_twin.h"
#include "keller_twin.h"
#include "microstrain_3dm_gx3_twin.h"
#include "simulation_config.h"
#include "config/runtime_dir.h"

namespace lauv::bridge {

struct CanWiring {
  std::string interface = "vcan0";
  std::string dbc_path = "can-defs/lauv.dbc";  // loaded: absolute (relative in a file: to that file's folder)
  shim::MotorControllerParams motor_controller;
  shim::ServoControllerParams servo_controller;
  shim::SensorDeviceParams ahrs;
  shim::SensorDeviceParams depth_sensor;
  shim::LblModemParams lbl_modem;
  shim::SensorDeviceParams gps;
};

// How one serial twin reaches the on-board side.
struct SerialDeviceWiring {
  bool enabled = true;
  std::string link = "pty";  // pty | serial | tcp
  std::string path;          // pty: symlink (relative paths under serial.tty_dir); serial: device
  double baud = 0;           // 0: the device's own default
  std::string tcp_address = "127.0.0.1";
  double tcp_port = 0;
  std::string tcp_clients = "refuse";  // a second client while one is connected: refuse | replace
  bool tcp_allow_remote = false;       // listen on a non-loopback address (the line has no authentication)
};

struct SerialWiring {
  // Where the pty symlinks go (the on-board config points there): the user's private folder.
  std::string tty_dir = default_runtime_dir() + "/tty";
  SerialDeviceWiring broom{true, "pty", "broom", 115200};
  SerialDeviceWiring scrtv4{true, "pty", "scrtv4", 115200};
  SerialDeviceWiring keller{true, "pty", "keller", 9600};
  SerialDeviceWiring ahrs{true, "pty", "ahrs", 115200};
  SerialDeviceWiring umodem{true, "pty", "umodem", 19200};
  SerialDeviceWiring gps{true, "pty", "gps", 57600};
  shim::BroomParams broom_params;
  shim::Scrtv4Params scrtv4_params;
  shim::MicroModemParams umodem_params;
  shim::NmeaGpsParams gps_params;
  shim::KellerParams keller_params;
  shim::Microstrain3dmGx3Params ahrs_params;
};

struct BridgeConfig {
  SimulationConfig simulation;
  std::string devices_on = "can";  // can: the twins of can-defs/lauv.dbc; serial: the real LAUV's serial devices; both
  CanWiring can;
  SerialWiring serial;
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
