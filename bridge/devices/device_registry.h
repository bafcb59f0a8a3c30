// Every device twin lauv-hil can put on a wire, in one table: its id (`bus/key`), where its
// parameters are in the config, how it is built, its seed stream, its DBC node or default
// baud, and the short names users give it. The config schema and defaults, the runner's
// wiring, the fault targets, `ctl devices`, the seeds and the serial log names all read this
// table, so adding a twin is its own files and one row here (device_registry.cpp).
#pragma once

#include <any>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "devices/device_id.h"

namespace lauv::can {
class Database;
}
namespace lauv::shim {
class CanDeviceTwin;
class SerialTwin;
class EventSink;
}  // namespace lauv::shim

namespace lauv::bridge {

struct BridgeConfig;
struct DeviceSettings;
struct SerialDeviceWiring;
class ParamSchema;

enum class DeviceBus { kCan, kSerial };
const char* to_string(DeviceBus bus);  // "can", "serial"

// What a row does with its twin's Params type, made once per twin by a per-bus template
// (device_registry.cpp): `params` is the row's DeviceSettings::params, holding that type.
struct DeviceRowBuilders {
  std::any (*default_params)() = nullptr;
  void (*add_params)(ParamSchema& section, std::any& params) = nullptr;
  bool (*params_enabled)(const std::any& params) = nullptr;  // CAN: the twin's own `enabled`
  std::unique_ptr<shim::CanDeviceTwin> (*can)(const can::Database& dbc, const std::any& params, const BridgeConfig& config,
                                              std::uint64_t seed, shim::EventSink* events) = nullptr;
  std::unique_ptr<shim::SerialTwin> (*serial)(const std::any& params, const BridgeConfig& config, std::uint64_t seed,
                                              shim::EventSink* events) = nullptr;
  // A device other vehicles address acoustically (a modem): its address (nullptr: none).
  long (*acoustic_address)(const std::any& params) = nullptr;
};

struct DeviceEntry {
  DeviceId device{0};  // its row: what the wiring resolves the id text to
  std::string id;      // "can/ahrs", "serial/umodem": unique, what logs and replies name
  DeviceBus bus = DeviceBus::kCan;
  std::string key;          // the id's second half (serial: also the log files' name, serial-<key>.log)
  std::string config_key;   // its section's key: "motor_controller" (under can.devices), "umodem"
  std::string config_path;  // "can.devices.motor_controller", "serial.devices.umodem" (the keys users have)
  std::string description;
  std::string twin_name;    // what the twin calls itself in events.jsonl and summary.json
  std::string seed_stream;  // sim::derive_seed(run seed, this); empty: the twin draws no random numbers
  std::string dbc_node;     // CAN: its node in the DBC (BO_), e.g. "MCU"; serial: empty
  int default_baud = 0;     // serial: the device's own line speed (what `baud: 0` means); CAN: 0
  int config_baud = 0;      // serial: the config's default `baud` (the device's own but for the GPS)
  // Short names accepted wherever a user names a device (fault targets, ctl): never another
  // entry's id. Two entries may share one only across buses (`ahrs`: can/ahrs and serial/ahrs);
  // it then names whichever of them is wired, and is refused when both are.
  std::vector<std::string> short_names;
  DeviceRowBuilders build;

  // Its defaults: the twin's default Params, and a serial device's line (a pty named after its
  // key, at config_baud).
  DeviceSettings default_settings() const;
  // Its config section (under can.devices / serial.devices), bound to `config`.
  void add_schema(ParamSchema& devices_section, BridgeConfig& config) const;
  bool enabled(const BridgeConfig& config) const;
  // Serial devices: the link section (serial.devices.<key>).
  const SerialDeviceWiring& serial_wiring(const BridgeConfig& config) const;
  // The twin, built from its section, with the seed derived from seed_stream.
  std::unique_ptr<shim::CanDeviceTwin> make_can(const can::Database& dbc, const BridgeConfig& config, std::uint64_t seed,
                                                shim::EventSink* events) const;
  std::unique_ptr<shim::SerialTwin> make_serial(const BridgeConfig& config, std::uint64_t seed, shim::EventSink* events) const;

  // The twin's seed for a run seed (today's stream names: same seed, same run).
  std::uint64_t seed_for(std::uint64_t run_seed) const;
  bool answers_to(std::string_view name) const;  // the id or one of the short names
};

// All entries: the CAN twins, then the serial twins, each in wiring order.
const std::vector<DeviceEntry>& device_registry();
const DeviceEntry& device_entry(DeviceId id);
const DeviceEntry* find_device(std::string_view id);  // by id only
// The entry of a built twin (by its bus and the name it calls itself); nullptr: not registered.
const DeviceEntry* device_of_twin(DeviceBus bus, std::string_view twin_name);
// The id of a built twin, for the wiring (a run keeps the DeviceId beside the twin). Throws
// std::logic_error for a twin that is not in the registry.
const std::string& can_device_id(const shim::CanDeviceTwin& twin);
const std::string& serial_device_id(const shim::SerialTwin& twin);

// The devices a run wires, in registry order: those on the buses devices_on names ("both":
// each device's own `enabled` flag picks its bus) that are enabled.
std::vector<const DeviceEntry*> wired_devices(const BridgeConfig& config);

// A name a user gave (a fault target, a ctl argument) resolved among `wired` ids: the full id,
// or a short name that matches exactly one of them. Otherwise std::invalid_argument: the name
// matches none (listing what the run has) or several (listing them, asking for the id).
// The serial variant takes only serial devices as candidates (a target.link names a serial line).
std::string resolve_device_name(std::string_view name, const std::vector<std::string>& wired);
std::string resolve_serial_device_name(std::string_view name, const std::vector<std::string>& wired);

}  // namespace lauv::bridge
