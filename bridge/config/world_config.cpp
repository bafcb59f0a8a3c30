#include "world_config.h"

#include <map>
#include <set>

#include <fmt/format.h>

#include "config/config_error.h"
#include "config/param_schema.h"
#include "devices/device_registry.h"

namespace lauv::bridge {

namespace {

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_') return false;
  return true;
}

// Overlay's keys replace the base's, mappings merge key by key (the world's environment on a vehicle's).
void overlay(YAML::Node base, const YAML::Node& top) {
  for (auto it = top.begin(); it != top.end(); ++it) {
    const std::string key = it->first.Scalar();
    YAML::Node existing = base[key];
    if (existing && existing.IsMap() && it->second.IsMap())
      overlay(existing, it->second);
    else
      base[key] = it->second;
  }
}

// One world: every vehicle in the same water (the world's keys, or equal in their configs).
void check_shared_environment(const WorldConfig& w, const std::string& file, const std::vector<int>& lines) {
  const auto& first = w.vehicles.front().config.simulation;
  for (std::size_t i = 1; i < w.vehicles.size(); ++i) {
    const auto& other = w.vehicles[i].config.simulation;
    const auto& a = first.environment;
    const auto& b = other.environment;
    std::string differs;
    if (a.seabed_enabled != b.seabed_enabled || a.seabed_depth_m != b.seabed_depth_m) differs = "the seabed";
    else if (a.surface_enabled != b.surface_enabled) differs = "surface_enabled";
    else if (a.sound_speed_m_s != b.sound_speed_m_s) differs = "sound_speed_m_s";
    else if (a.current_ned_m_s != b.current_ned_m_s) differs = "current_ned_m_s";
    else if (a.origin_latitude_deg != b.origin_latitude_deg || a.origin_longitude_deg != b.origin_longitude_deg) differs = "the origin";
    else if (a.lbl_beacons.size() != b.lbl_beacons.size()) differs = "lbl_beacons";
    else
      for (std::size_t k = 0; k < a.lbl_beacons.size(); ++k)
        if (a.lbl_beacons[k].id != b.lbl_beacons[k].id || a.lbl_beacons[k].position_ned_m != b.lbl_beacons[k].position_ned_m)
          differs = "lbl_beacons";
    if (!differs.empty())
      throw ConfigError(file, lines[i], "environment",
                        fmt::format("vehicle '{}' is in other water than '{}' ({} differs): give it in the world's environment",
                                    w.vehicles[i].name, w.vehicles.front().name, differs));
    if (other.step_s != first.step_s)
      throw ConfigError(file, lines[i], "simulation.step_s",
                        fmt::format("vehicle '{}' steps at {} s, '{}' at {} s: one world has one step", w.vehicles[i].name,
                                    other.step_s, w.vehicles.front().name, first.step_s));
  }
}

// Two vehicles on one wire would answer each other's frames or share a pty.
void check_wiring(const WorldConfig& w, const std::string& file, const std::vector<int>& lines) {
  std::map<std::string, std::string> can_owner, tty_owner;
  std::map<long, std::string> acoustic_owner;
  for (std::size_t i = 0; i < w.vehicles.size(); ++i) {
    const auto& v = w.vehicles[i];
    const bool on_can = wires_can(v.config.devices_on);
    const bool on_serial = wires_serial(v.config.devices_on);
    if (on_can) {
      auto [it, fresh] = can_owner.emplace(v.config.can.interface, v.name);
      if (!fresh)
        throw ConfigError(file, lines[i], "can.interface",
                          fmt::format("vehicles '{}' and '{}' are both on {}: each vehicle needs its own bus", it->second, v.name,
                                      v.config.can.interface));
    }
    if (on_serial) {
      auto [it, fresh] = tty_owner.emplace(v.config.serial.tty_dir, v.name);
      if (!fresh)
        throw ConfigError(file, lines[i], "serial.tty_dir",
                          fmt::format("vehicles '{}' and '{}' both put their ptys in {}", it->second, v.name, v.config.serial.tty_dir));
      // Each acoustic node's address names one vehicle.
      for (const auto& e : device_registry()) {
        if (e.build.acoustic_address == nullptr || !v.config.devices[e.device].link.enabled) continue;
        const long address = e.build.acoustic_address(v.config.devices[e.device].params);
        auto [m, fresh_address] = acoustic_owner.emplace(address, v.name);
        if (!fresh_address)
          throw ConfigError(file, lines[i], e.config_path + ".address",
                            fmt::format("vehicles '{}' and '{}' both have {} address {}: a ping could not say which", m->second,
                                        v.name, e.key, address));
      }
    }
  }
}

}  // namespace

bool is_world_file(const std::string& file) {
  try {
    const YAML::Node root = load_yaml_file(file);
    return root.IsMap() && root["vehicles"];
  } catch (const std::exception&) {
    return false;
  }
}

WorldConfig load_world_config(const std::string& file, const std::vector<ConfigOverride>& overrides) {
  YAML::Node root = load_yaml_file(file);
  if (!root.IsMap()) throw ConfigError(file, line_of(root), "", "a world file is a mapping with `vehicles:` (and `environment:`)");
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = key_text(it->first, file, "");
    if (key != "environment" && key != "vehicles" && key != "description")
      throw ConfigError(file, line_of(it->first), key, "unknown key (a world has environment, vehicles, description)");
  }
  const YAML::Node environment = root["environment"];
  if (environment && !environment.IsMap()) throw ConfigError(file, line_of(environment), "environment", "expected a mapping");
  YAML::Node vehicles = root["vehicles"];
  if (!vehicles || !vehicles.IsSequence() || vehicles.size() == 0)
    throw ConfigError(file, vehicles ? line_of(vehicles) : 0, "vehicles", "expected a list of vehicles (name, extends, ...)");
  if (vehicles.size() > kMaxWorldVehicles)
    throw ConfigError(file, line_of(vehicles), "vehicles", fmt::format("{} vehicles: at most {}", vehicles.size(), kMaxWorldVehicles));
  WorldConfig w;
  w.file = file;
  std::vector<int> lines;
  std::set<std::string> names;
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    YAML::Node entry = vehicles[i];
    const int line = line_of(entry);
    if (!entry.IsMap()) throw ConfigError(file, line, fmt::format("vehicles[{}]", i), "expected a vehicle: name, extends, ...");
    if (!entry["name"] || !entry["name"].IsScalar())
      throw ConfigError(file, line, fmt::format("vehicles[{}].name", i), "every vehicle has a name");
    const std::string name = entry["name"].Scalar();
    if (!valid_name(name))
      throw ConfigError(file, line_of(entry["name"]), "name", fmt::format("'{}': a name is 1-64 of A-Z a-z 0-9 - _ (it names a folder)", name));
    if (!names.insert(name).second) throw ConfigError(file, line_of(entry["name"]), "name", fmt::format("two vehicles are named '{}'", name));
    // The entry itself (its nodes keep their lines for the errors), less its name.
    YAML::Node config = entry;
    config.remove("name");
    if (environment) {
      if (!config["environment"]) config["environment"] = YAML::Node(YAML::NodeType::Map);
      overlay(config["environment"], environment);
    }
    // Each vehicle's ptys in a folder of its own unless its entry says where.
    const YAML::Node& read = config;
    const bool tty_dir_named = read["serial"] && read["serial"].IsMap() && read["serial"]["tty_dir"];
    if (!tty_dir_named) config["serial"]["tty_dir"] = default_runtime_dir() + "/" + name + "/tty";
    BridgeConfig c = load_bridge_config_node(config, file, overrides);
    w.vehicles.push_back(WorldVehicle{name, std::move(c)});
    lines.push_back(line);
  }
  check_shared_environment(w, file, lines);
  check_wiring(w, file, lines);
  return w;
}

}  // namespace lauv::bridge
