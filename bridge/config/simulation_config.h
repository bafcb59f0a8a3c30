// The vehicle, its environment and its sensors as one config file (config/lauv.yaml).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "param_schema.h"
#include "sensor_models.h"
#include "vehicle_params.h"
#include "vehicle_state.h"

namespace lauv::bridge {

enum class MagneticModelChoice { kFixed, kWmm2025 };

struct SimulationConfig {
  std::string file;  // where it was loaded from
  sim::VehicleParams vehicle;
  sim::EnvironmentParams environment;
  sim::SensorParams sensors;
  double step_s = 0.01;
  std::uint64_t seed = 1;
  sim::InitialCondition initial;
  // Where environment.magnetic_field_ned_T comes from (resolved by resolve_environment).
  MagneticModelChoice magnetic_model = MagneticModelChoice::kFixed;
  double magnetic_date_year = 2027.0;
  double magnetic_declination_deg = 0.0;  // of the model's field (0 with a fixed vector)
};

// The declared schema of a simulation config, bound to the fields of `config`.
ParamSchema simulation_schema(SimulationConfig& config);

// After the schema: fills what is derived from the file's values (the magnetic field from
// the model). Throws ConfigError.
void resolve_environment(SimulationConfig& config, const std::string& file);

// Loads and validates; throws ConfigError naming file, line and key.
SimulationConfig load_simulation_config(const std::string& file);

}  // namespace lauv::bridge

namespace lauv::bridge {
// "--set a.b.c=value" overrides, applied to the YAML tree before validation so that the
// override is checked exactly like the file (an unknown key is an error).
struct ConfigOverride {
  std::string key;
  std::string value;
};
ConfigOverride parse_override(const std::string& text);  // throws std::invalid_argument
SimulationConfig load_simulation_config(const std::string& file, const std::vector<ConfigOverride>& overrides);
// Applies one override to a parsed tree (throws ConfigError naming "--set KEY=VALUE"). Returns the
// key it answers for: its own, or the shallowest section it had to create.
std::string apply_config_override(YAML::Node root, const ConfigOverride& o);
}  // namespace lauv::bridge
