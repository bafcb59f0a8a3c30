// The SCRTv4 fin servo controller as DUNE's Actuators.SCRTv4 drives it (scrtv4.md): STATE
// stream off + CHECK_FUSES, PARAMS_CON (demand resolution R), PARAMS_EFF (each servo's
// excursions E-/E+), all four servos centred, STATE stream at 10 Hz; then one SERVO_SET per
// fin per command and the unsolicited 48-byte STATE frames read back as fin angles.
// Servo i is the allocator's fin i (0 lower, 1 port, 2 starboard, 3 upper); its direction
// (`Servo Directions`, -1 +1 -1 +1 on the LAUV) says which servos are mounted mirrored.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "lucl.h"
#include "run_log.h"
#include "serial_port.h"

namespace lauv::onboard_serial {

inline constexpr std::size_t kServoCount = 4;
using ServoAngles = std::array<double, kServoCount>;  // DUNE angles, rad

struct Scrtv4Settings {
  std::array<int, kServoCount> servo_directions{-1, 1, -1, 1};
  double step_timeout_s = 1.0;  // each start-up wait
  std::uint8_t state_rate_Hz = 10;
};

struct Scrtv4Limits {
  int demand_resolution = 0;                      // R
  std::array<double, kServoCount> excursion_min_deg{};  // E-
  std::array<double, kServoCount> excursion_max_deg{};  // E+
};

struct Scrtv4State {
  double t_s = 0.0;  // monotonic
  ServoAngles angle_rad{};
  std::array<double, kServoCount> current_A{};
};

// DUNE's demand for a fin angle: theta_dev = dir * deg, clamped to [-E-, E+], then
// round((theta_dev + E-) * R / (E- + E+)), at most R (half away from zero).
std::uint8_t scrtv4_demand(double angle_rad, int direction, double excursion_min_deg, double excursion_max_deg,
                           int demand_resolution);

class Scrtv4Client {
 public:
  Scrtv4Client(SerialPort& port, const Scrtv4Settings& settings, RunLog& log);

  void start_up(double timeout_s);  // throws DeviceError when the device never completes it
  void command(const ServoAngles& angles_rad);  // one SERVO_SET per servo
  void service(double now_s);       // reads STATE frames
  double last_state_s() const { return last_state_s_; }
  const std::optional<Scrtv4State>& last_state() const { return last_state_; }
  const Scrtv4Limits& limits() const { return limits_; }
  nlohmann::ordered_json counters() const;

 private:
  bool start_up_pass();

  SerialPort& port_;
  Scrtv4Settings settings_;
  RunLog& log_;
  LuclLink link_;
  Scrtv4Limits limits_;
  double last_state_s_ = 0.0;
  std::optional<Scrtv4State> last_state_;
  std::uint64_t servo_sets_ = 0, state_frames_ = 0, short_state_frames_ = 0, startup_timeouts_ = 0;
};

}  // namespace lauv::onboard_serial
