// The device registry: every twin once, unique ids, short names that can only be ambiguous
// across buses, today's seed streams, config paths that are the keys users have, and the
// resolution rule for the names users give (fault targets, ctl).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "can_twin.h"
#include "config/bridge_config.h"
#include "dbc.h"
#include "devices/device_registry.h"
#include "random.h"
#include "runtime/serial_devices.h"
#include "sensor_twins.h"
#include "serial_twin.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

using bridge::device_registry;
using bridge::DeviceBus;
using bridge::DeviceEntry;

const can::Database& lauv_dbc() {
  static const can::Database dbc = can::Database::load_file(source_path("can-defs/lauv.dbc"));
  return dbc;
}

std::string resolve_error(const std::string& name, const std::vector<std::string>& wired) {
  try {
    bridge::resolve_device_name(name, wired);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(DeviceRegistry, EveryTwinIsRegisteredOnceUnderItsId) {
  std::vector<std::string> ids;
  for (const auto& e : device_registry()) ids.push_back(e.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"can/mcu", "can/scu", "can/ahrs", "can/depth", "can/lbl", "can/gps", "serial/broom",
                                           "serial/scrtv4", "serial/keller", "serial/ahrs", "serial/umodem", "serial/gps"}));
  // Each entry builds its twin, and the twin it builds maps back to that entry alone.
  const bridge::BridgeConfig config;
  std::set<std::pair<DeviceBus, std::string>> twins;
  for (const auto& e : device_registry()) {
    EXPECT_EQ(e.id, std::string(bridge::to_string(e.bus)) + "/" + e.key);
    if (e.bus == DeviceBus::kCan) {
      ASSERT_NE(e.build.can, nullptr) << e.id;
      EXPECT_EQ(e.build.serial, nullptr) << e.id;
      const auto twin = e.make_can(lauv_dbc(), config, e.seed_for(1), nullptr);
      EXPECT_EQ(twin->name(), e.twin_name);
      EXPECT_EQ(twin->node(), e.dbc_node) << e.id;
      EXPECT_EQ(&bridge::can_device_id(*twin), &e.id);
      EXPECT_TRUE(twins.insert({e.bus, twin->name()}).second) << e.id;
    } else {
      ASSERT_NE(e.build.serial, nullptr) << e.id;
      EXPECT_EQ(e.build.can, nullptr) << e.id;
      const auto twin = e.make_serial(config, e.seed_for(1), nullptr);
      EXPECT_EQ(twin->name(), e.twin_name);
      EXPECT_EQ(twin->default_baud(), e.default_baud) << e.id;  // the registry's (baud: 0) and the twin's own agree
      // The config's default is the real device's out of the box, but for the GPS: the
      // on-board example config (gps-lc2m.ini) runs it at 57600, the spec's twin default is 19200.
      EXPECT_EQ(e.serial_wiring(config).baud, e.key == "gps" ? 57600 : e.default_baud) << e.id;
      EXPECT_EQ(&bridge::serial_device_id(*twin), &e.id);
      EXPECT_TRUE(e.dbc_node.empty()) << e.id;
      EXPECT_TRUE(twins.insert({e.bus, twin->name()}).second) << e.id;
    }
  }
  EXPECT_EQ(twins.size(), device_registry().size());
  // The serial factory's names are the registry's serial keys (the fuzz targets use them).
  EXPECT_EQ(bridge::serial_twin_names(), (std::vector<std::string>{"broom", "scrtv4", "keller", "ahrs", "umodem", "gps"}));
  EXPECT_EQ(bridge::find_device("serial/umodem")->twin_name, "micromodem");
  EXPECT_EQ(bridge::find_device("umodem"), nullptr);  // find_device takes ids only
}

TEST(DeviceRegistry, IdsAndConfigPathsAreUnique) {
  std::set<std::string> ids, paths;
  for (const auto& e : device_registry()) {
    EXPECT_TRUE(ids.insert(e.id).second) << e.id;
    EXPECT_TRUE(paths.insert(e.config_path).second) << e.config_path;
  }
}

TEST(DeviceRegistry, ShortNamesAreAmbiguousOnlyAcrossBuses) {
  std::map<std::string, std::vector<const DeviceEntry*>> owners;
  for (const auto& e : device_registry()) {
    EXPECT_TRUE(e.answers_to(e.key)) << e.id;
    for (const auto& name : e.short_names) {
      EXPECT_EQ(name.find('/'), std::string::npos) << e.id << ": a short name is never an id";
      owners[name].push_back(&e);
    }
  }
  std::set<std::string> shared;
  for (const auto& [name, entries] : owners) {
    if (entries.size() < 2) continue;
    shared.insert(name);
    ASSERT_EQ(entries.size(), 2u) << name;
    EXPECT_NE(entries[0]->bus, entries[1]->bus) << name << " names two devices on one bus";
  }
  // The only names that need the wiring to decide; each new one must be a deliberate choice.
  EXPECT_EQ(shared, (std::set<std::string>{"ahrs", "gps"}));
}

TEST(DeviceRegistry, SeedStreamsAreTodaysNames) {
  // Renaming a stream would change every same-seed run's logs.
  const std::map<std::string, std::string> expected = {
      {"can/mcu", "mcu"},          {"can/scu", "scu"},     {"can/ahrs", "ahrs"},        {"can/depth", "depth"},
      {"can/lbl", "lbl"},          {"can/gps", "gps"},     {"serial/broom", ""},        {"serial/scrtv4", "scrtv4"},
      {"serial/keller", "keller"}, {"serial/ahrs", "gx3"}, {"serial/umodem", "umodem"}, {"serial/gps", "gps-serial"}};
  ASSERT_EQ(expected.size(), device_registry().size());
  for (const auto& e : device_registry()) {
    EXPECT_EQ(e.seed_stream, expected.at(e.id)) << e.id;
    if (!e.seed_stream.empty()) {
      EXPECT_EQ(e.seed_for(7), sim::derive_seed(7, e.seed_stream)) << e.id;
    }
  }
}

TEST(DeviceRegistry, ConfigPathsAreTheKeysUsersHave) {
  const std::map<std::string, std::string> expected = {{"can/mcu", "can.devices.motor_controller"},
                                                       {"can/scu", "can.devices.servo_controller"},
                                                       {"can/ahrs", "can.devices.ahrs"},
                                                       {"can/depth", "can.devices.depth_sensor"},
                                                       {"can/lbl", "can.devices.lbl_modem"},
                                                       {"can/gps", "can.devices.gps"},
                                                       {"serial/broom", "serial.devices.broom"},
                                                       {"serial/scrtv4", "serial.devices.scrtv4"},
                                                       {"serial/keller", "serial.devices.keller"},
                                                       {"serial/ahrs", "serial.devices.ahrs"},
                                                       {"serial/umodem", "serial.devices.umodem"},
                                                       {"serial/gps", "serial.devices.gps"}};
  for (const auto& e : device_registry()) {
    EXPECT_EQ(e.config_path, expected.at(e.id));
    // The path is a key of the bridge schema, and its `enabled` is what the entry reads.
    const auto config = bridge::load_bridge_config(source_path("config/lauv.yaml"), {{e.config_path + ".enabled", "false"}});
    EXPECT_FALSE(e.enabled(config)) << e.id;
    for (const auto& other : device_registry()) {
      if (&other != &e) {
        EXPECT_TRUE(other.enabled(config)) << e.config_path << " switched off " << other.id;
      }
    }
  }
}

TEST(DeviceRegistry, WiredDevicesFollowDevicesOnAndEnabled) {
  auto ids_of = [](const bridge::BridgeConfig& c) {
    std::vector<std::string> ids;
    for (const auto* e : bridge::wired_devices(c)) ids.push_back(e->id);
    return ids;
  };
  bridge::BridgeConfig c;
  c.devices_on = bridge::DevicesOn::kCan;
  EXPECT_EQ(ids_of(c).size(), 6u);
  c.devices_on = bridge::DevicesOn::kSerial;
  c.devices.link("serial/keller").enabled = false;
  EXPECT_EQ(ids_of(c), (std::vector<std::string>{"serial/broom", "serial/scrtv4", "serial/ahrs", "serial/umodem", "serial/gps"}));
  c.devices_on = bridge::DevicesOn::kBoth;
  c.devices.params<shim::SensorDeviceParams>("can/gps").common.enabled = false;
  const auto both = ids_of(c);
  EXPECT_EQ(both.size(), 10u);
  EXPECT_EQ(std::count(both.begin(), both.end(), "can/gps"), 0);
}

TEST(DeviceRegistry, NamesResolveToOneWiredDeviceOrAreRefusedListingTheCandidates) {
  const std::vector<std::string> both = {"can/mcu", "can/ahrs", "can/gps", "serial/keller", "serial/ahrs", "serial/umodem"};
  EXPECT_EQ(bridge::resolve_device_name("serial/ahrs", both), "serial/ahrs");
  EXPECT_EQ(bridge::resolve_device_name("can/ahrs", both), "can/ahrs");
  EXPECT_EQ(bridge::resolve_device_name("gps", both), "can/gps");  // the serial GPS is not wired
  EXPECT_EQ(bridge::resolve_device_name("MCU", both), "can/mcu");
  EXPECT_EQ(bridge::resolve_device_name("motor_controller", both), "can/mcu");
  EXPECT_EQ(bridge::resolve_device_name("micromodem", both), "serial/umodem");
  EXPECT_EQ(bridge::resolve_device_name("umodem", both), "serial/umodem");
  EXPECT_EQ(resolve_error("ahrs", both), "device 'ahrs' is ambiguous: it names can/ahrs, serial/ahrs in this run; give the id");
  EXPECT_EQ(resolve_error("sonar", both),
            "this run has no device 'sonar' (it has: can/mcu, can/ahrs, can/gps, serial/keller, serial/ahrs, serial/umodem)");
  EXPECT_EQ(resolve_error("serial/gps", both),
            "this run has no device 'serial/gps': serial/gps is not wired in this run (it has: can/mcu, can/ahrs, can/gps, "
            "serial/keller, serial/ahrs, serial/umodem)");
  EXPECT_EQ(resolve_error("depth", {"can/mcu"}),
            "this run has no device 'depth': can/depth is not wired in this run (it has: can/mcu)");
  // A serial link name picks among the serial devices only: `ahrs` is the GX3's line.
  EXPECT_EQ(bridge::resolve_serial_device_name("ahrs", both), "serial/ahrs");
  EXPECT_THROW(bridge::resolve_serial_device_name("mcu", both), std::invalid_argument);
}

}  // namespace
}  // namespace lauv::test
