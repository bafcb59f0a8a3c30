#include "bridge_config.h"

#include <array>
#include <filesystem>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "config/data_paths.h"
#include "dbc.h"
#include "config/device_schema.h"
#include "devices/device_registry.h"

namespace lauv::bridge {

ParamSchema& serial_wiring_section(ParamSchema& devices, const std::string& key, const std::string& description,
                                   SerialDeviceWiring& w) {
  ParamSchema& s = devices.section(key, description, true);
  s.boolean("enabled", &w.enabled, "the twin is on its link").defaulted(w.enabled ? "true" : "false");
  s.word("link", serial_link_words(), [&w](size_t i) { w.link = static_cast<SerialLinkKind>(i); }, "how the on-board side reaches it")
      .defaulted(to_string(w.link));
  s.text("path", &w.path, "pty: symlink (relative: under serial.tty_dir); serial: the port's device").defaulted(w.path);
  s.number("baud", &w.baud, 0, 4e6, "bit/s", "line speed (byte pacing); 0: the device's default").defaulted(fmt::format("{}", w.baud));
  s.text("tcp_address", &w.tcp_address, "tcp: address to listen on (loopback by default)").defaulted(w.tcp_address);
  s.number("tcp_port", &w.tcp_port, 0, 65535, "", "tcp: port to listen on (0: one the kernel picks, printed and logged)")
      .defaulted(fmt::format("{}", w.tcp_port));
  s.word("tcp_clients", tcp_clients_words(), [&w](size_t i) { w.tcp_clients = static_cast<TcpClients>(i); },
         "tcp: a second client while one is connected is refused or replaces it")
      .defaulted(to_string(w.tcp_clients));
  s.boolean("tcp_allow_remote", &w.tcp_allow_remote,
            "tcp: allow a non-loopback tcp_address (anyone who reaches it drives the device: no authentication)")
      .defaulted(w.tcp_allow_remote ? "true" : "false");
  return s;
}

ParamSchema bridge_schema(BridgeConfig& c) {
  ParamSchema root = simulation_schema(c.simulation);
  root.word("devices_on", devices_on_words(), [&c](size_t i) { c.devices_on = static_cast<DevicesOn>(i); },
            "which twins lauv-hil run puts on the wire (both: each device's `enabled` flag picks its bus)")
      .defaulted(to_string(c.devices_on));
  ParamSchema& serial = root.section("serial", "the real LAUV's serial devices (lauv-hil run with devices_on: serial)", true);
  serial.text("tty_dir", &c.serial.tty_dir, "folder of the pty symlinks").defaulted(c.serial.tty_dir);
  ParamSchema& sd = serial.section("devices", "per-device link and firmware parameters (all optional)", true);
  // Each device's section from the device registry (one row per twin).
  for (const auto& device : device_registry())
    if (device.bus == DeviceBus::kSerial) device.add_schema(sd, c);
  ParamSchema& can = root.section("can", "the CAN bus and the device twins on it (lauv-hil run)", true);
  can.text("interface", &c.can.interface, "SocketCAN interface (vcan0, can0, ...)").defaulted(c.can.interface);
  can.text("dbc", &c.can.dbc_path, "bus definition; a relative path is from the folder of the file naming it")
      .defaulted("the project's can-defs/lauv.dbc");
  can.word("bus_timing", can_bus_timing_words(), [&c](size_t i) { c.can.bus_timing = static_cast<CanBusTiming>(i); },
           "auto: classic on a virtual interface, ideal on a real controller; classic: bit times, arbitration by ID, "
           "each node's transmit queue; ideal: every frame at its own time")
      .defaulted(to_string(c.can.bus_timing));
  can.number("bit_rate_bps", &c.can.bit_rate_bps, 0.0, 1e6, "bit/s", "the bus model's bit rate; 0: the DBC's BS_ (500000 without one)")
      .defaulted("0");
  can.text("fifo_nodes", &c.can.fifo_nodes,
           "DBC nodes (comma-separated) whose controller sends its frames first in, first out; the others lowest ID first")
      .defaulted("");
  ParamSchema& devices = can.section("devices", "per-device firmware parameters (all optional)", true);
  for (const auto& device : device_registry())
    if (device.bus == DeviceBus::kCan) device.add_schema(devices, c);
  return root;
}

std::vector<std::string> fifo_node_names(const CanWiring& can) {
  std::vector<std::string> names;
  std::stringstream list(can.fifo_nodes);
  for (std::string name; std::getline(list, name, ',');) {
    const auto first = name.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    names.push_back(name.substr(first, name.find_last_not_of(" \t") + 1 - first));
  }
  return names;
}

namespace {
namespace fs = std::filesystem;

// can.fifo_nodes names nodes that transmit in the run's DBC (read only when it names any).
void check_fifo_nodes(const CanWiring& can, const YAML::Node& read, const std::string& file,
                      const std::vector<std::pair<std::string, const ConfigOverride*>>& claimed) {
  const std::vector<std::string> names = fifo_node_names(can);
  if (names.empty()) return;
  const can::Database dbc = can::Database::load_file(can.dbc_path);
  std::set<std::string> nodes;
  for (const auto& m : dbc.messages()) nodes.insert(m.transmitter);
  for (const auto& name : names) {
    if (nodes.count(name) != 0) continue;
    const std::string message = fmt::format("no node '{}' transmits in {} (its nodes: {})", name, can.dbc_path, fmt::join(nodes, ", "));
    for (auto it = claimed.rbegin(); it != claimed.rend(); ++it)
      if (it->second->key == "can.fifo_nodes") throw ConfigError::in_override(it->second->key, it->second->value, message);
    const YAML::Node at = read["can"] ? read["can"]["fifo_nodes"] : YAML::Node();
    throw ConfigError(file, line_of(at), "can.fifo_nodes", message);
  }
}

// A chain of `extends` is at most this many files (the top one included).
constexpr std::size_t kMaxExtendsChainFiles = 16;

// Overlay's keys replace the base's; mappings merge key by key (lists and values replace).
void merge_into(YAML::Node base, const YAML::Node& overlay, const std::string& file, const std::string& path = "") {
  for (auto it = overlay.begin(); it != overlay.end(); ++it) {
    const std::string key = key_text(it->first, file, path);
    YAML::Node existing = base[key];
    if (existing && existing.IsMap() && it->second.IsMap()) {
      merge_into(existing, it->second, file, path.empty() ? key : path + "." + key);
    } else {
      base[key] = it->second;  // shares the node: its line marks stay for the errors
    }
  }
}

// A relative `can.dbc` is relative to the folder of the file that names it.
void resolve_dbc_in(YAML::Node root, const std::string& file) {
  const YAML::Node& read = root;  // const: looking must not add the keys
  if (!read["can"] || !read["can"].IsMap() || !read["can"]["dbc"] || !read["can"]["dbc"].IsScalar()) return;
  const std::string named = read["can"]["dbc"].Scalar();
  if (named.empty() || fs::path(named).is_absolute()) return;
  YAML::Node dbc = root["can"]["dbc"];
  dbc = (fs::absolute(file).parent_path() / named).lexically_normal().string();
}

fs::path identity_of(const fs::path& file) {
  std::error_code ec;
  fs::path canonical = fs::weakly_canonical(fs::absolute(file, ec), ec);  // symlinks and ".." resolved
  return ec ? fs::absolute(file).lexically_normal() : canonical;
}

std::string chain_text(const std::vector<std::string>& files, const std::string& last) {
  std::string text;
  for (const auto& f : files) text += f + " -> ";
  return text + last;
}

// The node at a dotted key, or an invalid node (read only: looking adds nothing).
YAML::Node node_at(const YAML::Node& root, const std::string& key) {
  YAML::Node node;
  node.reset(root);
  std::size_t start = 0;
  while (node.IsMap()) {
    const std::size_t dot = key.find('.', start);
    const YAML::Node& read = node;
    const YAML::Node child = read[key.substr(start, dot - start)];
    if (!child) return YAML::Node(YAML::NodeType::Undefined);
    node.reset(child);
    if (dot == std::string::npos) return node;
    start = dot + 1;
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

// A hull below the seabed at t = 0 is thrown out by the contact in the first steps (metres up
// and a pitch of tens of degrees, or a "diverged" run). `own` is what `file` itself says (before its `extends`): the error names the key of
// the pair that this file (or a --set) gives.
void check_start_above_seabed(const SimulationConfig& s, const YAML::Node& own, const std::string& file,
                              const std::vector<std::pair<std::string, const ConfigOverride*>>& claimed) {
  const auto& env = s.environment;
  const double depth_m = s.initial.position_ned_m.z();
  const double radius_m = 0.5 * s.vehicle.hull.diameter_m;
  if (!env.seabed_enabled || depth_m + radius_m <= env.seabed_depth_m) return;
  const std::string message = fmt::format(
      "the vehicle starts with its centre at depth {} m, its hull (radius {} m) below the seabed at {} m "
      "(environment.seabed_depth_m): start it at most {} m deep (simulation.initial.position_ned_m) or move the seabed",
      depth_m, radius_m, env.seabed_depth_m, env.seabed_depth_m - radius_m);
  const std::array<std::string, 3> keys{"simulation.initial.position_ned_m", "environment.seabed_depth_m",
                                        "environment.seabed_enabled"};
  for (const std::string& key : keys)
    for (auto it = claimed.rbegin(); it != claimed.rend(); ++it)
      if (it->first == key || key.rfind(it->first + ".", 0) == 0)
        throw ConfigError::in_override(it->second->key, it->second->value, message);
  for (const std::string& key : keys)
    if (const YAML::Node node = node_at(own, key)) throw ConfigError(file, line_of(node), key, message);
  throw ConfigError(file, 0, keys.front(), message);
}

void validate_tree(const YAML::Node& root, const YAML::Node& own, const std::string& file) {
  BridgeConfig scratch;
  bridge_schema(scratch).apply(root, file);
  if (scratch.simulation.vehicle.tail.fins.empty())
    throw ConfigError(file, 0, "vehicle.tail.fins", "at least one fin is needed");
  check_start_above_seabed(scratch.simulation, own, file, {});
}

// A file with `extends: BASE` is the base (a complete config, validated on its own first so
// its errors name it) with this file's keys on top. Each file of the chain is read once
// (`chain` records them in order); the same file twice, by any path, is a cycle.
YAML::Node extend_config_tree(YAML::Node root, const std::string& file, std::vector<std::string>& chain,
                              std::vector<fs::path>& identities);

// `own` gets the file's own tree, before its `extends`.
YAML::Node load_config_tree(const std::string& file, std::vector<std::string>& chain, std::vector<fs::path>& identities,
                            YAML::Node& own) {
  chain.push_back(file);
  identities.push_back(identity_of(file));
  own = load_yaml_file(file);
  return extend_config_tree(own, file, chain, identities);
}

// `root` was read from `file` (a whole file, or a vehicle's entry in a world file).
YAML::Node extend_config_tree(YAML::Node root, const std::string& file, std::vector<std::string>& chain,
                              std::vector<fs::path>& identities) {
  if (root.IsMap()) resolve_dbc_in(root, file);
  const YAML::Node& read = root;
  if (!read.IsMap() || !read["extends"]) return root;
  const YAML::Node extends = read["extends"];
  if (!extends.IsScalar() || extends.Scalar().empty())
    throw ConfigError(file, line_of(extends), "extends", "expected the path of the base config");
  const std::string base = (fs::path(file).parent_path() / extends.Scalar()).lexically_normal().string();
  std::error_code ec;
  if (!fs::exists(base, ec)) throw ConfigError(file, line_of(extends), "extends", "no such file: " + base);
  if (!fs::is_regular_file(base, ec)) throw ConfigError(file, line_of(extends), "extends", "not a file: " + base);
  const fs::path base_identity = identity_of(base);
  for (const auto& seen : identities)
    if (seen == base_identity)
      throw ConfigError(file, line_of(extends), "extends", "a cycle of extends: " + chain_text(chain, base));
  if (chain.size() >= kMaxExtendsChainFiles)
    throw ConfigError(file, line_of(extends), "extends",
                      fmt::format("more than {} files in the chain of extends: {}", kMaxExtendsChainFiles,
                                  chain_text(chain, base)));
  YAML::Node base_own;
  YAML::Node merged = load_config_tree(base, chain, identities, base_own);
  validate_tree(merged, base_own, base);
  root.remove("extends");
  merge_into(merged, root, file);
  return merged;
}
}  // namespace

namespace {
BridgeConfig finish_bridge_config(BridgeConfig c, YAML::Node root, const YAML::Node& own, const std::string& file,
                                  const std::vector<ConfigOverride>& overrides);
}

BridgeConfig load_bridge_config(const std::string& file, const std::vector<ConfigOverride>& overrides) {
  BridgeConfig c;
  c.simulation.file = file;
  std::vector<fs::path> identities;
  YAML::Node own;
  YAML::Node root = load_config_tree(file, c.files, identities, own);
  return finish_bridge_config(std::move(c), root, own, file, overrides);
}

BridgeConfig load_bridge_config_node(YAML::Node node, const std::string& file, const std::vector<ConfigOverride>& overrides) {
  BridgeConfig c;
  c.simulation.file = file;
  std::vector<fs::path> identities{identity_of(file)};
  c.files.push_back(file);
  YAML::Node root = extend_config_tree(node, file, c.files, identities);
  return finish_bridge_config(std::move(c), root, node, file, overrides);
}

namespace {
BridgeConfig finish_bridge_config(BridgeConfig c, YAML::Node root, const YAML::Node& own, const std::string& file,
                                  const std::vector<ConfigOverride>& overrides) {
  std::vector<std::pair<std::string, const ConfigOverride*>> claimed;  // key -> the --set that answers for it
  for (const auto& o : overrides) claimed.emplace_back(apply_config_override(root, o), &o);
  const ParamSchema schema = bridge_schema(c);
  try {
    schema.apply(root, file);
  } catch (const ConfigError& e) {
    // An error in a value the command line gave names that --set, not a line of the file.
    for (auto it = claimed.rbegin(); it != claimed.rend(); ++it) {
      const std::string& key = it->first;
      const bool inside = e.key() == key || e.key().rfind(key + ".", 0) == 0;
      if (inside) throw ConfigError::in_override(it->second->key, it->second->value, e.message());
    }
    throw;
  }
  if (c.simulation.vehicle.tail.fins.empty())
    throw ConfigError(file, 0, "vehicle.tail.fins", "at least one fin is needed");
  check_start_above_seabed(c.simulation, own, file, claimed);
  resolve_environment(c.simulation, file);
  const YAML::Node& read = root;
  const bool dbc_named = read["can"] && read["can"].IsMap() && read["can"]["dbc"];
  if (!dbc_named) {
    c.can.dbc_path = require_data_file("can-defs/lauv.dbc");  // the shipped bus (data_paths.h)
  } else if (!c.can.dbc_path.empty() && fs::path(c.can.dbc_path).is_relative()) {
    c.can.dbc_path = fs::absolute(c.can.dbc_path).lexically_normal().string();  // --set: from where the user is
  }
  check_fifo_nodes(c.can, read, file, claimed);
  return c;
}

}  // namespace

}  // namespace lauv::bridge
