#include "nmea_gps_twin.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "angle_units.h"

namespace lauv::shim {

namespace {
using sim::kDegPerRad;
constexpr double kKnotsPerMetrePerSecond = 3600.0 / 1852.0;
constexpr double kKmhPerMetrePerSecond = 3.6;

std::string geographic(double value_deg, int degree_digits, int minute_decimals, char positive, char negative) {
  long long scale = 1;
  for (int i = 0; i < minute_decimals; ++i) scale *= 10;
  // Round once, in minute units, so 59.9999997' never prints as 60'.
  const long long units = std::llround(std::fabs(value_deg) * 60.0 * static_cast<double>(scale));
  const long long per_degree = 60 * scale;
  const long long degrees = units / per_degree, minutes = units % per_degree / scale, fraction = units % scale;
  return fmt::format("{:0{}}{:02}.{:0{}},{}", degrees, degree_digits, minutes, fraction, minute_decimals,
                     value_deg < 0.0 && units != 0 ? negative : positive);
}

// The decoded line of one epoch sentence: the values DUNE takes from it.
std::string gps_sentence_meaning(int output, const GpsEpochReport& e) {
  const nmea::UtcStamp utc = nmea::utc_stamp(e.utc_s, 2);
  switch (output) {
    case 0:
      return e.has_fix ? fmt::format("$GPVTG cog {:.2f} deg sog {:.3f} m/s", std::fmod(e.course_over_ground_rad * kDegPerRad + 360.0, 360.0),
                                     e.speed_over_ground_m_s)
                       : std::string("$GPVTG no fix (empty)");
    case 1:
      return fmt::format("$GPZDA {:04}-{:02}-{:02} {}", utc.year, utc.month, utc.day, utc.hhmmss);
    default:
      if (!e.has_fix) return "$PUBX,00 no fix (NF, 0 satellites)";
      return fmt::format("$PUBX,00 fix G3 lat {:.7f} lon {:.7f} height {:.3f} m hAcc {:.1f} m vAcc {:.1f} m HDOP {:.2f} {} satellites",
                         e.latitude_deg, e.longitude_deg, e.height_m, e.horizontal_accuracy_m, e.vertical_accuracy_m, e.hdop,
                         std::max(1, e.satellites));
  }
}

std::string course_deg(double course_rad) {
  double deg = std::fmod(course_rad * kDegPerRad, 360.0);
  if (deg < 0.0) deg += 360.0;
  std::string s = nmea::fixed(deg, 2);
  return s == "360.00" ? "0.00" : s;
}
}  // namespace

std::string nmea_latitude(double latitude_deg, int minute_decimals) {
  return geographic(latitude_deg, 2, minute_decimals, 'N', 'S');
}

std::string nmea_longitude(double longitude_deg, int minute_decimals) {
  return geographic(longitude_deg, 3, minute_decimals, 'E', 'W');
}

std::string gpvtg_body(const GpsEpochReport& e) {
  if (!e.has_fix) return "GPVTG,,T,,M,,N,,K,N";
  return fmt::format("GPVTG,{},T,,M,{},N,{},K,A", course_deg(e.course_over_ground_rad),
                     nmea::fixed(e.speed_over_ground_m_s * kKnotsPerMetrePerSecond, 3),
                     nmea::fixed(e.speed_over_ground_m_s * kKmhPerMetrePerSecond, 3));
}

std::string gpzda_body(const GpsEpochReport& e) {
  const nmea::UtcStamp utc = nmea::utc_stamp(e.utc_s, 2);
  return fmt::format("GPZDA,{},{:02},{:02},{:04},00,00", utc.hhmmss, utc.day, utc.month, utc.year);
}

std::string pubx00_body(const GpsEpochReport& e) {
  const std::string time = nmea::utc_stamp(e.utc_s, 2).hhmmss;
  if (!e.has_fix) {
    // u-blox's no-fix form; satellites 0 makes DUNE drop the position.
    return fmt::format(
        "PUBX,00,{},0000.00000,N,00000.00000,E,0.000,NF,5303302,3750001,0.000,0.00,0.000,,99.99,99.99,99.99,0,0,0",
        time);
  }
  return fmt::format("PUBX,00,{},{},{},{},G3,{},{},{},{},{},,{},{},{},{},0,0", time, nmea_latitude(e.latitude_deg, 6),
                     nmea_longitude(e.longitude_deg, 6), nmea::fixed(e.height_m, 3),
                     nmea::fixed(e.horizontal_accuracy_m, 1), nmea::fixed(e.vertical_accuracy_m, 1),
                     nmea::fixed(e.speed_over_ground_m_s * kKmhPerMetrePerSecond, 3),
                     course_deg(e.course_over_ground_rad), nmea::fixed(e.vertical_velocity_down_m_s, 3),
                     nmea::fixed(e.hdop, 2), nmea::fixed(e.vdop, 2), nmea::fixed(e.tdop, 2), std::max(1, e.satellites));
}

NmeaGpsTwin::NmeaGpsTwin(const NmeaGpsParams& params, const sim::GpsParams& sensor, const sim::EnvironmentParams& env,
                         std::uint64_t seed, EventSink* events)
    : SerialTwin("gps", events),
      params_(params),
      sensor_(sensor),
      env_(env),
      model_seed_(sim::derive_seed(seed, "nmea_gps.model")),
      model_(sensor, env, model_seed_) {
  reset(0.0);
}

double NmeaGpsTwin::first_epoch_after(double t_s) const {
  // Epochs fall on whole multiples of the period in UTC, as a receiver's do.
  const double period = params_.epoch_period_s;
  const double k = std::ceil((params_.utc_at_t0_s + t_s) / period - 1e-9);
  return k * period - params_.utc_at_t0_s;
}

void NmeaGpsTwin::reset(double t_s) {
  power_on_s_ = t_s;
  model_ = sim::GpsModel(sensor_, env_, model_seed_);
  last_sample_s_ = t_s;
  next_epoch_s_ = first_epoch_after(t_s + params_.boot_time_s);
  epoch_count_ = 0;
  // A power cycle restores the factory output set: of the three, only VTG is on.
  rate_[kVtg] = 1;
  rate_[kZda] = params_.honour_rate_commands ? 0 : 1;
  rate_[kPubx00] = params_.honour_rate_commands ? 0 : 1;
  had_fix_ = false;
  time_known_ = false;
  last_epoch_ = GpsEpochReport{};
  discard_unsent();
  parser_.clear();
  parser_discarded_ = parser_.discarded_bytes();
  if (t_s > 0.0) log_event(t_s, "reset", "power cycle: cold start");
}

void NmeaGpsTwin::on_port_reopened(double t_s) {
  // USB CDC: the receiver keeps running and keeps its configuration.
  log_event(t_s, "port_reopened", "");
}

void NmeaGpsTwin::on_baud_changed(int baud, double t_s) {
  // The vehicle's receiver sits on USB CDC, where the baud rate is nominal.
  log_event(t_s, "baud_changed", fmt::format("{} (nominal on USB CDC)", baud));
}

void NmeaGpsTwin::receive(const std::uint8_t* data, std::size_t n, double t_s, const DeviceWorld&) {
  counters_.bytes_in += n;
  std::vector<nmea::Line> lines;
  parser_.feed(data, n, lines);
  counters_.discarded_bytes += parser_.discarded_bytes() - parser_discarded_;
  parser_discarded_ = parser_.discarded_bytes();
  for (const auto& line : lines) handle_line(line, t_s);
}

void NmeaGpsTwin::handle_line(const nmea::Line& line, double t_s) {
  if (line.status != nmea::LineStatus::kValid) {
    // A receiver drops bad input without a word.
    ++counters_.bad_requests;
    decoded_request(t_s, "rejected {}: {}", line.text.substr(0, 80),
                    line.status == nmea::LineStatus::kBadChecksum ? "bad checksum" : "malformed");
    log_event(t_s, line.status == nmea::LineStatus::kBadChecksum ? "bad_checksum" : "malformed_line",
              line.text.substr(0, 80));
    return;
  }
  const auto& f = line.fields;
  if (f.size() < 2 || f[0] != "PUBX" || f[1] != "40") {  // nothing else is for us
    decoded_request(t_s, "ignored {}", line.text.substr(0, 80));
    return;
  }
  // PUBX,40,msgId,rDDC,rUSART1,rUSART2,rUSB,rSPI,reserved
  if (f.size() < 9) {
    ++counters_.bad_requests;
    decoded_request(t_s, "rejected {}: too few fields", line.text.substr(0, 80));
    return;
  }
  ++counters_.requests;
  decoded_request(t_s, "{} rate {}: DDC {} USART1 {} USART2 {} USB {} SPI {}{}", line.text, f[2], f[3], f[4], f[5], f[6], f[7],
                  params_.honour_rate_commands ? "" : " (rates ignored)");
  if (!params_.honour_rate_commands) return;
  long rate = 0;
  const std::size_t column = 3 + static_cast<std::size_t>(std::clamp(std::lround(params_.rate_port), 0L, 4L));
  if (!nmea::parse_int(f[column], rate) || rate < 0 || rate > 255) {
    ++counters_.bad_requests;
    return;
  }
  int output = -1;
  if (f[2] == "VTG") output = kVtg;
  if (f[2] == "ZDA") output = kZda;
  if (f[2] == "00") output = kPubx00;
  if (output < 0) return;  // GLL, GSA, GSV, RMC, GGA: never sent anyway
  if (rate_[output] != rate) log_event(t_s, "output_rate", fmt::format("{} every {} epoch(s)", f[2], rate));
  rate_[output] = static_cast<int>(rate);
}

GpsEpochReport NmeaGpsTwin::solve_epoch(double t_epoch_s, const DeviceWorld& world) {
  const sim::GpsSample s = model_.sample(world.truth, t_epoch_s - last_sample_s_);
  last_sample_s_ = t_epoch_s;
  if (s.has_fix != had_fix_) log_event(t_epoch_s, s.has_fix ? "gps_fix" : "gps_fix_lost", "");
  had_fix_ = s.has_fix;
  time_known_ = time_known_ || s.has_fix;

  GpsEpochReport e;
  e.utc_s = time_known_ || !params_.gps_epoch_time_before_first_fix ? params_.utc_at_t0_s + t_epoch_s
                                                                    : kGpsEpochUnix_s + (t_epoch_s - power_on_s_);
  if (!s.has_fix) return e;
  e.has_fix = true;
  e.latitude_deg = s.latitude_deg;
  e.longitude_deg = s.longitude_deg;
  const double antenna_depth_m =
      world.truth.position_ned_m.z() + world.truth.body_to_earth.row(2).dot(sensor_.antenna_position_m);
  e.height_m = params_.sea_surface_height_m - antenna_depth_m;
  // The receiver's estimate of its own error: the 2-D RMS of the position noise.
  e.horizontal_accuracy_m =
      std::max(params_.min_horizontal_accuracy_m, std::sqrt(2.0) * sensor_.horizontal_position_m.noise_std);
  e.vertical_accuracy_m = e.horizontal_accuracy_m * params_.vertical_per_horizontal_accuracy;
  e.speed_over_ground_m_s = s.speed_over_ground_m_s;
  e.course_over_ground_rad = s.course_over_ground_rad;
  e.vertical_velocity_down_m_s = world.truth.velocity_over_ground_ned_m_s.z();
  e.hdop = s.hdop;
  e.vdop = s.hdop * params_.vdop_per_hdop;
  e.tdop = s.hdop * params_.tdop_per_hdop;
  e.satellites = std::max(1, s.satellites);
  return e;
}

void NmeaGpsTwin::advance(double t_s, double dt_s, const DeviceWorld& world) {
  const double t_end = t_s + dt_s;
  while (next_epoch_s_ < t_end) {
    const double t_epoch = next_epoch_s_;
    last_epoch_ = solve_epoch(t_epoch, world);
    const double t_send = t_epoch + params_.output_latency_s;
    const std::string bodies[kOutputs] = {gpvtg_body(last_epoch_), gpzda_body(last_epoch_), pubx00_body(last_epoch_)};
    for (int i = 0; i < kOutputs; ++i)
      if (rate_[i] > 0 && epoch_count_ % rate_[i] == 0)
        send(t_send, nmea::sentence_bytes(bodies[i]), decoding() ? gps_sentence_meaning(i, last_epoch_) : std::string());
    ++epoch_count_;
    next_epoch_s_ = first_epoch_after(t_epoch + 0.5 * params_.epoch_period_s);
  }
}

}  // namespace lauv::shim
