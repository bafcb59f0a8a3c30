// libFuzzer: a scenario file (config/scenarios/*.yaml) through the loader, then each fault
// added to a fault engine that runs a few steps; and the text as a `when` condition.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>
#include <string>

#include "config/config_error.h"
#include "faults/condition.h"
#include "faults/fault_engine.h"
#include "faults/scenario_loader.h"
#include "logging/fault_mark_log.h"
#include "logging/run_logs.h"
#include "vehicle_simulation.h"
#include "config/bridge_config.h"

namespace {

using namespace lauv;

struct World {
  bridge::BridgeConfig config = bridge::load_bridge_config(LAUV_SOURCE_DIR "/config/lauv.yaml");
  can::Database dbc = can::Database::load_file(LAUV_SOURCE_DIR "/can-defs/lauv.dbc");
  sim::VehicleSimulation simulation{config.simulation.vehicle, config.simulation.environment, config.simulation.step_s};
  std::string folder = "/dev/shm/lauv-fuzz-scenario-" + std::to_string(::getpid());
  std::string path = folder + "/scenario.yaml";
  std::unique_ptr<bridge::RunLogs> logs;
  std::unique_ptr<bridge::FaultMarkLog> marks;
  long runs = 0;
  World() {
    simulation.reset(config.simulation.initial);
    std::filesystem::create_directories(folder);
  }
  void fresh_logs_now_and_then() {
    if (runs++ % 4096 != 0) return;
    marks.reset();
    logs = std::make_unique<bridge::RunLogs>(folder);
    marks = std::make_unique<bridge::FaultMarkLog>(folder + "/faults.log");
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static World world;
  world.fresh_logs_now_and_then();
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const bridge::Condition condition = bridge::Condition::parse(text);
    (void)condition.holds(world.simulation.state());
  } catch (const std::invalid_argument&) {
  }
  std::ofstream(world.path, std::ios::binary | std::ios::trunc) << text;
  bridge::Scenario scenario;
  try {
    scenario = bridge::load_scenario_file(world.path, world.dbc);
  } catch (const bridge::ConfigError&) {
    return 0;
  }
  bridge::FaultRunInfo info;
  info.can_interface = "vcan0";
  info.can_devices = {"can/mcu", "can/scu", "can/ahrs", "can/depth", "can/lbl", "can/gps"};  // device-registry ids
  info.can_nodes = {"MCU", "SCU", "AHRS", "DEPTH", "LBL", "GPS"};
  info.serial_devices = {"serial/broom", "serial/scrtv4", "serial/keller", "serial/ahrs", "serial/umodem", "serial/gps"};
  info.error_reply_devices = {"serial/keller", "serial/broom"};
  info.fin_count = world.config.simulation.vehicle.tail.fins.size();
  bridge::FaultEngine engine(world.dbc, 1, info, *world.logs, *world.marks);
  for (const auto& fault : scenario.faults) {
    try {
      engine.add(fault, 0.0);
    } catch (const std::invalid_argument&) {
    }
  }
  sim::VehicleSimulation& simulation = world.simulation;  // physics faults act on it: back to the start each time
  simulation.reset(world.config.simulation.initial);
  std::vector<bridge::FaultedFrame> frames;
  std::vector<bridge::ByteChunk> chunks;
  const can::CanFrame frame = can::make_frame(world.dbc.messages().front());
  for (int step = 0; step < 20; ++step) {
    const double t = step * 0.05;
    engine.update(t, 1.7e9 + t, simulation.state(), simulation);
    frames.clear();
    engine.can_out(frame, t, 1.7e9 + t, frames);
    engine.can_injections(t, t + 0.05, frames);
    chunks.clear();
    engine.serial_injections("keller", t, t + 0.05, true, chunks);
    (void)engine.take_reboots();
  }
  return 0;
}
