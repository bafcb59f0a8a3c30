// The SCRTv4 four-channel servo controller of the LAUV's fins (scrtv4.md), on LUCL framing:
// answers CHECK_FUSES, PARAMS_CON (demand resolution R) and PARAMS_EFF (excursion limits),
// moves the fins on SERVO_SET (servo 0..3, demand 0..R, accepted at any time), and once
// enabled streams 48-byte STATE frames (positions from the physics' fins, currents) at the
// requested rate. Servo i is fin i of the physics model (lower, port, starboard, upper);
// a mirrored servo's device angle is the negative of DUNE's (and the model's) fin angle.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "lucl.h"
#include "random.h"

namespace lauv::shim {

struct Scrtv4Params {
  double reply_latency_s = 0.001;
  double partial_frame_timeout_s = 0.5;
  double boot_time_s = 0.2;  // after power-on the MCU does not listen
  double initial_state_rate_Hz = 0;  // STATE stream at power-on (DUNE enables it at start-up)
  double state_timer_jitter_s = 0.0002;
  // PARAMS_CON.
  double pwm_frequency_Hz = 50;
  double pwm_period_ticks = 20000;
  double demand_resolution = 200;  // R: demand steps across the full travel
  // PARAMS_EFF (DUNE divides by E- + E+: both must be non-zero).
  double pulse_width_increment_ticks = 1;
  double min_pulse_width_ticks = 1100;
  double max_pulse_width_ticks = 1900;
  std::array<double, 4> excursion_min_deg{40, 40, 40, 40};  // E-: centre to minimum stop (magnitude)
  std::array<double, 4> excursion_max_deg{40, 40, 40, 40};  // E+: centre to maximum stop
  // Mounting: DUNE's Servo Directions -1, +1, -1, +1 (servos 0 and 2 mirrored).
  std::array<bool, 4> mirrored{true, false, true, false};
  // Current model: holding current grows with the deflection.
  double idle_current_mA = 120;
  double current_per_deg_mA = 6;
  double current_noise_mA = 3;
  bool fuses_ok = true;

  template <class Visitor>
  void visit(Visitor& v) {
    v.number("reply_latency_s", reply_latency_s, 0.0, 0.05, "s", "from the end of a request to the reply");
    v.number("partial_frame_timeout_s", partial_frame_timeout_s, 0.01, 10.0, "s", "an unfinished frame older than this is dropped");
    v.number("boot_time_s", boot_time_s, 0.0, 10.0, "s", "deaf after power-on");
    v.number("initial_state_rate_Hz", initial_state_rate_Hz, 0, 10, "Hz", "STATE stream rate at power-on (0, 1, 2, 5 or 10)");
    v.number("state_timer_jitter_s", state_timer_jitter_s, 0.0, 0.01, "s", "+- jitter of each STATE frame");
    v.number("pwm_frequency_Hz", pwm_frequency_Hz, 1, 65535, "Hz", "PARAMS_CON PWM frequency");
    v.number("pwm_period_ticks", pwm_period_ticks, 1, 4294967295.0, "ticks", "PARAMS_CON PWM period");
    v.number("demand_resolution", demand_resolution, 1, 255, "", "PARAMS_CON R: demand steps across the travel");
    v.number("pulse_width_increment_ticks", pulse_width_increment_ticks, 0, 65535, "ticks", "PARAMS_EFF increment");
    v.number("min_pulse_width_ticks", min_pulse_width_ticks, 0, 65535, "ticks", "PARAMS_EFF minimum pulse (all servos)");
    v.number("max_pulse_width_ticks", max_pulse_width_ticks, 0, 65535, "ticks", "PARAMS_EFF maximum pulse (all servos)");
    static constexpr const char* kMinKeys[4] = {"servo0_excursion_min_deg", "servo1_excursion_min_deg",
                                                "servo2_excursion_min_deg", "servo3_excursion_min_deg"};
    static constexpr const char* kMaxKeys[4] = {"servo0_excursion_max_deg", "servo1_excursion_max_deg",
                                                "servo2_excursion_max_deg", "servo3_excursion_max_deg"};
    static constexpr const char* kMirroredKeys[4] = {"servo0_mirrored", "servo1_mirrored", "servo2_mirrored",
                                                     "servo3_mirrored"};
    for (std::size_t i = 0; i < 4; ++i) {
      v.number(kMinKeys[i], excursion_min_deg[i], 1, 180, "deg", "PARAMS_EFF E-: centre to minimum stop");
      v.number(kMaxKeys[i], excursion_max_deg[i], 1, 180, "deg", "PARAMS_EFF E+: centre to maximum stop");
      v.flag(kMirroredKeys[i], mirrored[i], "device angle = -fin angle (DUNE Servo Direction -1)");
    }
    v.number("idle_current_mA", idle_current_mA, 0, 2000, "mA", "servo current at the centre");
    v.number("current_per_deg_mA", current_per_deg_mA, 0, 100, "mA/deg", "holding current per degree off centre");
    v.number("current_noise_mA", current_noise_mA, 0, 100, "mA", "standard deviation of the current reading");
    v.flag("fuses_ok", fuses_ok, "CHECK_FUSES reports the fuses intact");
  }
};

class Scrtv4Twin : public LuclDeviceTwin {
 public:
  static constexpr std::uint8_t kCmdState = 0x01, kCmdParamsCon = 0x02, kCmdParamsEff = 0x04, kCmdServoSet = 0x09,
                                kCmdCheckFuses = 0x0C;
  static constexpr std::size_t kServos = 4;

  Scrtv4Twin(const Scrtv4Params& params, std::uint64_t seed, EventSink* events);
  int default_baud() const override { return 115200; }
  void reset(double t_s) override;

  int demand(std::size_t servo) const { return demand_[servo]; }
  double state_rate_Hz() const { return state_rate_Hz_; }
  // Where SERVO_SET sends servo i, in the device's own sense (degrees from centre).
  double target_device_deg(std::size_t servo) const;

 protected:
  void on_frame(const lucl::Frame& frame, double t_s, const DeviceWorld& world) override;
  void on_advance(double t_s, double dt_s, const DeviceWorld& world) override;
  bool listening(double t_s) const override { return t_s >= listening_from_s_ - 1e-12; }
  // The centring after a power cycle, and the next STATE frame of the stream.
  double own_deadline_s() const override {
    return std::min(setpoints_stale_ ? listening_from_s_ : kNoDeadline_s, state_rate_Hz_ > 0.0 ? next_state_s_ : kNoDeadline_s);
  }

 private:
  int resolution() const;
  double direction(std::size_t servo) const { return params_.mirrored[servo] ? -1.0 : 1.0; }
  int centre_demand(std::size_t servo) const;
  void set_stream_rate(double rate_Hz, double t_first_s);
  void command_servo(std::size_t servo, double t_s, const DeviceWorld& world);
  std::vector<std::uint8_t> state_payload(const DeviceWorld& world);
  std::vector<std::uint8_t> params_con_payload() const;
  std::vector<std::uint8_t> params_eff_payload() const;

  Scrtv4Params params_;
  sim::Random random_;
  double listening_from_s_ = 0.0;
  std::array<int, kServos> demand_{};
  bool setpoints_stale_ = true;  // after a power cycle the servos centre themselves
  double state_rate_Hz_ = 0.0;
  double next_state_s_ = 0.0;
};

}  // namespace lauv::shim
