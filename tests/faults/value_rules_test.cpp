// One rule for values in every file lauv-hil reads: the YAML 1.2 core schema. The same
// spellings are accepted (or refused, with the same words) in a vehicle config (through
// --set, as a user writes one) and in a scenario file, and `ctl add-fault --file` types them so.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "config/bridge_config.h"
#include "config/config_error.h"
#include "config/yaml_core_schema.h"
#include "control/yaml_to_json.h"
#include "fault_test_support.h"
#include "faults/kinds/delay.h"
#include "faults/kinds/duplicate.h"

namespace lauv::test {
namespace {

using bridge::ConfigError;

// The error of a config with one --set (empty: it loaded).
std::string config_error(const std::string& key, const std::string& value) {
  try {
    bridge::load_bridge_config(source_path("config/lauv.yaml"), {{key, value}});
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// A scenario with one delay (a number and a boolean) and one duplicate (an integer).
struct ScenarioValues {
  std::string delay_s = "0.01", keep_order = "true", copies = "2";
};
std::string scenario_error(const ScenarioValues& v, bridge::Scenario* out = nullptr) {
  const auto path = std::filesystem::temp_directory_path() / ("lauv-value-rules-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << "name: values\nfaults:\n"
                      << "  - kind: delay\n    target: {device: ahrs}\n    params: {delay_s: " << v.delay_s
                      << ", keep_order: " << v.keep_order << "}\n    trigger: {at_s: 1}\n"
                      << "  - kind: duplicate\n    target: {device: ahrs}\n    params: {copies: " << v.copies
                      << "}\n    trigger: {at_s: 1}\n";
  try {
    bridge::Scenario s = bridge::load_scenario_file(path.string(), fault_dbc());
    if (out != nullptr) *out = std::move(s);
  } catch (const ConfigError& e) {
    std::filesystem::remove(path);
    return e.what();
  }
  std::filesystem::remove(path);
  return "";
}

TEST(CoreSchema, ScalarsAreTypedAsYaml12Does) {
  using bridge::CoreKind;
  const auto kind = [](const std::string& t) { return bridge::core_scalar(t).kind; };
  for (const char* t : {"10", "-3", "+7", "0x1F", "0o17", "123456789012345678"}) EXPECT_EQ(kind(t), CoreKind::kInteger) << t;
  for (const char* t : {"2.5", "1e3", ".5", "-1.", "+2.5E-3", "123456789012345678901234567890", ".inf", "-.Inf", ".NaN"})
    EXPECT_EQ(kind(t), CoreKind::kFloat) << t;
  for (const char* t : {"true", "True", "TRUE", "false", "False", "FALSE"}) EXPECT_EQ(kind(t), CoreKind::kBool) << t;
  for (const char* t : {"", "~", "null", "Null", "NULL"}) EXPECT_EQ(kind(t), CoreKind::kNull) << t;
  for (const char* t : {"yes", "no", "on", "off", "y", "n", "1_000", "0b101", "017x", "0x", "1490 m", "tRUE"})
    EXPECT_EQ(kind(t), CoreKind::kText) << t;
  EXPECT_EQ(*bridge::core_scalar("0x1F").signed_value, 31);
  EXPECT_EQ(*bridge::core_scalar("0o17").signed_value, 15);
  EXPECT_EQ(*bridge::core_scalar("+7").signed_value, 7);
  EXPECT_EQ(*bridge::core_scalar("18446744073709551615").unsigned_value, 18446744073709551615ull);
  EXPECT_FALSE(bridge::core_scalar("18446744073709551615").signed_value);
  EXPECT_TRUE(bridge::core_scalar("True").boolean);
}

TEST(ValueRules, ANumberIsSpelledTheSameInAConfigAndInAScenario) {
  // 1490 m/s is a valid sound speed, 0.01 s a valid delay: the same spellings of each.
  for (const auto& [config_spelling, scenario_spelling] :
       std::vector<std::pair<std::string, std::string>>{{"1490", "0.01"}, {"+1490", "+0.01"}, {"1.49e3", "1e-2"},
                                                        {"0x5D2", "0x0"}, {"0o2722", "0o0"}}) {
    EXPECT_EQ(config_error("environment.sound_speed_m_s", config_spelling), "") << config_spelling;
    ScenarioValues v;
    v.delay_s = scenario_spelling;
    EXPECT_EQ(scenario_error(v), "") << scenario_spelling;
  }
  for (const std::string bad : {".inf", "1_490", "1490m", "yes", "[1490]"}) {
    EXPECT_NE(config_error("environment.sound_speed_m_s", bad).find("expected a"), std::string::npos) << bad;
    ScenarioValues v;
    v.delay_s = bad;
    EXPECT_NE(scenario_error(v).find("expected a"), std::string::npos) << bad;
  }
  // (--set takes its value as written; in a file a quoted number reads as the plain one.)
  bridge::Scenario s;
  ScenarioValues quoted;
  quoted.delay_s = "'+1e-2'";
  ASSERT_EQ(scenario_error(quoted, &s), "");
  EXPECT_DOUBLE_EQ(s.faults[0].params_as<bridge::kinds::DelayParams>().delay_s, 0.01);
}

TEST(ValueRules, OnlyTrueAndFalseAreBooleansAndYaml11WordsGetAHint) {
  for (const std::string ok : {"true", "True", "FALSE"}) {
    EXPECT_EQ(config_error("environment.seabed_enabled", ok), "") << ok;
    ScenarioValues v;
    v.keep_order = ok;
    EXPECT_EQ(scenario_error(v), "") << ok;
  }
  for (const std::string word : {"yes", "no", "on", "off", "y", "n", "Yes"}) {
    const std::string hint = "got '" + word + "' (text in YAML 1.2: write true or false)";
    EXPECT_NE(config_error("environment.seabed_enabled", word).find(hint), std::string::npos) << word;
    ScenarioValues v;
    v.keep_order = word;
    EXPECT_NE(scenario_error(v).find(hint), std::string::npos) << word;
  }
  EXPECT_NE(config_error("environment.seabed_enabled", "1").find("expected true or false, got '1'"), std::string::npos);
  // `ctl add-fault --file` types the same scalars the same way (yes stays a word, so the
  // daemon refuses it as the scenario loader does).
  EXPECT_EQ(bridge::yaml_to_json(YAML::Load("{a: yes, b: True, c: 0x10}")).dump(), R"j({"a":"yes","b":true,"c":16})j");
}

TEST(ValueRules, AnIntegerIsAnIntegerInBoth) {
  for (const std::string ok : {"12", "+12", "0xC", "0o14"}) {
    EXPECT_EQ(config_error("vehicle.hull.buoyancy_slices", ok), "") << ok;
    ScenarioValues v;
    v.copies = ok;
    EXPECT_EQ(scenario_error(v), "") << ok;
  }
  for (const std::string bad : {"12.0", "1.2e1", "twelve"}) {
    EXPECT_NE(config_error("vehicle.hull.buoyancy_slices", bad).find("expected an integer, got '" + bad + "'"), std::string::npos)
        << bad;
    ScenarioValues v;
    v.copies = bad;
    EXPECT_NE(scenario_error(v).find("expected an integer, got '" + bad + "'"), std::string::npos) << bad;
  }
  ScenarioValues out_of_range;
  out_of_range.copies = "0x1000";
  EXPECT_NE(scenario_error(out_of_range).find("0x1000 is out of range [1, 100]"), std::string::npos);
}

}  // namespace
}  // namespace lauv::test
