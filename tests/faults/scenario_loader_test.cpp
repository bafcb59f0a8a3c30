// Scenario files: every example parses; every mistake is an error naming the line and key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "config/config_error.h"
#include "fault_test_support.h"
#include "faults/kinds/counter.h"
#include "faults/kinds/drop.h"

namespace lauv::test {
namespace {

using bridge::ConfigError;

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string load_error(const std::string& text) {
  try {
    bridge::load_scenario_file(write_temp("lauv-scenario-error.yaml", text), fault_dbc());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ScenarioLoader, EveryShippedScenarioLoads) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(source_path("config/scenarios"))) {
    if (entry.path().extension() != ".yaml") continue;
    const auto s = bridge::load_scenario_file(entry.path().string(), fault_dbc());
    EXPECT_FALSE(s.faults.empty()) << entry.path();
    EXPECT_FALSE(s.description.empty()) << entry.path();
    ++files;
  }
  EXPECT_GE(files, 5);
}

TEST(ScenarioLoader, FieldsAreReadWithTheirUnits) {
  const auto s = bridge::load_scenario_file(source_path("config/scenarios/flaky-can-node.yaml"), fault_dbc());
  ASSERT_EQ(s.faults.size(), 4u);
  const auto& drop = s.faults[0];
  EXPECT_STREQ(drop.kind->name, "drop");
  EXPECT_EQ(drop.target.device, "ahrs");
  EXPECT_DOUBLE_EQ(drop.params_as<bridge::kinds::DropParams>().probability, 0.2);
  EXPECT_DOUBLE_EQ(drop.trigger.at_s, 20.0);
  ASSERT_TRUE(drop.duration_s);
  EXPECT_DOUBLE_EQ(*drop.duration_s, 30.0);
  const auto& bits = s.faults[1];
  EXPECT_EQ(bits.repeat_count, 3);
  EXPECT_DOUBLE_EQ(bits.repeat_every_s, 10.0);
  const auto& counter = s.faults[2];
  ASSERT_EQ(counter.target.can_ids.size(), 1u);
  EXPECT_EQ(counter.target.can_ids[0], 0x020u);  // AHRS_Euler from the DBC
  EXPECT_EQ(counter.params_as<bridge::kinds::CounterParams>().mode, bridge::kinds::CounterMode::kFreeze);
}

TEST(ScenarioLoader, UnknownKeyNamesTheLineAndSuggests) {
  const std::string e = load_error("faults:\n  - kind: drop\n    target: {device: ahrs}\n    params:\n      probabilty: 0.5\n");
  EXPECT_NE(e.find(":5:"), std::string::npos) << e;
  EXPECT_NE(e.find("params.probabilty"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'probability'"), std::string::npos) << e;
}

TEST(ScenarioLoader, UnknownKindAndMessageAndDeviceFieldAreErrors) {
  EXPECT_NE(load_error("faults:\n  - kind: dorp\n    target: {device: ahrs}\n").find("did you mean 'drop'"), std::string::npos);
  const std::string m = load_error("faults:\n  - kind: drop\n    target: {message: DEPTH_Dat}\n");
  EXPECT_NE(m.find(":3:"), std::string::npos) << m;
  EXPECT_NE(m.find("no message 'DEPTH_Dat'"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean 'DEPTH_Data'"), std::string::npos) << m;
  EXPECT_NE(load_error("faults:\n  - kind: bias\n    target: {device: ahrs}\n    params: {value: 1}\n").find("needs target.field"),
            std::string::npos);
}

TEST(ScenarioLoader, ValuesOutOfRangeAndBadTriggersAreErrors) {
  EXPECT_NE(load_error("faults:\n  - kind: drop\n    target: {device: ahrs}\n    params: {probability: 1.5}\n").find("out of range"),
            std::string::npos);
  EXPECT_NE(load_error("faults:\n  - kind: drop\n    target: {device: ahrs}\n    trigger: {when: \"depht_m > 5\"}\n")
                .find("unknown variable 'depht_m'"),
            std::string::npos);
  EXPECT_NE(load_error("faults:\n  - kind: drop\n    target: {device: ahrs}\n    trigger: {at_s: 1, after: start}\n")
                .find("one of at_s, after or when"),
            std::string::npos);
  EXPECT_NE(load_error("faults:\n  - kind: drop\n").find("needs a target"), std::string::npos);
  EXPECT_NE(load_error("faults:\n  - kind: inject\n    params: {frame: \"12#ZZ\"}\n").find("candump syntax"), std::string::npos);
  EXPECT_NE(load_error("faults:\n  - kind: fin_stuck\n").find("needs target.fin"), std::string::npos);
  EXPECT_NE(load_error("nothing: here\n").find("unknown key"), std::string::npos);
}

TEST(Condition, ParsesAndEvaluatesConjunctions) {
  const auto c = bridge::Condition::parse("depth_m > 2 and pitch_deg < -20");
  sim::VehicleState s;
  s.position_ned_m.z() = 3.0;
  s.euler.theta_rad = -0.5;  // -28.6 deg
  EXPECT_TRUE(c.holds(s));
  s.euler.theta_rad = -0.2;
  EXPECT_FALSE(c.holds(s));
  EXPECT_THROW(bridge::Condition::parse("depth_m >> 2"), std::invalid_argument);
  EXPECT_THROW(bridge::Condition::parse("depth_m > 2 or t_s > 1"), std::invalid_argument);
  EXPECT_THROW(bridge::Condition::parse("depth_m > x"), std::invalid_argument);
}

}  // namespace
}  // namespace lauv::test
