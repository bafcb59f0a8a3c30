// Loading world files: the shipped ones, and every error naming the file, the line and the key.
#include "config/world_config.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "config/config_error.h"
#include "test_paths.h"

namespace lauv::bridge {
namespace {

namespace fs = std::filesystem;

std::string world_file(const std::string& name, const std::string& text) {
  const std::string path = (fs::path(::testing::TempDir()) / ("lauv-world-config-" + name + ".yaml")).string();
  std::ofstream(path) << text;
  return path;
}

std::string base() { return test::source_path("config/lauv.yaml"); }

// The ConfigError's text, or "" when the file loads.
std::string load_error(const std::string& path) {
  try {
    load_world_config(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(WorldConfig, TheShippedTwoLauvsWorld) {
  const WorldConfig w = load_world_config(test::source_path("config/worlds/two-lauvs.yaml"));
  ASSERT_EQ(w.vehicles.size(), 2u);
  EXPECT_EQ(w.vehicles[0].name, "alpha");
  EXPECT_EQ(w.vehicles[1].name, "bravo");
  EXPECT_EQ(w.vehicles[0].config.can.interface, "vcan0");
  EXPECT_EQ(w.vehicles[1].config.can.interface, "vcan1");
  EXPECT_EQ(w.vehicles[0].config.simulation.seed, 1u);
  EXPECT_EQ(w.vehicles[1].config.simulation.seed, 2u);
  EXPECT_DOUBLE_EQ(w.vehicles[1].config.simulation.initial.position_ned_m.y(), 200.0);
  // The world's environment on top of each vehicle's own.
  for (const auto& v : w.vehicles) {
    EXPECT_TRUE(v.config.simulation.environment.seabed_enabled);
    EXPECT_DOUBLE_EQ(v.config.simulation.environment.seabed_depth_m, 40.0);
    EXPECT_EQ(v.config.serial.tty_dir, default_runtime_dir() + "/" + v.name + "/tty");
    EXPECT_EQ(v.config.simulation.vehicle.name, "lauv-4fin");
  }
}

TEST(WorldConfig, TheShippedMixedFleetHasASerialVehicle) {
  const WorldConfig w = load_world_config(test::source_path("config/worlds/mixed-fleet.yaml"));
  ASSERT_EQ(w.vehicles.size(), 3u);
  EXPECT_EQ(to_string(w.vehicles[2].config.devices_on), "serial");
  EXPECT_EQ(w.vehicles[2].config.serial.tty_dir, default_runtime_dir() + "/charlie/tty");
}

// The default pty folder is the user's own: $XDG_RUNTIME_DIR/lauv-hil when that folder is
// private, else /tmp/lauv-hil-<uid> (never one folder every user shares).
TEST(WorldConfig, TheDefaultTtyFolderIsPerUser) {
  const std::string dir = (std::filesystem::path(::testing::TempDir()) / "lauv-runtime-dir-test").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const char* saved = std::getenv("XDG_RUNTIME_DIR");
  const std::string saved_text = saved != nullptr ? saved : "";
  const std::string per_uid = "/tmp/lauv-hil-" + std::to_string(::geteuid());
  ::unsetenv("XDG_RUNTIME_DIR");
  EXPECT_EQ(default_runtime_dir(), per_uid);
  EXPECT_EQ(BridgeConfig{}.serial.tty_dir, per_uid + "/tty");
  std::filesystem::permissions(dir, std::filesystem::perms::owner_all);
  ::setenv("XDG_RUNTIME_DIR", dir.c_str(), 1);
  EXPECT_EQ(default_runtime_dir(), dir + "/lauv-hil");
  EXPECT_EQ(BridgeConfig{}.serial.tty_dir, dir + "/lauv-hil/tty");
  std::filesystem::permissions(dir, std::filesystem::perms::all);  // others could write it: not used
  EXPECT_EQ(default_runtime_dir(), per_uid);
  ::setenv("XDG_RUNTIME_DIR", "relative/dir", 1);
  EXPECT_EQ(default_runtime_dir(), per_uid);
  if (saved != nullptr) ::setenv("XDG_RUNTIME_DIR", saved_text.c_str(), 1); else ::unsetenv("XDG_RUNTIME_DIR");
}

TEST(WorldConfig, ErrorsNameTheFileLineAndKey) {
  const std::string two = "vehicles:\n  - name: a\n    extends: " + base() + "\n    can: {interface: vcan0}\n";
  EXPECT_NE(load_error(world_file("dup", two + "  - name: a\n    extends: " + base() + "\n    can: {interface: vcan1}\n"))
                .find("dup.yaml:5: 'name': two vehicles are named 'a'"),
            std::string::npos);
  EXPECT_NE(load_error(world_file("bus", two + "  - name: b\n    extends: " + base() + "\n    can: {interface: vcan0}\n"))
                .find("vehicles 'a' and 'b' are both on vcan0"),
            std::string::npos);
  EXPECT_NE(load_error(world_file("badname", "vehicles:\n  - name: a/b\n    extends: " + base() + "\n")).find("badname.yaml:2: 'name'"),
            std::string::npos);
  EXPECT_NE(load_error(world_file("noname", "vehicles:\n  - extends: " + base() + "\n")).find("every vehicle has a name"),
            std::string::npos);
  EXPECT_NE(load_error(world_file("novehicles", "environment: {seabed_enabled: true}\n")).find("'vehicles'"), std::string::npos);
  EXPECT_NE(load_error(world_file("unknown", "vehicle:\n  - name: a\n")).find("unknown.yaml:1: 'vehicle': unknown key"), std::string::npos);
  // A key of the vehicle config is checked as in a config file, at its line in the world file.
  EXPECT_NE(load_error(world_file("key", "vehicles:\n  - name: a\n    extends: " + base() + "\n    simulation: {step_z: 0.01}\n"))
                .find("key.yaml:4"),
            std::string::npos);
  // Other water, another step: one world has one of each.
  EXPECT_NE(load_error(world_file("water", two + "  - name: b\n    extends: " + base() +
                                              "\n    can: {interface: vcan1}\n    environment: {sound_speed_m_s: 1480.0}\n"))
                .find("vehicle 'b' is in other water than 'a' (sound_speed_m_s differs)"),
            std::string::npos);
  EXPECT_NE(load_error(world_file("step", two + "  - name: b\n    extends: " + base() +
                                             "\n    can: {interface: vcan1}\n    simulation: {step_s: 0.005}\n"))
                .find("one world has one step"),
            std::string::npos);
  // Two modems with one address: a ping could not say which vehicle it is for.
  const std::string serial = test::source_path("config/lauv-serial.yaml");
  const auto modem = [&](const std::string& name, int address) {
    return "  - name: " + name + "\n    extends: " + serial + "\n    serial: {tty_dir: /tmp/lauv-world-config-" + name +
           ", devices: {umodem: {address: " + std::to_string(address) + "}}}\n";
  };
  EXPECT_EQ(load_error(world_file("modems", "vehicles:\n" + modem("a", 3) + modem("b", 4))), "");
  EXPECT_NE(load_error(world_file("modem", "vehicles:\n" + modem("a", 3) + modem("b", 3)))
                .find("modem.yaml:5: 'serial.devices.umodem.address': vehicles 'a' and 'b' both have umodem address 3"),
            std::string::npos);
  EXPECT_NE(load_error(world_file("missing", "vehicles:\n  - name: a\n    extends: no-such.yaml\n")).find("no such file"), std::string::npos);
}

}  // namespace
}  // namespace lauv::bridge
