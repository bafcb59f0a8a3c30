// The BROOM thruster motor controller as DUNE's Actuators.Broom drives it (broom.md): the
// baud probe (zero bytes until a 0x2A comes back), VERSION, the four EEPROM configuration
// areas checked and rewritten when they differ, then ACTUATE in RPM mode at 10 Hz (each
// answered with voltage, current and electrical speed) and a STATE request every 2 s.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lucl.h"
#include "run_log.h"
#include "serial_port.h"

namespace lauv::onboard_serial {

struct BroomSettings {
  int pole_pairs = 12;           // DUNE `Motor Pole Pairs` (lauv-xplore-1)
  bool inverted_rotation = true;  // DUNE `Inverted Rotation`
  double max_rotor_rpm = 2500.0;  // DUNE `Maximum Rotor RPM`: u = rpm / this
  std::vector<int> probe_bauds{115200, 57600, 38400, 19200};
  double actuate_period_s = 0.1;  // `Execution Frequency` 10 Hz
  double state_period_s = 2.0;    // `State Sampling Frequency` 0.5 Hz
  double reply_timeout_s = 0.5;   // 10 empty reads 50 ms apart
};

struct BroomActuateReply {
  double t_s = 0.0;  // monotonic
  double motor_voltage_V = 0.0;
  double motor_current_A = 0.0;
  int rpm = 0;  // shaft rpm, positive = forward thrust (DUNE's sign)
};

struct BroomStateReply {
  std::uint8_t error_bits = 0;
  int mcu_temperature_degC = 0, bridge_temperature_degC = 0, motor_temperature_degC = 0;
  double mcu_voltage_V = 0.0, bridge_voltage_V = 0.0, bridge_current_A = 0.0;
};

// ACTUATE payload for a shaft rpm set-point in mode 3 (RPM), exactly as DUNE computes it.
std::array<std::uint8_t, 2> broom_actuate_payload(double rpm, const BroomSettings& settings);

class BroomClient {
 public:
  BroomClient(SerialPort& port, const BroomSettings& settings, RunLog& log);

  void start_up(double timeout_s);  // throws DeviceError when the device never answers
  void set_rpm(double rpm) { rpm_setpoint_ = rpm; }
  void service(double now_s);       // reads replies, sends what is due
  double last_valid_reply_s() const { return last_valid_reply_s_; }
  const std::optional<BroomActuateReply>& last_actuate() const { return last_actuate_; }
  const std::optional<BroomStateReply>& last_state() const { return last_state_; }
  nlohmann::ordered_json counters() const;

 private:
  bool probe_baud(int baud);
  void check_config_area(std::uint8_t command, const std::vector<std::uint8_t>& wanted, double deadline_s);
  void handle(const LuclFrame& frame, double now_s);

  SerialPort& port_;
  BroomSettings settings_;
  RunLog& log_;
  LuclLink link_;
  double rpm_setpoint_ = 0.0;
  std::optional<std::uint8_t> awaiting_;  // the reply code the last request wants
  double await_deadline_s_ = 0.0;
  double next_actuate_s_ = 0.0;
  double next_state_s_ = 0.0;
  double last_valid_reply_s_ = 0.0;
  std::optional<BroomActuateReply> last_actuate_;
  std::optional<BroomStateReply> last_state_;
  std::uint8_t error_mask_ = 0;
  std::uint64_t actuates_ = 0, actuate_replies_ = 0, state_replies_ = 0, timeouts_ = 0, wrong_length_ = 0;
};

}  // namespace lauv::onboard_serial
