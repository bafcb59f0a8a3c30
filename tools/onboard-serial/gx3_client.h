// The MicroStrain 3DM-GX3-25 AHRS as DUNE's Sensors.Microstrain3DMGX3 drives it
// (microstrain-3dm-gx3.md): single-byte commands, replies with a 16-bit byte sum. Start-up:
// E9 (firmware version), the six hard-iron EEPROM words read with E5 and, when they differ
// from the configured offsets (zero here), written with E4 and followed by a soft reset
// (FE 9E 3A) and a reopen of the port. Then polled at 50 Hz with CC: one 79-byte frame per
// poll (acceleration, rates, field, orientation matrix M, timer); Euler angles from M.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "run_log.h"
#include "serial_port.h"

namespace lauv::onboard_serial {

inline constexpr std::size_t kGx3CcReplyBytes = 79;

struct Gx3Settings {
  double poll_period_s = 0.02;        // `Periodicity of Data Sampling`
  double first_byte_timeout_s = 1.0;  // then up to 0.25 s for the rest of the frame
  double rest_timeout_s = 0.25;
  double boot_wait_s = 1.0;           // after a soft reset
  std::array<std::uint16_t, 6> hard_iron_words{};  // configured offsets (lctr-a6xx: all zero)
};

struct Gx3Sample {
  double t_s = 0.0;  // monotonic, at reception
  std::array<double, 3> acceleration_m_s2{};  // specific force, sensor frame
  std::array<double, 3> angular_rate_rad_s{};
  std::array<double, 3> magnetic_field_G{};
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;  // yaw is magnetic
  double device_time_s = 0.0;
};

// Checks length, command byte and the big-endian byte sum; empty when the frame is bad.
std::optional<Gx3Sample> parse_gx3_cc_frame(const std::vector<std::uint8_t>& frame, double t_s);
bool gx3_checksum_ok(const std::vector<std::uint8_t>& reply);

class Gx3Client {
 public:
  Gx3Client(SerialPort& port, const Gx3Settings& settings, RunLog& log);

  void start_up(double timeout_s);  // throws DeviceError when the device never answers
  void service(double now_s);
  const std::optional<Gx3Sample>& last_sample() const { return last_sample_; }
  nlohmann::ordered_json counters() const;

 private:
  // Blocking command for the start-up steps: the whole reply of reply_n bytes or nothing.
  std::optional<std::vector<std::uint8_t>> command(const std::vector<std::uint8_t>& bytes, std::size_t reply_n,
                                                   double timeout_s);
  bool hard_iron_matches();

  SerialPort& port_;
  Gx3Settings settings_;
  RunLog& log_;
  bool polling_ = false;
  double poll_sent_s_ = 0.0;
  double first_byte_s_ = 0.0;
  double next_poll_s_ = 0.0;
  std::vector<std::uint8_t> rx_;
  std::optional<Gx3Sample> last_sample_;
  std::uint64_t polls_ = 0, frames_ = 0, timeouts_ = 0, bad_frames_ = 0;
};

}  // namespace lauv::onboard_serial
