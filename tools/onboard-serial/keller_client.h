// The Keller Series-30 depth sensor as DUNE's Sensors.Keller drives it (keller.md): Keller
// bus frames with a CRC-16 sent high byte first, every request's local echo read back and
// checked before the reply. Start-up: F48 initialise, F69 serial number, and (once per run,
// at the surface) F95 zero; then every 0.1 s F73 on P1 (pressure, bar) and TOB1 (deg C).
// Depth = P1 * 1e5 / (9.80665 * 1025), in float32 as DUNE computes it.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "run_log.h"
#include "serial_port.h"

namespace lauv::onboard_serial {

std::uint16_t keller_crc16(const std::uint8_t* data, std::size_t n);
std::vector<std::uint8_t> keller_frame(std::uint8_t function, const std::vector<std::uint8_t>& data = {},
                                       std::uint8_t address = 250);
float keller_depth_m(float p1_bar, float water_density_kg_m3);

struct KellerSettings {
  bool local_echo = true;      // `Serial Port - Local Echo`
  bool zero_at_start = true;   // F95 CMD 0 at start-up: the vehicle starts at the surface
  double sample_period_s = 0.1;
  double echo_timeout_s = 1.0;
  double reply_gap_timeout_s = 0.1;  // a longer silence inside a reply abandons it
  float water_density_kg_m3 = 1025.0f;
};

struct KellerSample {
  double t_s = 0.0;  // monotonic, at the P1 reply
  float pressure_bar = 0.0f;
  float depth_m = 0.0f;
  std::optional<float> temperature_degC;
};

class KellerClient {
 public:
  KellerClient(SerialPort& port, const KellerSettings& settings, RunLog& log);

  void start_up(double timeout_s);  // throws DeviceError when the device never answers
  void service(double now_s);
  const std::optional<KellerSample>& last_sample() const { return last_sample_; }
  double last_valid_reply_s() const { return last_valid_reply_s_; }
  nlohmann::ordered_json counters() const;

 private:
  struct Exchange {
    std::uint8_t function = 0;
    std::vector<std::uint8_t> data;
  };
  enum class Phase { kIdle, kEcho, kReply };

  // Blocking exchange for the start-up steps; returns the reply's data bytes.
  std::optional<std::vector<std::uint8_t>> transact(std::uint8_t function, const std::vector<std::uint8_t>& data,
                                                    std::size_t reply_data_bytes);
  void begin(const Exchange& exchange, double now_s);
  void finish(const std::vector<std::uint8_t>& reply, double now_s);
  static std::size_t reply_data_bytes(std::uint8_t function);

  SerialPort& port_;
  KellerSettings settings_;
  RunLog& log_;
  std::deque<Exchange> queue_;
  Phase phase_ = Phase::kIdle;
  Exchange current_;
  std::vector<std::uint8_t> request_;
  std::vector<std::uint8_t> rx_;
  double phase_deadline_s_ = 0.0;
  double next_cycle_s_ = 0.0;
  double last_valid_reply_s_ = 0.0;
  KellerSample pending_{};
  std::optional<KellerSample> last_sample_;
  std::uint64_t samples_ = 0, echo_timeouts_ = 0, echo_mismatches_ = 0, reply_timeouts_ = 0, crc_errors_ = 0,
                exceptions_ = 0;
};

}  // namespace lauv::onboard_serial
