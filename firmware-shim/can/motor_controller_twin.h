// The thruster's motor controller: RPM set-point with enable, clamped to the motor's limit,
// a command watchdog that ramps the motor to zero, and a 10 Hz status from the motor model.
#pragma once

#include "can_twin.h"

namespace lauv::shim {

struct MotorControllerParams {
  DeviceCommonParams common;
  double watchdog_timeout_s = 0.5;
  double max_rpm = 2500.0;
  double supply_voltage_V = 29.5;
  double internal_resistance_ohm = 0.15;
  double current_per_rpm2_A = 9.6e-7;  // about 1.5 A at 1250 rpm
  double idle_current_A = 0.05;
  double heating_degC_per_A = 4.0;     // steady winding temperature rise above the water

  template <class Visitor>
  void visit(Visitor& v) {
    common.visit(v);
    v.number("watchdog_timeout_s", watchdog_timeout_s, 0.01, 60.0, "s", "no thruster command this long: motor to zero");
    v.number("max_rpm", max_rpm, 1.0, 4000.0, "rpm", "set-points beyond this are clamped (FaultSetpointClamped)");
    v.number("supply_voltage_V", supply_voltage_V, 5.0, 40.0, "V", "battery voltage at no load");
    v.number("internal_resistance_ohm", internal_resistance_ohm, 0.0, 5.0, "ohm", "battery sag per ampere");
    v.number("current_per_rpm2_A", current_per_rpm2_A, 0.0, 1e-3, "A/rpm^2", "motor current ~ k rpm^2");
    v.number("idle_current_A", idle_current_A, 0.0, 5.0, "A", "controller's own draw");
    v.number("heating_degC_per_A", heating_degC_per_A, 0.0, 50.0, "degC/A", "temperature rise per ampere");
  }
};

class MotorControllerTwin : public CanDeviceTwin {
 public:
  MotorControllerTwin(const can::Database& dbc, const MotorControllerParams& params, std::uint64_t seed, EventSink* events);
  bool watchdog_tripped() const { return watchdog_tripped_; }
  double commanded_rpm() const { return commanded_rpm_; }

 protected:
  void on_command(const can::MessageDef& m, const can::CanFrame& frame, double t_s, const DeviceWorld& world) override;
  void fill_periodic(const Periodic& p, double t_send_s, const DeviceWorld& world, can::CanFrame& frame) override;
  void on_due(double t_s, double t_until_s, const DeviceWorld& world, TwinOutput& out) override;
  // The watchdog's expiry (it trips at the first look after it); once tripped it holds the
  // motor at zero at every look, as the firmware's loop does.
  double own_deadline_s() const override {
    return watchdog_tripped_ ? -kNoDeadline_s : last_command_s_ + params_.watchdog_timeout_s;
  }
  void on_reset(double t_s) override;

 private:
  MotorControllerParams params_;
  const can::MessageDef& command_;
  const can::MessageDef& status_;
  double last_command_s_ = -1e9;
  double commanded_rpm_ = 0.0;
  bool enabled_ = false;
  bool clamped_ = false;
  bool watchdog_tripped_ = true;  // no command yet
};

}  // namespace lauv::shim
