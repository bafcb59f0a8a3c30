// The WHOI Micro-Modem as DUNE's Sensors.MLBL drives it for LBL ranging (micromodem-lbl.md):
// NMEA lines; start-up writes SRC, NRV, CTO, TAT, XST with $CCCFG and waits for each $CACFG
// echo (up to the spec's 4 s window; the next one goes as soon as the echo is in); then a
// $CCPNT covering the configured narrow-band transponders every ping period, listening 2.5 s
// for $SNPNT and $SNTTA. Travel times are one-way (the modem removed TAT): range = tt * c.
// Everything is non-blocking: the modem never holds up the control loop.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "run_log.h"
#include "serial_port.h"

namespace lauv::onboard_serial {

// XOR of the characters between '$' and '*'.
std::uint8_t nmea_checksum(const std::string& body);
// DUNE's acceptance: blanks trimmed, '$' first, '*HH' exactly at the end if present and matching.
bool nmea_line_acceptable(const std::string& line);
std::vector<std::string> nmea_fields(const std::string& line);  // "$CAMPR,3,1,0.2*7F" -> {"CAMPR","3","1","0.2"}

struct UmodemSettings {
  int own_address = 1;                 // lauv-xplore-1
  int turnaround_ms = 20;              // `Turn Around Time`
  int query_hz = 26000;                // benthos transponders' query frequency
  std::vector<int> reply_hz{25000, 27000};  // the beacons, in list order (benthos1, benthos2)
  double sound_speed_m_s = 1500.0;     // `Sound Speed - Default Value`
  double ping_period_s = 3.0;          // `Ping Periodicity`
  double listen_s = 2.5;               // transponder timeout 2 s + 0.5 s
  double config_window_s = 4.0;
};

struct LblRange {
  double t_wall_ping_s = 0.0;   // CLOCK_REALTIME when $CCPNT was written
  double t_wall_reply_s = 0.0;  // when $SNTTA arrived
  std::size_t beacon_index = 0; // in the beacon list (the channel)
  int reply_hz = 0;
  double travel_time_s = 0.0;   // one-way
  double range_m = 0.0;
};

class UmodemClient {
 public:
  UmodemClient(SerialPort& port, const UmodemSettings& settings, RunLog& log);

  void service(double now_s);  // configuration, then pings; ranges are logged as they come
  bool configured() const { return step_ >= kConfigSteps; }
  void set_pinging(bool on) { pinging_ = on; }
  const std::vector<LblRange>& ranges() const { return ranges_; }
  double last_line_s() const { return last_line_s_; }
  nlohmann::ordered_json counters() const;

 private:
  static constexpr std::size_t kConfigSteps = 5;
  void handle_line(const std::string& line, double now_s);
  void send_config(double now_s);
  void send_ping(double now_s);

  SerialPort& port_;
  UmodemSettings settings_;
  RunLog& log_;
  std::string partial_;
  std::size_t step_ = 0;
  std::vector<std::pair<std::string, std::string>> config_;  // NAME, value
  bool config_acked_ = false;
  double config_deadline_s_ = 0.0;
  bool config_sent_ = false;
  bool pinging_ = false;
  double next_ping_s_ = 0.0;
  double ping_sent_mono_s_ = -1.0;
  double ping_sent_wall_s_ = 0.0;
  bool ping_accepted_ = false;
  bool ping_answered_ = true;
  double last_line_s_ = 0.0;
  std::vector<LblRange> ranges_;
  std::uint64_t lines_ = 0, malformed_lines_ = 0, pings_ = 0, busy_warnings_ = 0, config_failures_ = 0,
                invalid_ranges_ = 0;
};

}  // namespace lauv::onboard_serial
