#include "motor_controller_twin.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "sensor_models.h"

namespace lauv::shim {

MotorControllerTwin::MotorControllerTwin(const can::Database& dbc, const MotorControllerParams& params,
                                         std::uint64_t seed, EventSink* events)
    : CanDeviceTwin("motor_controller", "MCU", dbc, params.common, seed, events),
      params_(params),
      command_(dbc.message("OBC_ThrusterCmd")),
      status_(dbc.message("MCU_ThrusterStatus")) {
  add_periodic(status_.name);
}

void MotorControllerTwin::on_reset(double) {
  last_command_s_ = -1e9;
  commanded_rpm_ = 0.0;
  enabled_ = false;
  clamped_ = false;
  watchdog_tripped_ = true;
}

void MotorControllerTwin::on_command(const can::MessageDef& m, const can::CanFrame& frame, double t_s, const DeviceWorld&) {
  if (&m != &command_) return;
  const double wanted = can::decode(m.signal("RpmSetpoint"), frame.data.data());
  enabled_ = can::decode(m.signal("Enable"), frame.data.data()) > 0.5;
  const double clamped = std::clamp(wanted, -params_.max_rpm, params_.max_rpm);
  if ((clamped != wanted) != clamped_)
    log_event(t_s, clamped != wanted ? "setpoint_clamped" : "setpoint_in_range", fmt::format("{:.0f} rpm", wanted));
  clamped_ = clamped != wanted;
  commanded_rpm_ = clamped;
  last_command_s_ = t_s;
  if (watchdog_tripped_) log_event(t_s, "watchdog_cleared", "thruster commands arriving");
  watchdog_tripped_ = false;
  command_setpoints(SetpointChange::rpm(enabled_ ? commanded_rpm_ : 0.0), t_s);
}

void MotorControllerTwin::on_due(double t_s, double, const DeviceWorld&, TwinOutput&) {
  if (!watchdog_tripped_ && t_s - last_command_s_ > params_.watchdog_timeout_s) {
    watchdog_tripped_ = true;
    log_event(t_s, "watchdog", fmt::format("no thruster command for {:.3f} s: motor to zero", t_s - last_command_s_));
  }
  if (watchdog_tripped_) command_setpoints(SetpointChange::rpm(0.0), t_s);  // the motor model ramps it down
}

void MotorControllerTwin::fill_periodic(const Periodic&, double, const DeviceWorld& world, can::CanFrame& frame) {
  const double rpm = world.actuators.propeller_rpm;
  const double current_A = params_.idle_current_A + params_.current_per_rpm2_A * rpm * rpm;
  const double voltage_V = params_.supply_voltage_V - params_.internal_resistance_ohm * current_A;
  const double water_degC = sim::water_temperature_degC(world.environment, world.truth.depth_m());
  auto* d = frame.data.data();
  can::encode(status_.signal("ActualRpm"), std::round(rpm), d);
  can::encode(status_.signal("Current"), current_A, d);
  can::encode(status_.signal("BusVoltage"), voltage_V, d);
  can::encode(status_.signal("Temperature"), water_degC + params_.heating_degC_per_A * current_A, d);
  can::encode(status_.signal("FaultWatchdog"), watchdog_tripped_ ? 1 : 0, d);
  can::encode(status_.signal("FaultSetpointClamped"), clamped_ ? 1 : 0, d);
  can::encode(status_.signal("FaultDisabled"), enabled_ ? 0 : 1, d);
  can::encode(status_.signal("FaultOvertemp"), 0, d);
}

}  // namespace lauv::shim
