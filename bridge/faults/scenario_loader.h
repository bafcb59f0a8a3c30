// Scenario files (config/scenarios/*.yaml) and control-socket fault requests -> FaultSpecs.
// Every key is checked by the one ParamSchema (scenario rules): an unknown or misspelt key,
// a wrong type or a value out of range is a ConfigError naming the file, the line and the
// key (with a did-you-mean hint). Each kind declares its own params (kinds/).
#pragma once

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "dbc.h"
#include "fault_kind_table.h"
#include "fault_physics.h"  // the limits the physics kinds are held to
#include "fault_spec.h"

namespace lauv::bridge {

struct Scenario {
  std::string name;
  std::string description;
  std::vector<FaultSpec> faults;
};

// A scenario file: `faults:` (a list), optional `name:` and `description:`.
Scenario load_scenario_file(const std::string& path, const can::Database& dbc);
// One fault (a map) or a list of them; `source` names where it came from in errors.
std::vector<FaultSpec> parse_faults(const YAML::Node& node, const std::string& source, const can::Database& dbc);
FaultSpec parse_fault(const YAML::Node& node, const std::string& source, const can::Database& dbc);

}  // namespace lauv::bridge
