#include "devices/device_registry.h"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "can_twin.h"
#include "config/bridge_config.h"
#include "config/device_schema.h"
#include "devices/device_table.h"
#include "random.h"
#include "serial_twin.h"

namespace lauv::bridge {

const char* to_string(DeviceBus bus) { return bus == DeviceBus::kCan ? "can" : "serial"; }

namespace {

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

DeviceSettings DeviceEntry::default_settings() const {
  DeviceSettings s;
  s.params = build.default_params();
  s.link.path = key;
  s.link.baud = config_baud;
  return s;
}

void DeviceEntry::add_schema(ParamSchema& devices_section, BridgeConfig& config) const {
  DeviceSettings& settings = config.devices[device];
  ParamSchema& section = bus == DeviceBus::kSerial ? serial_wiring_section(devices_section, config_key, description, settings.link)
                                                   : devices_section.section(config_key, description, true);
  build.add_params(section, settings.params);
}

bool DeviceEntry::enabled(const BridgeConfig& config) const {
  const DeviceSettings& settings = config.devices[device];
  return bus == DeviceBus::kSerial ? settings.link.enabled : build.params_enabled(settings.params);
}

const SerialDeviceWiring& DeviceEntry::serial_wiring(const BridgeConfig& config) const { return config.devices[device].link; }

std::unique_ptr<shim::CanDeviceTwin> DeviceEntry::make_can(const can::Database& dbc, const BridgeConfig& config,
                                                           std::uint64_t seed, shim::EventSink* events) const {
  return build.can(dbc, config.devices[device].params, config, seed, events);
}

std::unique_ptr<shim::SerialTwin> DeviceEntry::make_serial(const BridgeConfig& config, std::uint64_t seed,
                                                           shim::EventSink* events) const {
  return build.serial(config.devices[device].params, config, seed, events);
}

std::uint64_t DeviceEntry::seed_for(std::uint64_t run_seed) const {
  return seed_stream.empty() ? 0 : sim::derive_seed(run_seed, seed_stream);
}

bool DeviceEntry::answers_to(std::string_view name) const {
  return name == id || std::find(short_names.begin(), short_names.end(), name) != short_names.end();
}

const std::vector<DeviceEntry>& device_registry() {
  static const std::vector<DeviceEntry> registry = [] {
    std::vector<DeviceEntry> rows = device_table();
    for (std::size_t i = 0; i < rows.size(); ++i) rows[i].device = DeviceId(static_cast<std::uint16_t>(i));
    return rows;
  }();
  return registry;
}

const DeviceEntry& device_entry(DeviceId id) { return device_registry().at(id.index()); }

const std::string& to_string(DeviceId id) { return device_entry(id).id; }

std::optional<DeviceId> find_device_id(std::string_view id) {
  if (const DeviceEntry* e = find_device(id)) return e->device;
  return std::nullopt;
}

DeviceId device_id(std::string_view id) {
  if (const auto found = find_device_id(id)) return *found;
  throw std::logic_error(fmt::format("no device '{}' in the device registry", id));
}

DeviceSettingsTable::DeviceSettingsTable() {
  for (const auto& e : device_registry()) rows_.push_back(e.default_settings());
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
  const bool can = wires_can(config.devices_on);
  const bool serial = wires_serial(config.devices_on);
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
