// A FaultEngine on a real simulation in virtual time, with the events and marks it writes.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "faults/fault_engine.h"
#include "faults/scenario_loader.h"
#include "test_paths.h"
#include "vehicle_fixture.h"

namespace lauv::test {

inline const can::Database& fault_dbc() {
  static const can::Database dbc = can::Database::load_file(source_path("can-defs/lauv.dbc"));
  return dbc;
}

struct EventRecorder : shim::EventSink {
  void event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) override {
    lines.push_back(std::to_string(t_s) + " " + device + " " + kind + " " + detail);
  }
  int count(const std::string& kind) const {
    int n = 0;
    for (const auto& l : lines) n += l.find(" " + kind + " ") != std::string::npos ? 1 : 0;
    return n;
  }
  std::vector<std::string> lines;
};

struct FaultBench {
  explicit FaultBench(const std::string& name)
      : folder(std::filesystem::temp_directory_path() / ("lauv-faults-" + name)),
        marks((std::filesystem::create_directories(folder), (folder / "faults.log").string())),
        simulation(lauv_4fin().vehicle, lauv_4fin().environment, 0.01),
        engine(fault_dbc(), 42, run_info(), events, marks) {
    simulation.reset({});
  }
  static bridge::FaultRunInfo run_info() {
    bridge::FaultRunInfo info;
    info.can_interface = "vcan0";
    // By device-registry id, as the runner lists them (targets name them by id or short name).
    info.can_devices = {"can/mcu", "can/scu", "can/ahrs", "can/depth", "can/lbl", "can/gps"};
    info.can_nodes = {"MCU", "SCU", "AHRS", "DEPTH", "LBL", "GPS"};
    info.serial_devices = {"serial/keller", "serial/broom"};
    info.serial_baud = {{"serial/keller", 9600}, {"serial/broom", 115200}};
    info.fin_count = 4;
    return info;
  }
  int add(const std::string& yaml, double t_s = 0.0) {
    return engine.add(bridge::parse_fault(YAML::Load(yaml), "test", fault_dbc()), t_s);
  }
  void update(double t_s) { engine.update(t_s, 1.0e9 + t_s, simulation.state(), simulation); }
  // One step of the simulation with the faults' inputs of the last update, in the
  // environment's water, as the runner steps a vehicle.
  void step(const sim::ActuatorSetpoints& setpoints) {
    simulation.step(bridge::step_inputs(engine.physics_inputs(), lauv_4fin().environment.current_ned_m_s, setpoints, {}));
  }
  can::CanFrame frame(const std::string& message, std::uint8_t counter = 0) const {
    const auto& m = fault_dbc().message(message);
    can::CanFrame f = can::make_frame(m);
    f.data[0] = 0x11;
    can::seal(m, f, counter);
    return f;
  }

  std::filesystem::path folder;
  EventRecorder events;
  bridge::FaultMarkLog marks;
  sim::VehicleSimulation simulation;
  bridge::FaultEngine engine;
};

}  // namespace lauv::test
