// What every device twin is, on either bus: a name, one health state machine (DUNE's
// booting -> normal -> error -> failure, the same states for CAN and serial devices), its
// events, its own timers as one deadline, and one output port for what it decides (frames or
// bytes at their times, set-point changes). A twin never writes the world it is shown; it
// says what it changes here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "acoustic_node.h"
#include "actuator_dynamics.h"
#include "can_frame.h"

namespace lauv::shim {

enum class DeviceHealth : std::uint8_t { kBooting, kNormal, kError, kFailure };

inline const char* to_string(DeviceHealth h) {
  switch (h) {
    case DeviceHealth::kBooting: return "booting";
    case DeviceHealth::kNormal: return "normal";
    case DeviceHealth::kError: return "error";
    case DeviceHealth::kFailure: return "failure";
  }
  return "?";
}

// Things worth a line in the events log (boot, watchdog, clamps, bad frames).
class EventSink {
 public:
  virtual ~EventSink() = default;
  virtual void event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) = 0;
  // A reading the device put on the wire (quantity: depth_m, roll_deg, pitch_deg, heading_deg),
  // in the units the on-board side reads it in: for a live view beside the truth; not logged.
  virtual void measured(double /*t_s*/, const std::string& /*device*/, const char* /*quantity*/, double /*value*/) {}
};

// A change of the actuator set-points a twin commands, from its time on: only what it names.
struct SetpointChange {
  std::optional<double> propeller_rpm;
  std::optional<std::vector<double>> fin_angles_rad;
  static SetpointChange rpm(double propeller_rpm) { return {propeller_rpm, std::nullopt}; }
  static SetpointChange fins(std::vector<double> fin_angles_rad) { return {std::nullopt, std::move(fin_angles_rad)}; }
};

inline void apply(const SetpointChange& change, sim::ActuatorSetpoints& setpoints) {
  if (change.propeller_rpm) setpoints.propeller_rpm = *change.propeller_rpm;
  if (change.fin_angles_rad) setpoints.fin_angles_rad = *change.fin_angles_rad;
}

// Where a twin's timed outputs go (the bridge's runtimes, a test's recorder). Each call is
// one output at the virtual time it takes effect or starts leaving the device.
class TwinOutput {
 public:
  virtual ~TwinOutput() = default;
  // A CAN frame leaving the device at t_send_s.
  virtual void send(const can::CanFrame& /*frame*/, double /*t_send_s*/) {}
  // Serial bytes the device starts sending at t_send_s (the link paces them).
  virtual void write(const std::uint8_t* /*data*/, std::size_t /*n*/, double /*t_send_s*/) {}
  void write(const std::vector<std::uint8_t>& bytes, double t_send_s) { write(bytes.data(), bytes.size(), t_send_s); }
  // Bytes the line returns by itself (a transceiver's local echo): on the same wire, but not
  // the device's, so device faults leave them alone.
  virtual void write_line_echo(const std::uint8_t* data, std::size_t n, double t_send_s) { write(data, n, t_send_s); }
  // The set-points the device commands from t_s on.
  virtual void set_setpoints(const SetpointChange& /*change*/, double /*t_s*/) {}
};

class DeviceTwin {
 public:
  virtual ~DeviceTwin() = default;
  const std::string& name() const { return name_; }
  virtual DeviceHealth health() const = 0;
  // The earliest virtual time the twin's own timers (periodic frames, boot, watchdogs, replies
  // it holds) need it; kNoDeadline_s: none until an input comes.
  virtual double next_deadline_s() const = 0;
  static constexpr double kNoDeadline_s = std::numeric_limits<double>::infinity();
  // Where the set-point changes go (they change the vehicle from their time on, whether they
  // come from a command or from the twin's own timers). Without one they go nowhere.
  void set_setpoint_output(TwinOutput* out) { setpoint_output_ = out; }
  // The twin's acoustic side in a world of several vehicles (nullptr: it has none).
  virtual AcousticNode* acoustic_node() { return nullptr; }

 protected:
  DeviceTwin(std::string name, EventSink* events) : name_(std::move(name)), events_(events) {}
  void log_event(double t_s, const std::string& kind, const std::string& detail) {
    if (events_ != nullptr) events_->event(t_s, name_, kind, detail);
  }
  void report_measurement(double t_s, const char* quantity, double value) {
    if (events_ != nullptr) events_->measured(t_s, name_, quantity, value);
  }
  void command_setpoints(const SetpointChange& change, double t_s) {
    if (setpoint_output_ != nullptr) setpoint_output_->set_setpoints(change, t_s);
  }

 private:
  std::string name_;
  EventSink* events_;
  TwinOutput* setpoint_output_ = nullptr;
};

}  // namespace lauv::shim
