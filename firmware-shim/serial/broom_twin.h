// The BROOM brushless motor controller of the LAUV's thruster (broom.md), on LUCL framing:
// answers the baud probe's stray bytes with E1, reports firmware 1.2.0, stores and echoes
// four EEPROM configuration areas, turns ACTUATE set-points (RPM mode on the LAUV) into the
// shaft RPM set-point of the physics and answers with the motor model's voltage, current
// and electrical speed, reports STATE (latched error bits, temperatures, voltages, bridge
// current), and stops the motor when ACTUATE frames stop (the EEPROM actuation watchdog).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "lucl.h"

namespace lauv::shim {

struct BroomParams {
  double reply_latency_s = 0.001;
  double partial_frame_timeout_s = 0.5;
  double boot_time_s = 0.2;  // after power-on and RESET the MCU does not listen
  double firmware_major = 1, firmware_minor = 2, firmware_patch = 0;  // not 1.0.x: modern current scaling
  // Motor and mounting (DUNE's Motor Pole Pairs and Inverted Rotation must match).
  double pole_pairs = 12;
  bool inverted_rotation = true;
  double back_emf_V_per_rpm = 0.0096;     // 12.0 V at 1250 rpm
  double current_per_rpm2_A = 9.6e-7;     // 1.5 A at 1250 rpm (propeller load ~ rpm^2)
  // Supply and electronics.
  double supply_voltage_V = 29.5;
  double internal_resistance_ohm = 0.05;  // battery sag per ampere of bridge current
  double bridge_idle_current_A = 0.05;
  double mcu_supply_voltage_V = 3.3;
  double power_good_min_V = 22.0;         // below: error bit 2, the bridge is switched off
  // Temperatures above the water: steady rises (the housing sits in the sea).
  double mcu_temperature_rise_degC = 10.0;
  double bridge_temperature_rise_degC = 5.0;
  double bridge_heating_degC_per_A = 2.0;
  double motor_heating_degC_per_A = 4.0;
  double thermal_time_constant_s = 120.0;  // first sight of the world starts them at steady state
  double mcu_temperature_max_degC = 85.0;
  // Unit of the EEPROM actuation watchdog byte (30 -> 3 s); 0 in the EEPROM disables it.
  double watchdog_unit_s = 0.1;
  // EEPROM at delivery: the lauv-xplore-1 values DUNE writes, so its check passes at once.
  double eeprom_current_raw_offset = 0, eeprom_actuation_watchdog = 30;
  double eeprom_motor_temp_max_degC = 85, eeprom_motor_temp_hysteresis_degC = 75;
  double eeprom_bridge_temp_max_degC = 100, eeprom_bridge_temp_hysteresis_degC = 50;

  template <class Visitor>
  void visit(Visitor& v) {
    v.number("reply_latency_s", reply_latency_s, 0.0, 0.05, "s", "from the end of a request to the reply");
    v.number("partial_frame_timeout_s", partial_frame_timeout_s, 0.01, 10.0, "s", "an unfinished frame older than this is dropped");
    v.number("boot_time_s", boot_time_s, 0.0, 10.0, "s", "deaf after power-on and RESET");
    v.number("firmware_major", firmware_major, 0, 255, "", "version reply, major");
    v.number("firmware_minor", firmware_minor, 0, 255, "", "version reply, minor (1.0.x selects legacy current scaling)");
    v.number("firmware_patch", firmware_patch, 0, 255, "", "version reply, patch");
    v.number("pole_pairs", pole_pairs, 1, 50, "", "motor pole pairs: electrical rpm = pole_pairs * shaft rpm");
    v.flag("inverted_rotation", inverted_rotation, "positive device speed turns the propeller backwards");
    v.number("back_emf_V_per_rpm", back_emf_V_per_rpm, 1e-4, 0.1, "V/rpm", "motor voltage per shaft rpm");
    v.number("current_per_rpm2_A", current_per_rpm2_A, 0.0, 1e-3, "A/rpm^2", "motor current ~ k rpm^2");
    v.number("supply_voltage_V", supply_voltage_V, 5.0, 60.0, "V", "battery voltage at no load");
    v.number("internal_resistance_ohm", internal_resistance_ohm, 0.0, 5.0, "ohm", "battery sag per ampere");
    v.number("bridge_idle_current_A", bridge_idle_current_A, 0.0, 5.0, "A", "bridge current with the motor at rest");
    v.number("mcu_supply_voltage_V", mcu_supply_voltage_V, 0.0, 6.3, "V", "STATE MCU supply");
    v.number("power_good_min_V", power_good_min_V, 0.0, 60.0, "V", "below: power error, bridge off");
    v.number("mcu_temperature_rise_degC", mcu_temperature_rise_degC, 0.0, 100.0, "degC", "MCU above the water");
    v.number("bridge_temperature_rise_degC", bridge_temperature_rise_degC, 0.0, 100.0, "degC", "bridge above the water at rest");
    v.number("bridge_heating_degC_per_A", bridge_heating_degC_per_A, 0.0, 50.0, "degC/A", "bridge rise per ampere");
    v.number("motor_heating_degC_per_A", motor_heating_degC_per_A, 0.0, 50.0, "degC/A", "winding rise per ampere");
    v.number("thermal_time_constant_s", thermal_time_constant_s, 1.0, 3600.0, "s", "first-order lag of the temperatures");
    v.number("mcu_temperature_max_degC", mcu_temperature_max_degC, 0.0, 127.0, "degC", "above: MCU over-temperature");
    v.number("watchdog_unit_s", watchdog_unit_s, 0.001, 10.0, "s", "unit of the EEPROM actuation watchdog");
    v.number("eeprom_current_raw_offset", eeprom_current_raw_offset, -128, 127, "", "EEPROM general: current offset");
    v.number("eeprom_actuation_watchdog", eeprom_actuation_watchdog, 0, 255, "", "EEPROM general: watchdog (x unit)");
    v.number("eeprom_motor_temp_max_degC", eeprom_motor_temp_max_degC, 0, 255, "degC", "EEPROM general: motor over-temp");
    v.number("eeprom_motor_temp_hysteresis_degC", eeprom_motor_temp_hysteresis_degC, 0, 255, "degC", "EEPROM general: motor re-enable");
    v.number("eeprom_bridge_temp_max_degC", eeprom_bridge_temp_max_degC, 0, 255, "degC", "EEPROM general: bridge over-temp");
    v.number("eeprom_bridge_temp_hysteresis_degC", eeprom_bridge_temp_hysteresis_degC, 0, 255, "degC", "EEPROM general: bridge re-enable");
  }
};

class BroomTwin : public LuclDeviceTwin {
 public:
  // Command codes (host -> device) and the sizes of their fixed replies.
  static constexpr std::uint8_t kCmdState = 0x01, kCmdActuate = 0x02;
  static constexpr std::uint8_t kCmdConfigGeneral = 0x03, kCmdConfigDcyc = 0x04, kCmdConfigIadc = 0x05,
                                kCmdConfigErpm = 0x06;
  static constexpr std::size_t kGeneralConfigSize = 6, kTableConfigSize = 9;
  enum ErrorBit : std::uint8_t {
    kErrorInit = 1u << 0, kErrorI2c = 1u << 1, kErrorPower = 1u << 2, kErrorHall = 1u << 3,
    kErrorRotorLocked = 1u << 4, kErrorMcuTemp = 1u << 5, kErrorBridgeTemp = 1u << 6, kErrorMotorTemp = 1u << 7,
  };
  enum class Mode : std::uint8_t { kNone = 0, kVoltage = 1, kCurrent = 2, kRpm = 3 };

  BroomTwin(const BroomParams& params, EventSink* events);
  int default_baud() const override { return 115200; }
  void reset(double t_s) override;

  // What the firmware holds (tests, logs).
  double shaft_rpm_setpoint() const { return shaft_rpm_setpoint_; }
  bool watchdog_tripped() const { return watchdog_tripped_; }
  std::uint8_t error_bits() const { return latched_errors_ | active_errors_; }
  const std::vector<std::uint8_t>& config_area(std::uint8_t cmd) const;
  // EEPROM content as if written by a bench tool (tests of DUNE's rewrite path).
  void set_config_area(std::uint8_t cmd, std::vector<std::uint8_t> bytes);

 protected:
  void on_frame(const lucl::Frame& frame, double t_s, const DeviceWorld& world) override;
  void on_advance(double t_s, double dt_s, const DeviceWorld& world) override;
  bool listening(double t_s) const override { return t_s >= listening_from_s_ - 1e-12; }
  // Every step: its thermal masses are integrated over each step.
  double own_deadline_s() const override { return -kNoDeadline_s; }

 private:
  // The motor and electronics seen from the firmware's sensors, at the actual shaft speed.
  struct Electrical {
    double bus_V, motor_V, motor_A, bridge_A;
  };
  Electrical electrical(const DeviceWorld& world) const;
  struct Temperatures {
    double mcu_degC, bridge_degC, motor_degC;
  };
  Temperatures steady_temperatures(const DeviceWorld& world) const;
  void update_temperatures(double dt_s, const DeviceWorld& world);
  double rotation_sign() const { return params_.inverted_rotation ? -1.0 : 1.0; }
  bool bridge_enabled() const;
  bool driving() const;  // the bridge powers the motor towards the set-point
  void on_actuate(const lucl::Frame& frame, double t_s, const DeviceWorld& world);
  void on_state(const lucl::Frame& frame, double t_s, const DeviceWorld& world);
  void on_config(const lucl::Frame& frame, double t_s);
  void update_errors(double t_s);
  void apply_setpoint(double t_s);
  double watchdog_timeout_s() const;

  BroomParams params_;
  std::array<std::vector<std::uint8_t>, 4> eeprom_;  // general, DCYC, IADC, ERPM
  double listening_from_s_ = 0.0;
  Mode mode_ = Mode::kNone;
  std::int16_t setpoint_raw_ = 0;  // the 10-bit set-point, device sign
  double shaft_rpm_setpoint_ = 0.0;  // vehicle sign (positive = forward thrust)
  double last_actuate_s_ = -1e9;
  bool watchdog_tripped_ = true;  // no ACTUATE yet
  std::uint8_t active_errors_ = 0;
  std::uint8_t latched_errors_ = 0;
  Temperatures temperatures_{};
  bool temperatures_known_ = false;  // set from the first world seen
};

}  // namespace lauv::shim
