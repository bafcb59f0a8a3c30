#include "devices/device_registry.h"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "broom_twin.h"
#include "config/bridge_config.h"
#include "config/device_schema.h"
#include "keller_twin.h"
#include "lbl_modem_twin.h"
#include "micromodem_twin.h"
#include "microstrain_3dm_gx3_twin.h"
#include "motor_controller_twin.h"
#include "nmea_gps_twin.h"
#include "random.h"
#include "scrtv4_twin.h"
#include "sensor_twins.h"
#include "servo_controller_twin.h"

namespace lauv::bridge {

const char* to_string(DeviceBus bus) { return bus == DeviceBus::kCan ? "can" : "serial"; }

namespace {

using CanTwinPtr = std::unique_ptr<shim::CanDeviceTwin>;
using SerialTwinPtr = std::unique_ptr<shim::SerialTwin>;

// One CAN entry: `section` is its key under can.devices (the long names users have).
DeviceEntry can_entry(std::string key, std::string section, std::string description, std::string twin_name,
                      std::string seed_stream, std::string node, std::vector<std::string> short_names) {
  DeviceEntry e{.id = "can/" + key,
                .bus = DeviceBus::kCan,
                .key = key,
                .config_key = section,
                .config_path = "can.devices." + section,
                .description = std::move(description),
                .twin_name = std::move(twin_name),
                .seed_stream = std::move(seed_stream),
                .dbc_node = std::move(node),
                .default_baud = 0,
                .short_names = std::move(short_names)};
  return e;
}

DeviceEntry serial_entry(std::string key, std::string description, std::string twin_name, std::string seed_stream, int baud,
                         std::vector<std::string> short_names) {
  DeviceEntry e{.id = "serial/" + key,
                .bus = DeviceBus::kSerial,
                .key = key,
                .config_key = key,
                .config_path = "serial.devices." + key,
                .description = std::move(description),
                .twin_name = std::move(twin_name),
                .seed_stream = std::move(seed_stream),
                .dbc_node = "",
                .default_baud = baud,
                .short_names = std::move(short_names)};
  return e;
}

std::vector<DeviceEntry> build_registry() {
  std::vector<DeviceEntry> r;
  // CAN twins (can-defs/lauv.dbc). The config sections keep their long names; the ids are the
  // short ones the seed streams always had.
  {
    DeviceEntry e = can_entry("mcu", "motor_controller", "thruster motor controller (MCU)", "motor_controller", "mcu", "MCU",
                              {"mcu", "motor_controller", "MCU"});
    e.add_schema = [](ParamSchema& d, const DeviceEntry& self, BridgeConfig& c) {
      can_device_section(d, self.config_key, self.description, c.can.motor_controller);
    };
    e.enabled = [](const BridgeConfig& c) { return c.can.motor_controller.common.enabled; };
    e.make_can = [](const can::Database& dbc, const BridgeConfig& c, std::uint64_t seed, shim::EventSink* ev) -> CanTwinPtr {
      return std::make_unique<shim::MotorControllerTwin>(dbc, c.can.motor_controller, seed, ev);
    };
    r.push_back(std::move(e));
  }
  {
    DeviceEntry e = can_entry("scu", "servo_controller", "fin servo controller (SCU)", "servo_controller", "scu", "SCU",
                              {"scu", "servo_controller", "SCU"});
    e.add_schema = [](ParamSchema& d, const DeviceEntry& self, BridgeConfig& c) {
      can_device_section(d, self.config_key, self.description, c.can.servo_controller);
    };
    e.enabled = [](const BridgeConfig& c) { return c.can.servo_controller.common.enabled; };
    e.make_can = [](const can::Database& dbc, const BridgeConfig& c, std::uint64_t seed, shim::EventSink* ev) -> CanTwinPtr {
      return std::make_unique<shim::ServoControllerTwin>(dbc, c.can.servo_controller, c.simulation.vehicle.tail.fins.size(), seed,
                                                         ev);
    };
    r.push_back(std::move(e));
  }
  {
    DeviceEntry e = can_entry("ahrs", "ahrs", "attitude and heading reference system", "ahrs", "ahrs", "AHRS", {"ahrs", "AHRS"});
    e.add_schema = [](ParamSchema& d, const DeviceEntry& self, BridgeConfig& c) {
      can_device_section(d, self.config_key, self.description, c.can.ahrs);
    };
    e.enabled = [](const BridgeConfig& c) { return c.can.ahrs.common.enabled; };
    e.make_can = [](const can::Database& dbc, const BridgeConfig& c, std::uint64_t seed, shim::EventSink* ev) -> CanTwinPtr {
      return std::make_unique<shim::AhrsTwin>(dbc, c.can.ahrs, c.simulation.sensors.ahrs, c.simulation.environment, seed, ev);
    };
    r.push_back(std::move(e));
  }
  {
    DeviceEntry e = can_entry("depth", "depth_sensor", "pressure sensor", "depth_sensor", "depth", "DEPTH",
                              {"depth", "depth_sensor", "DEPTH"});
    e.add_schema = [](ParamSchema& d, const DeviceEntry& self, BridgeConfig& c) {
      can_device_section(d, self.config_key, self.description, c.can.depth_sensor);
    };
    e.enabled = [](const BridgeConfig& c) { return c.can.depth_sensor.common.enabled; };
    e.make_can = [](const can::Database& dbc, const BridgeConfig& c, std::uint64_t seed, shim::EventSink* ev) -> CanTwinPtr {
      return std::make_unique<shim::DepthSensorTwin>(dbc, c.can.depth_sensor, c.simulation.sensors.depth,
                                                     c.simulation.environment, seed, ev);
    };
    r.push_back(std::move(e));
  }
  {
    DeviceEntry e = can_entry("lbl", "lbl_modem", "LBL acoustic modem", "lbl_modem", "lbl", "LBL", {"lbl", "lbl_modem", "LBL"});
    e.add_schema = [](ParamSchema& d, const DeviceEntry& self, BridgeConfig& c) {
      can_device_section(d, self.config_key, self.description, c.can.lbl_modem);
    };
    e.enabled = [](const BridgeConfig& c) { return c.can.lbl_modem.common.enabled; };
    e.make_can = [](const can::Database& dbc, const BridgeConfig& c, std::uint64_t seed, shim::EventSink* ev) -> CanTwinPtr {
      return std::make_unique<shim::LblModemTwin>(dbc, c.can.lbl_modem, seed, ev);
    };
    r.push_back(std::move(e));
  }
  {
    DeviceEntry e = can_entry("gps", "gps", "GPS receiver", "gps", "gps", "GPS", {"gps", "GPS"});
    e.add_schema = [](ParamSchema& d, const DeviceEntry& self, BridgeConfig& c) {
      can_device_section(d, self.config_key, self.description, c.can.gps);
    };
    e.enabled = [](const BridgeConfig& c) { return c.can.gps.common.enabled; };
    e.make_can = [](const can::Database& dbc, const BridgeConfig& c, std::uint64_t seed, shim::EventSink* ev) -> CanTwinPtr {
      return std::make_unique<shim::GpsTwin>(dbc, c.can.gps, c.simulation.sensors.gps, c.simulation.environment, seed, ev);
    };
    r.push_back(std::move(e));
  }
  // Serial twins (the real LAUV's devices), in the order their ports are opened.
  {
    DeviceEntry e = serial_entry("broom", "BROOM motor controller", "broom", "", 115200, {"broom"});
    e.add_schema = [](ParamSchema& d, const DeviceEntry& self, BridgeConfig& c) {
      serial_device_section(d, self.config_key, self.description, c.serial.broom, c.serial.broom_params);
    };
    e.serial_wiring = [](const BridgeConfig& c) -> const SerialDeviceWiring& { return c.serial.broom; };
    e.enabled = [](const BridgeConfig& c) { return c.serial.broom.enabled; };
    e.make_serial = [](const BridgeConfig& c, std::uint64_t, shim::EventSink* ev) -> SerialTwinPtr {
      return std::make_unique<shim::BroomTwin>(c.serial.broom_params, ev);
    };
    r.push_back(std::move(e));
  }
  {
    DeviceEntry e = serial_entry("scrtv4", "SCRTv4 servo controller", "scrtv4", "scrtv4", 115200, {"scrtv4"});
    e.add_schema = [](ParamSchema& d, const DeviceEntry& self, BridgeConfig& c) {
      serial_device_section(d, self.config_key, self.description, c.serial.scrtv4, c.serial.scrtv4_params);
    };
    e.serial_wiring = [](const BridgeConfig& c) -> const SerialDeviceWiring& { return c.serial.scrtv4; };
    e.enabled = [](const BridgeConfig& c) { return c.serial.scrtv4.enabled; };
    e.make_serial = [](const BridgeConfig& c, std::uint64_t seed, shim::EventSink* ev) -> SerialTwinPtr {
      return std::make_unique<shim::Scrtv4Twin>(c.serial.scrtv4_params, seed, ev);
    };
    r.push_back(std::move(e));
  }
  {
    DeviceEntry e = serial_entry("keller", "Keller depth sensor", "keller", "keller", 9600, {"keller"});
    e.add_schema = [](ParamSchema& d, const DeviceEntry& self, BridgeConfig& c) {
      serial_device_section(d, self.config_key, self.description, c.serial.keller, c.serial.keller_params);
    };
    e.serial_wiring = [](const BridgeConfig& c) -> const SerialDeviceWiring& { return c.serial.keller; };
    e.enabled = [](const BridgeConfig& c) { return c.serial.keller.enabled; };
    e.make_serial = [](const BridgeConfig& c, std::uint64_t seed, shim::EventSink* ev) -> SerialTwinPtr {
      return std::make_unique<shim::KellerTwin>(c.serial.keller_params, c.simulation.sensors.depth, c.simulation.environment,
                                                seed, ev);
    };
    r.push_back(std::move(e));
  }
  {
    DeviceEntry e = serial_entry("ahrs", "MicroStrain 3DM-GX3 AHRS", "ahrs", "gx3", 115200, {"ahrs", "gx3"});
    e.add_schema = [](ParamSchema& d, const DeviceEntry& self, BridgeConfig& c) {
      serial_device_section(d, self.config_key, self.description, c.serial.ahrs, c.serial.ahrs_params);
    };
    e.serial_wiring = [](const BridgeConfig& c) -> const SerialDeviceWiring& { return c.serial.ahrs; };
    e.enabled = [](const BridgeConfig& c) { return c.serial.ahrs.enabled; };
    e.make_serial = [](const BridgeConfig& c, std::uint64_t seed, shim::EventSink* ev) -> SerialTwinPtr {
      return std::make_unique<shim::Microstrain3dmGx3Twin>(c.serial.ahrs_params, c.simulation.sensors.ahrs,
                                                           c.simulation.environment, seed, ev);
    };
    r.push_back(std::move(e));
  }
  {
    DeviceEntry e = serial_entry("umodem", "WHOI Micro-Modem (LBL)", "micromodem", "umodem", 19200, {"umodem", "micromodem"});
    e.add_schema = [](ParamSchema& d, const DeviceEntry& self, BridgeConfig& c) {
      serial_device_section(d, self.config_key, self.description, c.serial.umodem, c.serial.umodem_params);
    };
    e.serial_wiring = [](const BridgeConfig& c) -> const SerialDeviceWiring& { return c.serial.umodem; };
    e.enabled = [](const BridgeConfig& c) { return c.serial.umodem.enabled; };
    e.make_serial = [](const BridgeConfig& c, std::uint64_t seed, shim::EventSink* ev) -> SerialTwinPtr {
      return std::make_unique<shim::MicroModemTwin>(c.serial.umodem_params, seed, ev);
    };
    r.push_back(std::move(e));
  }
  {
    // 19200 as the spec's twin (nmea-gps.md); the config's default link runs at 57600 (gps-lc2m.ini).
    DeviceEntry e = serial_entry("gps", "u-blox NMEA GPS", "gps", "gps-serial", 19200, {"gps"});
    e.add_schema = [](ParamSchema& d, const DeviceEntry& self, BridgeConfig& c) {
      serial_device_section(d, self.config_key, self.description, c.serial.gps, c.serial.gps_params);
    };
    e.serial_wiring = [](const BridgeConfig& c) -> const SerialDeviceWiring& { return c.serial.gps; };
    e.enabled = [](const BridgeConfig& c) { return c.serial.gps.enabled; };
    e.make_serial = [](const BridgeConfig& c, std::uint64_t seed, shim::EventSink* ev) -> SerialTwinPtr {
      return std::make_unique<shim::NmeaGpsTwin>(c.serial.gps_params, c.simulation.sensors.gps, c.simulation.environment, seed,
                                                 ev);
    };
    r.push_back(std::move(e));
  }
  return r;
}

std::string joined(const std::vector<std::string>& items) {
  std::string text;
  for (const auto& i : items) text += (text.empty() ? "" : ", ") + i;
  return text.empty() ? "none" : text;
}

std::string resolve_among(std::string_view name, const std::vector<std::string>& wired, bool serial_only, const char* what) {
  std::vector<std::string> matches;
  for (const auto& id : wired) {
    const DeviceEntry* e = find_device(id);
    if (e == nullptr || (serial_only && e->bus != DeviceBus::kSerial)) continue;
    if (id == name) return id;  // the full id is never ambiguous
    if (e->answers_to(name)) matches.push_back(id);
  }
  if (matches.size() == 1) return matches.front();
  std::vector<std::string> candidates;
  for (const auto& id : wired)
    if (const DeviceEntry* e = find_device(id); e != nullptr && (!serial_only || e->bus == DeviceBus::kSerial))
      candidates.push_back(id);
  if (matches.empty()) {
    // A registered device this run does not wire is worth naming as such.
    std::vector<std::string> unwired;
    for (const auto& e : device_registry())
      if ((!serial_only || e.bus == DeviceBus::kSerial) && e.answers_to(name)) unwired.push_back(e.id);
    throw std::invalid_argument(fmt::format("this run has no {} '{}'{} (it has: {})", what, name,
                                            unwired.empty() ? "" : fmt::format(": {} is not wired in this run", joined(unwired)),
                                            joined(candidates)));
  }
  throw std::invalid_argument(
      fmt::format("{} '{}' is ambiguous: it names {} in this run; give the id", what, name, joined(matches)));
}

}  // namespace

std::uint64_t DeviceEntry::seed_for(std::uint64_t run_seed) const {
  return seed_stream.empty() ? 0 : sim::derive_seed(run_seed, seed_stream);
}

bool DeviceEntry::answers_to(std::string_view name) const {
  return name == id || std::find(short_names.begin(), short_names.end(), name) != short_names.end();
}

const std::vector<DeviceEntry>& device_registry() {
  static const std::vector<DeviceEntry> registry = build_registry();
  return registry;
}

const DeviceEntry* find_device(std::string_view id) {
  for (const auto& e : device_registry())
    if (e.id == id) return &e;
  return nullptr;
}

const DeviceEntry* device_of_twin(DeviceBus bus, std::string_view twin_name) {
  for (const auto& e : device_registry())
    if (e.bus == bus && e.twin_name == twin_name) return &e;
  return nullptr;
}

namespace {
const std::string& id_of_twin(DeviceBus bus, const std::string& twin_name) {
  const DeviceEntry* e = device_of_twin(bus, twin_name);
  if (e == nullptr) throw std::logic_error(fmt::format("{} twin '{}' is not in the device registry", to_string(bus), twin_name));
  return e->id;
}
}  // namespace

const std::string& can_device_id(const shim::CanDeviceTwin& twin) { return id_of_twin(DeviceBus::kCan, twin.name()); }
const std::string& serial_device_id(const shim::SerialTwin& twin) { return id_of_twin(DeviceBus::kSerial, twin.name()); }

std::vector<const DeviceEntry*> wired_devices(const BridgeConfig& config) {
  const bool can = config.devices_on == "can" || config.devices_on == "both";
  const bool serial = config.devices_on == "serial" || config.devices_on == "both";
  std::vector<const DeviceEntry*> wired;
  for (const auto& e : device_registry())
    if ((e.bus == DeviceBus::kCan ? can : serial) && e.enabled(config)) wired.push_back(&e);
  return wired;
}

std::string resolve_device_name(std::string_view name, const std::vector<std::string>& wired) {
  return resolve_among(name, wired, false, "device");
}

std::string resolve_serial_device_name(std::string_view name, const std::vector<std::string>& wired) {
  return resolve_among(name, wired, true, "serial link");
}

}  // namespace lauv::bridge
