// The daemon's whole configuration: the simulation (vehicle, environment, sensors) and
// the wiring of the device twins on the CAN bus, from one YAML file.
#pragma once

#include <string>
#include <vector>

#include "lbl_modem_twin.h"
#include "motor_controller_twin.h"
#include "sensor_twins.h"
#include "servo_controller_twin.h"
#include "simulation_config.h"

namespace lauv::bridge {

struct CanWiring {
  std::string interface = "vcan0";
  std::string dbc_path = "can-defs/lauv.dbc";  // relative paths: from the config file's folder's parent
  shim::MotorControllerParams motor_controller;
  shim::ServoControllerParams servo_controller;
  shim::SensorDeviceParams ahrs;
  shim::SensorDeviceParams depth_sensor;
  shim::LblModemParams lbl_modem;
  shim::SensorDeviceParams gps;
};

struct BridgeConfig {
  SimulationConfig simulation;
  CanWiring can;
};

// The simulation schema plus the optional `can:` section with each twin's declared params.
BridgeConfig load_bridge_config(const std::string& file, const std::vector<ConfigOverride>& overrides = {});
ParamSchema bridge_schema(BridgeConfig& config);

}  // namespace lauv::bridge
