// Drives CAN twins in virtual time with nothing but frames: a world to sample, a sink that
// records what the twins send and when.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "can_twin.h"
#include "dbc.h"
#include "e2e.h"
#include "test_paths.h"
#include "vehicle_fixture.h"

namespace lauv::test {

struct SentFrame {
  can::CanFrame frame;
  double t_s;
};

class RecordingSink : public shim::TwinOutput, public shim::EventSink {
 public:
  void send(const can::CanFrame& frame, double t_send_s) override { frames.push_back({frame, t_send_s}); }
  void event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) override {
    events.push_back(fmt::format("{:.3f} {} {} {}", t_s, device, kind, detail));
  }
  void measured(double, const std::string& device, const char* quantity, double value) override {
    measurements[device + "/" + quantity] = value;  // the latest
  }
  std::map<std::string, double> measurements;
  std::vector<SentFrame> of(const can::MessageDef& m) const {
    std::vector<SentFrame> out;
    for (const auto& f : frames)
      if (f.frame.id == m.id) out.push_back(f);
    return out;
  }
  bool has_event(const std::string& kind) const {
    for (const auto& e : events)
      if (e.find(" " + kind + " ") != std::string::npos || e.ends_with(" " + kind + " ")) return true;
    return false;
  }
  // The twin's set-point changes land here (a TwinWorld's), as the bridge applies them.
  void set_setpoints(const shim::SetpointChange& change, double) override {
    if (setpoints != nullptr) shim::apply(change, *setpoints);
  }
  std::vector<SentFrame> frames;
  std::vector<std::string> events;
  sim::ActuatorSetpoints* setpoints = nullptr;
};

struct TwinWorld {
  sim::VehicleState truth;
  sim::ActuatorState actuators;
  sim::ActuatorSetpoints setpoints;
  sim::EnvironmentParams environment = lauv_4fin().environment;
  TwinWorld() {
    truth.position_ned_m = sim::Vector3(0, 0, 5);
    actuators.fin_angles_rad.assign(4, 0.0);
    setpoints.fin_angles_rad.assign(4, 0.0);
  }
  shim::DeviceWorld view() { return {truth, actuators, setpoints, environment}; }
};

inline const can::Database& lauv_dbc() {
  static const can::Database dbc = can::Database::load_file(source_path("can-defs/lauv.dbc"));
  return dbc;
}

// Runs a twin from t_from to t_to on the bridge's step grid of dt: at each step what is due
// before the next one (as the bridge does).
inline void run_twin(shim::CanDeviceTwin& twin, TwinWorld& world, RecordingSink& sink, double t_from, double t_to,
                     double dt = 0.01) {
  sink.setpoints = &world.setpoints;
  twin.set_setpoint_output(&sink);
  for (double t = t_from; t < t_to - 1e-9; t += dt) {
    world.truth.time_s = t;
    shim::DeviceWorld w = world.view();
    if (twin.next_deadline_s() < t + dt) twin.run_due(t, t + dt, w, sink);
  }
}

// A command frame as the on-board computer would send it.
inline can::CanFrame command(const std::string& message, std::initializer_list<std::pair<const char*, double>> values,
                             std::uint8_t counter) {
  const can::MessageDef& m = lauv_dbc().message(message);
  can::CanFrame f = can::make_frame(m);
  for (const auto& [name, value] : values) can::encode(m.signal(name), value, f.data.data());
  can::seal(m, f, counter);
  return f;
}

inline double signal_of(const SentFrame& f, const std::string& message, const std::string& signal) {
  return can::decode(lauv_dbc().message(message).signal(signal), f.frame.data.data());
}

}  // namespace lauv::test
