#include "config/bridge_config.h"
#include "config/simulation_config.h"
#include "keller_twin.h"

#include <filesystem>

#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "test_paths.h"

namespace lauv::bridge {
namespace {

// Writes the shipped config with one line edited, so each error is tested in a real file.
std::string edited_config(const std::string& from, const std::string& to) {
  std::ifstream in(test::source_path("config/lauv.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  // One file per test: ctest runs the tests of this binary in parallel processes.
  const std::string path = ::testing::TempDir() + "/edited-" +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name() + "-lauv.yaml";
  std::ofstream(path) << text;
  return path;
}

int line_containing(const std::string& path, const std::string& needle) {
  std::ifstream in(path);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    if (line.find(needle) != std::string::npos) return n;
  return -1;
}

TEST(SimulationConfig, ShippedConfigsLoad) {
  const auto c4 = load_simulation_config(test::source_path("config/lauv.yaml"));
  EXPECT_EQ(c4.vehicle.tail.fins.size(), 4u);
  EXPECT_DOUBLE_EQ(c4.vehicle.rigid_body.weight_N, 176.0);
  EXPECT_DOUBLE_EQ(c4.vehicle.quadratic_damping.Z_ww, -80.0);  // key "Z_w|w|"
  EXPECT_NEAR(c4.vehicle.tail.max_angle_rad, 25.0 * std::numbers::pi / 180, 1e-12);  // degrees in the file
  const auto c3 = load_simulation_config(test::source_path("config/lauv-3fin.yaml"));
  EXPECT_EQ(c3.vehicle.tail.fins.size(), 3u);
}

TEST(SimulationConfig, MissingKeyNamesFileLineAndKey) {
  const std::string path = edited_config("    z_G_m: 0.01              # CG below the CB (Table II uses 0.03)\n", "");
  try {
    load_simulation_config(path);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "vehicle.rigid_body.z_G_m");
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line_containing(path, "  rigid_body:") + 1);  // the mapping's first line
    EXPECT_NE(std::string(e.what()).find("missing key"), std::string::npos) << e.what();
  }
}

TEST(SimulationConfig, MisspeltKeyIsUnknownWithASuggestion) {
  const std::string path = edited_config("    mass_kg: 18.0", "    mas_kg: 18.0");
  try {
    load_simulation_config(path);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "vehicle.rigid_body.mas_kg");
    EXPECT_EQ(e.line(), line_containing(path, "mas_kg"));
    EXPECT_NE(std::string(e.what()).find("did you mean 'vehicle.rigid_body.mass_kg'"), std::string::npos) << e.what();
  }
}

TEST(SimulationConfig, OutOfRangeAndWrongTypeNameTheLine) {
  {
    const std::string path = edited_config("    max_angle_deg: 25.0", "    max_angle_deg: 120.0");
    try {
      load_simulation_config(path);
      FAIL();
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), "vehicle.tail.max_angle_deg");
      EXPECT_EQ(e.line(), line_containing(path, "max_angle_deg"));
      EXPECT_NE(std::string(e.what()).find("out of range [0, 90]"), std::string::npos) << e.what();
    }
  }
  {
    const std::string path = edited_config("    mass_kg: 18.0", "    mass_kg: heavy");
    EXPECT_THROW(load_simulation_config(path), ConfigError);
  }
  {
    const std::string path = edited_config("        lift_sign: -1\n      - name: port", "        lift_sign: 3\n      - name: port");
    try {
      load_simulation_config(path);
      FAIL();
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), "vehicle.tail.fins[0].lift_sign");
    }
  }
}

TEST(SimulationConfig, SyntaxErrorAndDuplicateKey) {
  const std::string bad = edited_config("    mass_kg: 18.0", "    mass_kg: [18.0");
  try {
    load_simulation_config(bad);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_GT(e.line(), 0);
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos);
  }
  const std::string dup = edited_config("    mass_kg: 18.0", "    mass_kg: 18.0\n    mass_kg: 19.0");
  try {
    load_simulation_config(dup);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line(), line_containing(dup, "mass_kg: 19.0"));
    EXPECT_NE(std::string(e.what()).find("duplicate"), std::string::npos);
  }
}

TEST(SimulationConfig, OverridesAreValidatedLikeTheFile) {
  const auto file = test::source_path("config/lauv.yaml");
  const auto c = load_simulation_config(file, {parse_override("vehicle.rigid_body.z_G_m=0.03")});
  EXPECT_DOUBLE_EQ(c.vehicle.rigid_body.z_G_m, 0.03);
  EXPECT_THROW(load_simulation_config(file, {parse_override("vehicle.rigid_body.zg=0.03")}), ConfigError);
  EXPECT_THROW(load_simulation_config(file, {parse_override("vehicle.rigid_body.z_G_m=7")}), ConfigError);
  EXPECT_THROW(parse_override("novalue"), std::invalid_argument);
}

TEST(SimulationConfig, DescribeListsEveryKeyWithUnits) {
  SimulationConfig scratch;
  const std::string text = simulation_schema(scratch).describe();
  EXPECT_NE(text.find("X_u|u|: number [N s^2/m^2]"), std::string::npos);
  EXPECT_NE(text.find("position_angle_deg: number [deg]"), std::string::npos);
}

}  // namespace
}  // namespace lauv::bridge

namespace lauv::bridge {
namespace {

TEST(BridgeConfig, SerialConfigsExtendTheVehicle) {
  const auto serial = load_bridge_config(test::source_path("config/lauv-serial.yaml"));
  EXPECT_EQ(to_string(serial.devices_on), "serial");
  EXPECT_DOUBLE_EQ(serial.simulation.vehicle.rigid_body.weight_N, 176.0);  // from lauv.yaml
  EXPECT_EQ(serial.simulation.vehicle.tail.fins.size(), 4u);
  EXPECT_EQ(to_string(serial.devices.link("serial/keller").link), "pty");
  EXPECT_DOUBLE_EQ(serial.devices.link("serial/gps").baud, 57600);
  EXPECT_TRUE(serial.devices.params<shim::KellerParams>("serial/keller").local_echo);
  const auto bench = load_bridge_config(test::source_path("config/lauv-bench.yaml"));
  EXPECT_EQ(to_string(bench.devices.link("serial/keller").link), "serial");
  EXPECT_EQ(bench.devices.link("serial/keller").path, "/dev/ttyUSB2");
  EXPECT_FALSE(bench.devices.params<shim::KellerParams>("serial/keller").local_echo);
  EXPECT_EQ(to_string(bench.devices.link("serial/gps").link), "tcp");
  EXPECT_DOUBLE_EQ(bench.devices.link("serial/gps").tcp_port, 5005);
}

TEST(BridgeConfig, ErrorsInAnExtendingFileNameThatFile) {
  const std::string dir = ::testing::TempDir() + "/extends-test";
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(test::source_path("config/lauv.yaml"), dir + "/base.yaml",
                             std::filesystem::copy_options::overwrite_existing);
  std::ofstream(dir + "/child.yaml") << "extends: base.yaml\ndevices_on: serial\nserial:\n  devices:\n    keller:\n      echo: true\n";
  try {
    load_bridge_config(dir + "/child.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), dir + "/child.yaml");
    EXPECT_EQ(e.line(), 6);
    EXPECT_EQ(e.key(), "serial.devices.keller.echo");
  }
  std::ofstream(dir + "/orphan.yaml") << "extends: nowhere.yaml\n";
  try {
    load_bridge_config(dir + "/orphan.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "extends");
    EXPECT_EQ(e.line(), 1);
  }
}

}  // namespace
}  // namespace lauv::bridge
