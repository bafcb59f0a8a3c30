// The shipped vehicle configs, loaded once through the same loader users go through.
#pragma once

#include "config/simulation_config.h"
#include "test_paths.h"

namespace lauv::test {

inline const bridge::SimulationConfig& lauv_4fin() {
  static const bridge::SimulationConfig config = bridge::load_simulation_config(source_path("config/lauv.yaml"));
  return config;
}

inline const bridge::SimulationConfig& lauv_3fin() {
  static const bridge::SimulationConfig config = bridge::load_simulation_config(source_path("config/lauv-3fin.yaml"));
  return config;
}

}  // namespace lauv::test
