// The per-bus templates that make one registry row from a twin's type, its Params type and
// what else its constructor takes from the config (the Inputs, in the constructor's order
// after the params): device_table.cpp is one such line per twin.
#pragma once

#include <any>
#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "config/bridge_config.h"
#include "config/device_schema.h"
#include "devices/device_registry.h"

namespace lauv::bridge::rows {

// Inputs: what twins take from the simulation config besides their own params.
inline const sim::AhrsParams& ahrs_model(const BridgeConfig& c) { return c.simulation.sensors.ahrs; }
inline const sim::DepthSensorParams& depth_model(const BridgeConfig& c) { return c.simulation.sensors.depth; }
inline const sim::GpsParams& gps_model(const BridgeConfig& c) { return c.simulation.sensors.gps; }
inline const sim::EnvironmentParams& environment(const BridgeConfig& c) { return c.simulation.environment; }
inline std::size_t fin_count(const BridgeConfig& c) { return c.simulation.vehicle.tail.fins.size(); }

template <class Params>
DeviceRowBuilders params_builders() {
  DeviceRowBuilders b;
  b.default_params = [] { return std::any(Params{}); };
  b.add_params = [](ParamSchema& section, std::any& params) {
    SchemaVisitor visitor(section);
    std::any_cast<Params&>(params).visit(visitor);
  };
  return b;
}

template <class Twin, class Params, auto... Inputs>
std::unique_ptr<shim::CanDeviceTwin> build_can(const can::Database& dbc, const std::any& params, const BridgeConfig& c,
                                               std::uint64_t seed, shim::EventSink* events) {
  return std::make_unique<Twin>(dbc, std::any_cast<const Params&>(params), Inputs(c)..., seed, events);
}

template <class Twin, class Params, auto... Inputs>
std::unique_ptr<shim::SerialTwin> build_serial(const std::any& params, const BridgeConfig& c, std::uint64_t seed,
                                               shim::EventSink* events) {
  const Params& p = std::any_cast<const Params&>(params);
  if constexpr (std::is_constructible_v<Twin, const Params&, shim::EventSink*>) {
    return std::make_unique<Twin>(p, events);  // a twin that draws no random numbers takes no seed
  } else {
    return std::make_unique<Twin>(p, Inputs(c)..., seed, events);
  }
}

// A CAN twin: `key` is its id's half and its seed stream, `section` its key under can.devices
// (the long name users have, also what the twin calls itself), `node` its DBC node. Users may
// name it by any of the three.
template <class Twin, class Params, auto... Inputs>
DeviceEntry can_row(std::string key, std::string section, std::string node, std::string description) {
  DeviceEntry e;
  e.id = "can/" + key;
  e.bus = DeviceBus::kCan;
  e.short_names = {key};
  if (section != key) e.short_names.push_back(section);
  e.short_names.push_back(node);
  e.key = key;
  e.config_key = section;
  e.config_path = "can.devices." + section;
  e.description = std::move(description);
  e.twin_name = section;
  e.seed_stream = std::move(key);
  e.dbc_node = std::move(node);
  e.build = params_builders<Params>();
  e.build.params_enabled = [](const std::any& params) { return std::any_cast<const Params&>(params).common.enabled; };
  e.build.can = &build_can<Twin, Params, Inputs...>;
  return e;
}

// A serial twin: `key` is its id's half, its section under serial.devices and its logs' name;
// `baud` its own line speed (what `baud: 0` means). Users may name it by the key or `also`.
template <class Twin, class Params, auto... Inputs>
DeviceEntry serial_row(std::string key, std::string description, std::string twin_name, std::string seed_stream, int baud,
                       std::vector<std::string> also = {}) {
  DeviceEntry e;
  e.id = "serial/" + key;
  e.bus = DeviceBus::kSerial;
  e.short_names = {key};
  e.short_names.insert(e.short_names.end(), also.begin(), also.end());
  e.key = key;
  e.config_key = key;
  e.config_path = "serial.devices." + key;
  e.description = std::move(description);
  e.twin_name = std::move(twin_name);
  e.seed_stream = std::move(seed_stream);
  e.default_baud = baud;
  e.config_baud = baud;
  e.build = params_builders<Params>();
  e.build.serial = &build_serial<Twin, Params, Inputs...>;
  return e;
}

// The same row with another default for the config's `baud` than the device's own.
inline DeviceEntry with_config_baud(DeviceEntry e, int baud) {
  e.config_baud = baud;
  return e;
}

// The same row for a device that pings address by its `address` (no two vehicles may share one).
template <class Params>
DeviceEntry with_acoustic_address(DeviceEntry e) {
  e.build.acoustic_address = [](const std::any& params) { return std::lround(std::any_cast<const Params&>(params).address); };
  return e;
}

}  // namespace lauv::bridge::rows
