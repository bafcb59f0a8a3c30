// A world file (config/worlds/*.yaml): the shared environment and the vehicles in it, each a
// vehicle config (`extends` one of the vehicle YAMLs, then its own keys: initial pose, seed,
// wiring) with a name. `lauv-hil run --world FILE`; a plain --config is a world of one.
#pragma once

#include <string>
#include <vector>

#include "config/bridge_config.h"

namespace lauv::bridge {

struct WorldVehicle {
  std::string name;  // [A-Za-z0-9_-]+, unique: its run folder and `ctl --vehicle NAME`
  BridgeConfig config;
};

struct WorldConfig {
  std::string file;  // empty: a world of one from --config
  std::vector<WorldVehicle> vehicles;
};

inline constexpr std::size_t kMaxWorldVehicles = 256;

// Whether the file is a world file (a mapping with `vehicles:`); false for anything else
// (the vehicle loader then says what is wrong with it).
bool is_world_file(const std::string& file);

// Throws ConfigError naming the file, line and key. `overrides` (--set) apply to every vehicle.
WorldConfig load_world_config(const std::string& file, const std::vector<ConfigOverride>& overrides = {});

}  // namespace lauv::bridge
