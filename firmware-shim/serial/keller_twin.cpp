#include "keller_twin.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include <fmt/format.h>

#include "big_endian.h"
#include "keller_crc.h"
#include "standard_gravity.h"

namespace lauv::shim {

namespace {
constexpr double kPaPerBar = 1.0e5;
constexpr std::size_t kMinFrameBytes = 4;          // ADDR FUNC CRC_H CRC_L
constexpr std::size_t kMaxRequestBytes = 16;       // longer than any request a Keller device takes

// F48 identity: class 5 = Series 30, group 20 = built 2002 or later, firmware 10/20, 10-byte buffer.
constexpr std::uint8_t kDeviceClass = 5, kDeviceGroup = 20, kFirmwareYear = 10, kFirmwareWeek = 20, kBufferLength = 10;

std::uint8_t u8(unsigned v) { return static_cast<std::uint8_t>(v & 0xFFu); }

const char* channel_name(std::uint8_t channel) {
  static constexpr const char* kNames[] = {"CH0", "P1", "P2", "T", "TOB1", "TOB2"};
  return channel < 6 ? kNames[channel] : "?";
}

// Valid request lengths per function (F95 has an optional 4-byte set-point).
std::vector<std::size_t> request_lengths(std::uint8_t function) {
  switch (static_cast<KellerFunction>(function)) {
    case KellerFunction::kInitialise:
    case KellerFunction::kSerialNumber: return {4};
    case KellerFunction::kReadChannel: return {5};
    case KellerFunction::kZeroPoint: return {5, 9};
  }
  return {};
}
}  // namespace

std::vector<std::uint8_t> keller_request(std::uint8_t address, std::uint8_t function, const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> f;
  f.reserve(data.size() + kMinFrameBytes);
  f.push_back(address);
  f.push_back(function);
  for (const std::uint8_t b : data) f.push_back(b);  // (insert() trips a g++ 12 -Warray-bounds false positive)
  append_keller_crc(f);
  return f;
}

std::vector<std::uint8_t> keller_f48_reply(std::uint8_t address, bool already_initialised) {
  return keller_request(address, u8(48),
                        {kDeviceClass, kDeviceGroup, kFirmwareYear, kFirmwareWeek, kBufferLength, u8(already_initialised ? 1 : 0)});
}

std::vector<std::uint8_t> keller_f69_reply(std::uint8_t address, std::uint32_t serial_number) {
  std::vector<std::uint8_t> data;
  put_be32(data, serial_number);
  return keller_request(address, u8(69), data);
}

std::vector<std::uint8_t> keller_f73_reply(std::uint8_t address, float value, std::uint8_t stat) {
  std::vector<std::uint8_t> data;
  put_be32(data, std::bit_cast<std::uint32_t>(value));
  data.push_back(stat);
  return keller_request(address, u8(73), data);
}

std::vector<std::uint8_t> keller_f95_reply(std::uint8_t address) { return keller_request(address, u8(95), {0x00}); }

std::vector<std::uint8_t> keller_exception_reply(std::uint8_t address, std::uint8_t function, KellerException code) {
  return keller_request(address, u8(function | 0x80u), {static_cast<std::uint8_t>(code)});
}

KellerTwin::KellerTwin(const KellerParams& params, const sim::DepthSensorParams& sensor, const sim::EnvironmentParams& env,
                       std::uint64_t seed, EventSink* events)
    : SerialTwin("keller", events),
      params_(params),
      env_(env),
      model_(sensor, env, sim::derive_seed(seed, "keller.model")),
      p1_zero_Pa_(params.factory_zero_Pa),
      ch0_zero_Pa_(params.factory_zero_Pa) {
  log_event(0.0, "power_on", fmt::format("uninitialised until F48; P1 zero {:.0f} Pa", p1_zero_Pa_));
}

double KellerTwin::absolute_pressure_Pa(const sim::DepthSample& sample) const {
  if (!params_.match_onboard_depth_conversion) return sample.pressure_Pa;
  // DUNE turns bar into metres with 1025 kg/m^3 and standard gravity: report the water column
  // in those terms so that its depth is the sensor's true depth.
  const double scale = params_.onboard_water_density_kg_m3 * kStandardGravity_m_s2 /
                       (env_.water_density_kg_m3 * env_.gravity_m_s2);
  return env_.atmospheric_pressure_Pa + (sample.pressure_Pa - env_.atmospheric_pressure_Pa) * scale;
}

bool KellerTwin::addressed_to_me(std::uint8_t address) const {
  return address == kKellerTransparentAddress || address == own_address();
}

void KellerTwin::receive(const std::uint8_t* data, std::size_t n, double t_s, const DeviceWorld& world) {
  if (n == 0) return;
  counters_.bytes_in += n;
  // The echo is the transceiver's, not the firmware's: it comes back whatever the device does.
  if (params_.local_echo) send_line_echo(t_s, data, n);
  if (booting(t_s) || !line_baud_ok_) {
    counters_.discarded_bytes += n;
    return;
  }
  rx_.insert(rx_.end(), data, data + n);
  last_rx_s_ = t_s;
  parse_requests(t_s, world, false);
}

void KellerTwin::advance(double t_s, double, const DeviceWorld& world) {
  // Silence ends an incomplete request: answer it if it is a frame at all, else drop it.
  if (!rx_.empty() && t_s - last_rx_s_ >= params_.frame_gap_s) parse_requests(t_s, world, true);
}

void KellerTwin::on_port_reopened(double t_s) {
  // Whatever was in flight is lost with the old port; the device's state is not.
  counters_.discarded_bytes += rx_.size();
  rx_.clear();
  discard_unsent();
  log_event(t_s, "port_reopened", initialised_ ? "device stays initialised" : "device uninitialised");
}

void KellerTwin::on_baud_changed(int baud, double t_s) {
  line_baud_ok_ = baud == default_baud();
  rx_.clear();
  if (!line_baud_ok_) log_event(t_s, "baud_mismatch", fmt::format("line at {} baud, device at {}: requests unreadable", baud, default_baud()));
}

void KellerTwin::reset(double t_s) {
  power_on_s_ = t_s;
  initialised_ = false;
  rx_.clear();
  discard_unsent();
  log_event(t_s, "power_cycle", fmt::format("uninitialised until F48; P1 zero kept at {:.0f} Pa", p1_zero_Pa_));
}

std::size_t KellerTwin::well_formed_length(std::size_t pos) const {
  const std::size_t available = rx_.size() - pos;
  for (const std::size_t n : request_lengths(rx_[pos + 1]))
    if (n <= available && keller_crc_ok(rx_.data() + pos, n)) return n;
  return 0;
}

std::size_t KellerTwin::any_crc_length(std::size_t pos, std::size_t max_n) const {
  for (std::size_t n = kMinFrameBytes; n <= max_n; ++n)
    if (keller_crc_ok(rx_.data() + pos, n)) return n;
  return 0;
}

std::optional<std::size_t> KellerTwin::next_request_after(std::size_t pos) const {
  // Only as far as a request here could reach: bounded work whatever the noise.
  const std::size_t end = std::min(rx_.size(), pos + kMaxRequestBytes);
  for (std::size_t k = pos + 1; k + 1 < end; ++k)
    if (addressed_to_me(rx_[k]) && well_formed_length(k) > 0) return k;
  return std::nullopt;
}

void KellerTwin::parse_requests(double t_s, const DeviceWorld& world, bool line_idle) {
  std::size_t pos = 0;
  while (pos < rx_.size()) {
    if (!addressed_to_me(rx_[pos])) {  // noise, or a frame for another address
      ++pos;
      ++counters_.discarded_bytes;
      continue;
    }
    if (rx_.size() - pos < 2) break;
    if (const std::size_t n = well_formed_length(pos); n > 0) {
      handle_request(rx_.data() + pos, n, t_s, world);
      pos += n;
      continue;
    }
    // Not (yet) a valid request here. Wait for more bytes unless the line went quiet, the
    // buffer is longer than any request, or a valid request already follows.
    const std::optional<std::size_t> next = next_request_after(pos);
    const std::size_t available = rx_.size() - pos;
    if (!line_idle && available < kMaxRequestBytes && !next) break;
    const std::size_t max_n = std::min(next ? *next - pos : available, kMaxRequestBytes);
    if (const std::size_t n = any_crc_length(pos, max_n); n > 0) {  // a frame: unknown function or wrong length
      handle_request(rx_.data() + pos, n, t_s, world);
      pos += n;
      continue;
    }
    // A corrupted request or noise: the real device stays silent.
    if (!request_lengths(rx_[pos + 1]).empty()) {
      ++counters_.bad_requests;
      decoded_request(t_s, "rejected F{} frame: bad CRC or truncated, no reply", rx_[pos + 1]);
      log_event(t_s, "bad_request", fmt::format("F{} frame with a bad CRC or truncated: no reply", rx_[pos + 1]));
    }
    ++pos;
    ++counters_.discarded_bytes;
  }
  rx_.erase(rx_.begin(), rx_.begin() + static_cast<std::ptrdiff_t>(pos));
  if (line_idle && !rx_.empty()) {
    counters_.discarded_bytes += rx_.size();
    rx_.clear();
  }
}

void KellerTwin::handle_request(const std::uint8_t* frame, std::size_t n, double t_s, const DeviceWorld& world) {
  const std::uint8_t address = frame[0], function = frame[1];
  const std::uint8_t* data = frame + 2;
  const std::size_t data_n = n - kMinFrameBytes;
  const auto expects = [&](std::size_t want) { return data_n == want; };
  if (forced_exception_)
    return reject(address, function, static_cast<KellerException>(*forced_exception_), t_s, "fault injection: exception reply");
  if (static_cast<KellerFunction>(function) != KellerFunction::kInitialise && !initialised_)
    return reject(address, function, KellerException::kNotInitialised, t_s, "not initialised (no F48 since power-on)");
  switch (static_cast<KellerFunction>(function)) {
    case KellerFunction::kInitialise:
      if (!expects(0)) return reject(address, function, KellerException::kWrongLength, t_s, "F48 takes no data");
      ++counters_.requests;
      decoded_request(t_s, "F48 initialise (address {})", address);
      reply(keller_f48_reply(address, initialised_), t_s,
            decoded_text("F48 reply class {} group {} firmware {}/{} STAT {}", kDeviceClass, kDeviceGroup, kFirmwareYear,
                         kFirmwareWeek, initialised_ ? 1 : 0));
      if (!initialised_) log_event(t_s, "initialised", "first F48 since power-on");
      initialised_ = true;
      return;
    case KellerFunction::kSerialNumber:
      if (!expects(0)) return reject(address, function, KellerException::kWrongLength, t_s, "F69 takes no data");
      ++counters_.requests;
      decoded_request(t_s, "F69 serial number read");
      reply(keller_f69_reply(address, static_cast<std::uint32_t>(params_.serial_number)), t_s,
            decoded_text("F69 reply SN {}", static_cast<std::uint32_t>(params_.serial_number)));
      return;
    case KellerFunction::kReadChannel: {
      if (!expects(1)) return reject(address, function, KellerException::kWrongLength, t_s, "F73 takes one byte");
      const std::uint8_t channel = data[0];
      decoded_request(t_s, "F73 ch{} {} read", channel, channel_name(channel));
      if (channel > static_cast<std::uint8_t>(KellerChannel::kTob2))
        return reject(address, function, KellerException::kInvalidParameter, t_s, "no such channel");
      const sim::DepthSample& s = sample_at(t_s, world.truth);
      const double p_abs_Pa = absolute_pressure_Pa(s);
      double value = 0.0;  // P2 and TOB2: no second cell fitted
      switch (static_cast<KellerChannel>(channel)) {
        case KellerChannel::kCh0: value = (p_abs_Pa - ch0_zero_Pa_) / kPaPerBar; break;
        case KellerChannel::kP1: value = (p_abs_Pa - p1_zero_Pa_) / kPaPerBar; break;
        case KellerChannel::kT:
        case KellerChannel::kTob1: value = s.temperature_degC; break;
        case KellerChannel::kP2:
        case KellerChannel::kTob2: break;
      }
      ++counters_.requests;
      const float reported = static_cast<float>(value);
      std::string decoded;
      if (decoding()) {
        const auto ch = static_cast<KellerChannel>(channel);
        if (ch == KellerChannel::kT || ch == KellerChannel::kTob1 || ch == KellerChannel::kTob2)
          decoded = decoded_text("F73 reply {}={:.3f} degC", channel_name(channel), reported);
        else  // with DUNE's conversion: 1025 kg/m^3, standard gravity
          decoded = decoded_text("F73 reply {}={:.5f} bar ({:.4f} m)", channel_name(channel), reported,
                                 static_cast<double>(reported) * kPaPerBar / (kStandardGravity_m_s2 * 1025.0));
      }
      if (channel == static_cast<std::uint8_t>(KellerChannel::kP1) || channel == static_cast<std::uint8_t>(KellerChannel::kCh0))
        report_measurement(t_s, "depth_m", static_cast<double>(reported) * kPaPerBar / (kStandardGravity_m_s2 * 1025.0));
      reply(keller_f73_reply(address, reported), t_s, std::move(decoded));
      return;
    }
    case KellerFunction::kZeroPoint:
      if (!expects(1) && !expects(5))
        return reject(address, function, KellerException::kWrongLength, t_s, "F95 takes CMD [+ float]");
      return handle_zero_point(address, data, data_n, t_s, world);
  }
  reject(address, function, KellerException::kNotImplemented, t_s, "function not implemented");
}

void KellerTwin::handle_zero_point(std::uint8_t address, const std::uint8_t* data, std::size_t data_n, double t_s,
                                   const DeviceWorld& world) {
  // With the 4-byte variant, CMD 0/6 make the current value read the given set-point [bar].
  const double set_point_Pa = data_n == 5 ? static_cast<double>(get_be_float(data + 1)) * kPaPerBar : 0.0;
  if (!std::isfinite(set_point_Pa))
    return reject(address, u8(95), KellerException::kInvalidParameter, t_s, "set-point not a number");
  const std::uint8_t command = data[0];
  decoded_request(t_s, "F95 zero-point CMD {}{}", command, data_n == 5 ? fmt::format(" set-point {:.5f} bar", set_point_Pa / kPaPerBar) : "");
  switch (command) {
    case 0: {
      const double p_abs_Pa = absolute_pressure_Pa(sample_at(t_s, world.truth));
      p1_zero_Pa_ = p_abs_Pa - set_point_Pa;
      log_event(t_s, "zeroing", fmt::format("P1 zero set to {:.0f} Pa (P1 now {:.5f} bar)", p1_zero_Pa_, set_point_Pa / kPaPerBar));
      break;
    }
    case 1:
      p1_zero_Pa_ = params_.factory_zero_Pa;
      log_event(t_s, "zeroing", fmt::format("P1 zero reset to the factory value {:.0f} Pa", p1_zero_Pa_));
      break;
    case 2:
    case 3:
      log_event(t_s, "zeroing", "P2 zero command: no second cell fitted, nothing to do");
      break;
    case 6:
      ch0_zero_Pa_ = absolute_pressure_Pa(sample_at(t_s, world.truth)) - set_point_Pa;
      log_event(t_s, "zeroing", fmt::format("CH0 zero set to {:.0f} Pa", ch0_zero_Pa_));
      break;
    case 7:
      ch0_zero_Pa_ = params_.factory_zero_Pa;
      log_event(t_s, "zeroing", "CH0 zero reset to the factory value");
      break;
    default: return reject(address, u8(95), KellerException::kInvalidParameter, t_s, "unknown F95 command");
  }
  ++counters_.requests;
  reply(keller_f95_reply(address), t_s, decoded_text("F95 reply 0 (P1 zero {:.0f} Pa)", p1_zero_Pa_));
}

void KellerTwin::reply(std::vector<std::uint8_t> bytes, double t_request_s, std::string decoded) {
  send(t_request_s + params_.reply_latency_s, std::move(bytes), std::move(decoded));
}

void KellerTwin::reject(std::uint8_t address, std::uint8_t function, KellerException code, double t_s, const char* why) {
  if (code == KellerException::kNotInitialised)
    ++counters_.requests;  // a valid request, refused because of the device's state
  else
    ++counters_.bad_requests;
  log_event(t_s, "exception", fmt::format("F{} -> exception {}: {}", function, static_cast<int>(code), why));
  decoded_request(t_s, "rejected F{}: {}", function, why);
  reply(keller_exception_reply(address, function, code), t_s,
        decoded_text("F{} exception {}", function, static_cast<int>(code)));
}


const sim::DepthSample& KellerTwin::sample_at(double t_s, const sim::VehicleState& truth) {
  // The cell is read once per instant: P1, TOB1 and a zeroing in the same step share it.
  if (sample_time_s_ < 0.0 || std::abs(t_s - sample_time_s_) > 1e-9) {
    sample_ = model_.sample(truth, sample_time_s_ < 0.0 ? 0.0 : std::max(0.0, t_s - sample_time_s_));
    sample_time_s_ = t_s;
  }
  return sample_;
}

bool KellerTwin::set_error_reply(std::optional<int> code) {
  if (code && *code == -1) code = 2;  // "invalid parameter": DUNE drops the sample
  if (code && (*code < 1 || *code > 127)) return false;  // bit 7 would read as another function
  forced_exception_ = code ? std::optional<std::uint8_t>(static_cast<std::uint8_t>(*code)) : std::nullopt;
  return true;
}

}  // namespace lauv::shim
