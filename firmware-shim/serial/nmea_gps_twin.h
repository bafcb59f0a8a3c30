// A u-blox NMEA GPS receiver as DUNE's Sensors.GPS reads it (nmea-gps.md): one navigation
// epoch per second on whole UTC seconds, each sent as $GPVTG, $GPZDA, $PUBX,00 in that
// order. The fix comes from sim::GpsModel (antenna depth threshold, reacquisition time,
// position noise); with the antenna under water the epoch is the receiver's no-fix form
// (NF, satellites 0). UTC is the virtual clock plus a configurable epoch, so runs are
// deterministic. Input: only the $PUBX,40 rate commands DUNE writes at activation; the
// receiver never answers them.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "nmea.h"
#include "sensor_models.h"
#include "serial_twin.h"

namespace lauv::shim {

struct NmeaGpsParams {
  double boot_time_s = 1.0;              // power-on until the first epoch is output
  double epoch_period_s = 1.0;           // navigation rate (u-blox default 1 Hz)
  double output_latency_s = 0.05;        // epoch instant to its first sentence
  double utc_at_t0_s = 1797120000.0;     // UTC at virtual t = 0 (2026-12-13T00:00:00Z)
  double sea_surface_height_m = 52.0;    // ellipsoid height of the sea surface (geoid undulation at Porto)
  double min_horizontal_accuracy_m = 0.5;
  double vertical_per_horizontal_accuracy = 1.5;
  double vdop_per_hdop = 1.3;
  double tdop_per_hdop = 0.85;
  bool gps_epoch_time_before_first_fix = false;  // like a cold start: 1980-01-06 + uptime until the first fix
  bool honour_rate_commands = false;     // apply $PUBX,40 rates of rate_port (else always VTG, ZDA, PUBX,00)
  double rate_port = 3.0;                // $PUBX,40 rate column: 0 DDC, 1 USART1, 2 USART2, 3 USB, 4 SPI

  template <class Visitor>
  void visit(Visitor& v) {
    v.number("boot_time_s", boot_time_s, 0.0, 60.0, "s", "power-on until the first epoch");
    v.number("epoch_period_s", epoch_period_s, 0.1, 3.0, "s", "navigation epoch period (DUNE needs PUBX every 4 s)");
    v.number("output_latency_s", output_latency_s, 0.0, 0.5, "s", "epoch instant to its sentences");
    v.number("utc_at_t0_s", utc_at_t0_s, 315964800.0, 4102444800.0, "s", "Unix time (UTC) at virtual t = 0");
    v.number("sea_surface_height_m", sea_surface_height_m, -200.0, 200.0, "m", "ellipsoid height of the sea surface");
    v.number("min_horizontal_accuracy_m", min_horizontal_accuracy_m, 0.01, 40.0, "m", "floor of the reported hAcc");
    v.number("vertical_per_horizontal_accuracy", vertical_per_horizontal_accuracy, 0.5, 5.0, "", "vAcc / hAcc");
    v.number("vdop_per_hdop", vdop_per_hdop, 0.5, 5.0, "", "VDOP / HDOP");
    v.number("tdop_per_hdop", tdop_per_hdop, 0.2, 5.0, "", "TDOP / HDOP");
    v.flag("gps_epoch_time_before_first_fix", gps_epoch_time_before_first_fix,
           "before the first fix report 1980-01-06 + uptime (a cold u-blox) instead of the virtual UTC");
    v.flag("honour_rate_commands", honour_rate_commands, "apply the $PUBX,40 output rates of rate_port");
    v.number("rate_port", rate_port, 0.0, 4.0, "", "$PUBX,40 rate column: 0 DDC, 1 USART1, 2 USART2, 3 USB, 4 SPI");
  }
};

// One navigation solution as the receiver reports it.
struct GpsEpochReport {
  double utc_s = 0.0;  // Unix time of the epoch
  bool has_fix = false;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double height_m = 0.0;  // above the WGS-84 ellipsoid
  double horizontal_accuracy_m = 0.0;
  double vertical_accuracy_m = 0.0;
  double speed_over_ground_m_s = 0.0;
  double course_over_ground_rad = 0.0;
  double vertical_velocity_down_m_s = 0.0;
  double hdop = 99.99;
  double vdop = 99.99;
  double tdop = 99.99;
  int satellites = 0;
};

// Sentence bodies (between '$' and '*') of one epoch.
std::string gpvtg_body(const GpsEpochReport& epoch);
std::string gpzda_body(const GpsEpochReport& epoch);
std::string pubx00_body(const GpsEpochReport& epoch);
// "ddmm.mmmmmm" / "dddmm.mmmmmm" and the hemisphere letter.
std::string nmea_latitude(double latitude_deg, int minute_decimals);
std::string nmea_longitude(double longitude_deg, int minute_decimals);

class NmeaGpsTwin : public SerialTwin {
 public:
  NmeaGpsTwin(const NmeaGpsParams& params, const sim::GpsParams& sensor, const sim::EnvironmentParams& env,
              std::uint64_t seed, EventSink* events);
  int default_baud() const override { return 19200; }

  void receive(const std::uint8_t* data, std::size_t n, double t_s, const DeviceWorld& world) override;
  void advance(double t_s, double dt_s, const DeviceWorld& world) override;
  // The next epoch.
  double next_deadline_s() const override { return next_epoch_s_; }
  void on_port_reopened(double t_s) override;
  void on_baud_changed(int baud, double t_s) override;
  void reset(double t_s) override;

  bool has_fix() const { return had_fix_; }
  const GpsEpochReport& last_epoch() const { return last_epoch_; }
  static constexpr double kGpsEpochUnix_s = 315964800.0;  // 1980-01-06T00:00:00Z

 private:
  enum Output { kVtg = 0, kZda = 1, kPubx00 = 2, kOutputs = 3 };
  void handle_line(const nmea::Line& line, double t_s);
  GpsEpochReport solve_epoch(double t_epoch_s, const DeviceWorld& world);
  double first_epoch_after(double t_s) const;

  NmeaGpsParams params_;
  sim::GpsParams sensor_;
  sim::EnvironmentParams env_;
  std::uint64_t model_seed_;
  sim::GpsModel model_;
  nmea::LineParser parser_;
  std::uint64_t parser_discarded_ = 0;
  double power_on_s_ = 0.0;
  double next_epoch_s_ = 0.0;
  double last_sample_s_ = 0.0;
  long epoch_count_ = 0;
  int rate_[kOutputs] = {1, 1, 1};
  bool had_fix_ = false;
  bool time_known_ = false;
  GpsEpochReport last_epoch_;
};

}  // namespace lauv::shim
