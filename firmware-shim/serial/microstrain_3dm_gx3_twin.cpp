#include "microstrain_3dm_gx3_twin.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "big_endian.h"
#include "standard_gravity.h"

namespace lauv::shim {

namespace {
constexpr double kGaussPerTesla = 1.0e4;

struct CommandSpec {
  std::size_t length;
  std::vector<std::uint8_t> confirmation;  // bytes 1.. that must follow the command byte
};

// Commands the twin implements; any other byte is ignored, as the device does.
const CommandSpec* command_spec(std::uint8_t command) {
  static const CommandSpec firmware{1, {}}, read_eeprom{4, {0x00}}, write_eeprom{8, {0xC1, 0x29, 0x00}},
      soft_reset{3, {0x9E, 0x3A}}, sample{1, {}};
  switch (command) {
    case gx3::kFirmwareVersion: return &firmware;
    case gx3::kReadEeprom: return &read_eeprom;
    case gx3::kWriteEeprom: return &write_eeprom;
    case gx3::kSoftReset: return &soft_reset;
    case gx3::kAccelRateMagOrientation: return &sample;
    default: return nullptr;
  }
}

// +0.0f for -0.0f: the device's own arithmetic never yields a signed zero for a level unit.
float to_float(double v) { return static_cast<float>(v) + 0.0f; }
}  // namespace

Microstrain3dmGx3Twin::Microstrain3dmGx3Twin(const Microstrain3dmGx3Params& params, const sim::AhrsParams& sensor,
                                             const sim::EnvironmentParams& env, std::uint64_t seed, EventSink* events)
    : SerialTwin("ahrs", events), params_(params), model_(sensor, env, sim::derive_seed(seed, "3dm_gx3.model")) {
  const sim::Vector3& field = env.magnetic_field_ned_T;
  if (std::hypot(field.x(), field.y()) > 0.0) declination_rad_ = std::atan2(field.y(), field.x());
  log_event(0.0, "power_on", fmt::format("polled mode; booting for {:.2f} s", params_.boot_time_s));
}

std::uint16_t Microstrain3dmGx3Twin::eeprom_word(std::uint16_t address) const {
  const auto it = eeprom_.find(static_cast<std::uint16_t>(address & ~1u));
  return it == eeprom_.end() ? std::uint16_t{0} : it->second;
}

Gx3Measurement Microstrain3dmGx3Twin::measurement(const sim::AhrsSample& s, double t_s) const {
  Gx3Measurement m;
  for (int i = 0; i < 3; ++i) {
    m.acceleration_g[i] = to_float(s.specific_force_m_s2(i) / kStandardGravity_m_s2);
    m.angular_rate_rad_s[i] = to_float(s.angular_rate_rad_s(i));
    m.magnetic_field_G[i] = to_float(s.magnetic_field_T(i) * kGaussPerTesla);
  }
  sim::EulerAngles attitude = s.euler;
  if (params_.magnetic_heading) attitude.psi_rad = sim::wrap_angle_rad(attitude.psi_rad - declination_rad_);
  const sim::Matrix3 ned_to_sensor = sim::rotation_from_euler(attitude).transpose();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.orientation[3 * r + c] = to_float(ned_to_sensor(r, c));
  const double ticks = std::floor(std::max(0.0, t_s - boot_start_s_) * gx3::kTimerTicksPerSecond + 1e-6);
  m.timer_ticks = static_cast<std::uint32_t>(static_cast<std::uint64_t>(ticks) & 0xFFFFFFFFu);  // wraps
  return m;
}

void Microstrain3dmGx3Twin::receive(const std::uint8_t* data, std::size_t n, double t_s, const DeviceWorld& world) {
  if (n == 0) return;
  counters_.bytes_in += n;
  if (booting(t_s) || !line_baud_ok_) {  // nobody listening, or unreadable at this speed
    counters_.discarded_bytes += n;
    return;
  }
  rx_.insert(rx_.end(), data, data + n);
  last_rx_s_ = t_s;
  parse_commands(t_s, world);
}

void Microstrain3dmGx3Twin::parse_commands(double t_s, const DeviceWorld& world) {
  std::size_t pos = 0;
  while (pos < rx_.size()) {
    const CommandSpec* spec = command_spec(rx_[pos]);
    if (spec == nullptr) {  // unknown command byte: ignored
      decoded_request(t_s, "ignored unknown command byte {:02X}", rx_[pos]);
      ++pos;
      ++counters_.discarded_bytes;
      continue;
    }
    const std::size_t available = rx_.size() - pos;
    bool confirmed = true;
    for (std::size_t i = 0; i < spec->confirmation.size() && i + 1 < available; ++i)
      confirmed = confirmed && rx_[pos + 1 + i] == spec->confirmation[i];
    if (!confirmed) {  // wrong confirmation bytes: no reply; look for a command in what follows
      ++counters_.bad_requests;
      log_event(t_s, "bad_command", fmt::format("0x{:02X} with wrong confirmation bytes: ignored", rx_[pos]));
      decoded_request(t_s, "rejected {:02X}: wrong confirmation bytes, no reply", rx_[pos]);
      ++pos;
      ++counters_.discarded_bytes;
      continue;
    }
    if (available < spec->length) break;  // the rest is still on its way
    const std::uint8_t command = rx_[pos];
    handle_command(rx_.data() + pos, t_s, world);
    pos += spec->length;
    if (command == gx3::kSoftReset) {  // rebooting: whatever followed is lost
      counters_.discarded_bytes += rx_.size() - pos;
      pos = rx_.size();
    }
  }
  rx_.erase(rx_.begin(), rx_.begin() + static_cast<std::ptrdiff_t>(pos));
}

void Microstrain3dmGx3Twin::handle_command(const std::uint8_t* command, double t_s, const DeviceWorld& world) {
  ++counters_.requests;
  switch (command[0]) {
    case gx3::kFirmwareVersion:
      decoded_request(t_s, "E9 firmware version read");
      reply(gx3_firmware_reply(static_cast<std::uint32_t>(params_.firmware_version)), t_s,
            decoded_text("E9 reply firmware {}", static_cast<std::uint32_t>(params_.firmware_version)));
      return;
    case gx3::kReadEeprom: {
      const std::uint16_t address = get_be16(command + 2);
      decoded_request(t_s, "E5 EEPROM read 0x{:04X}", address);
      reply(gx3_eeprom_reply(gx3::kReadEeprom, eeprom_word(address)), t_s,
            decoded_text("E5 reply 0x{:04X} = 0x{:04X}", address, eeprom_word(address)));
      return;
    }
    case gx3::kWriteEeprom: {
      const auto address = static_cast<std::uint16_t>(get_be16(command + 4) & ~1u);
      const std::uint16_t word = get_be16(command + 6);
      eeprom_[address] = word;
      log_event(t_s, "eeprom_write", fmt::format("0x{:04X} = 0x{:04X}", address, word));
      decoded_request(t_s, "E4 EEPROM write 0x{:04X} = 0x{:04X}", address, word);
      reply(gx3_eeprom_reply(gx3::kWriteEeprom, eeprom_word(address)), t_s,
            decoded_text("E4 reply 0x{:04X} = 0x{:04X}", address, eeprom_word(address)));
      return;
    }
    case gx3::kSoftReset:
      decoded_request(t_s, "FE soft reset: silent for {:.2f} s", params_.boot_time_s);
      soft_reset(t_s);
      return;
    case gx3::kAccelRateMagOrientation: {
      const sim::AhrsSample s = model_.sample(world.truth, last_sample_s_ < 0.0 ? 0.0 : std::max(0.0, t_s - last_sample_s_));
      last_sample_s_ = t_s;
      const Gx3Measurement m = measurement(s, t_s);
      decoded_request(t_s, "CC poll");
      // DUNE's Euler angles from the matrix (R = I): roll atan2(M23, M33), pitch -asin(M13), yaw atan2(M12, M11).
      const auto& o = m.orientation;
      constexpr double kDeg = 180.0 / 3.14159265358979323846;
      const double roll = std::atan2(o[5], o[8]) * kDeg, pitch = -std::asin(std::clamp(o[2], -1.0f, 1.0f)) * kDeg,
                   yaw = std::atan2(o[1], o[0]) * kDeg;
      report_measurement(t_s, "roll_deg", roll);
      report_measurement(t_s, "pitch_deg", pitch);
      report_measurement(t_s, "heading_deg", yaw);  // magnetic when the device is set so, as on the wire
      std::string decoded;
      if (decoding()) {
        decoded = decoded_text(
            "CC accel=({:+.4f},{:+.4f},{:+.4f}) g rate=({:+.4f},{:+.4f},{:+.4f}) rad/s mag=({:+.3f},{:+.3f},{:+.3f}) G "
            "euler=({:+.2f},{:+.2f},{:+.2f}) deg timer={}",
            m.acceleration_g[0], m.acceleration_g[1], m.acceleration_g[2], m.angular_rate_rad_s[0], m.angular_rate_rad_s[1],
            m.angular_rate_rad_s[2], m.magnetic_field_G[0], m.magnetic_field_G[1], m.magnetic_field_G[2], roll, pitch, yaw,
            m.timer_ticks);
      }
      reply(gx3_cc_reply(m), t_s, std::move(decoded));
      return;
    }
    default: return;
  }
}

void Microstrain3dmGx3Twin::soft_reset(double t_s) {
  boot_start_s_ = t_s;
  log_event(t_s, "soft_reset", fmt::format("rebooting, silent for {:.2f} s; EEPROM kept", params_.boot_time_s));
}

void Microstrain3dmGx3Twin::reply(std::vector<std::uint8_t> bytes, double t_request_s, std::string decoded) {
  const double t_send_s = t_request_s + params_.reply_latency_s;
  send(t_send_s, std::move(bytes), std::move(decoded));
}

void Microstrain3dmGx3Twin::advance(double t_s, double, const DeviceWorld&) {
  if (!rx_.empty() && t_s - last_rx_s_ >= params_.command_timeout_s) {
    ++counters_.bad_requests;
    counters_.discarded_bytes += rx_.size();
    log_event(t_s, "bad_command", fmt::format("incomplete 0x{:02X} command ({} bytes) timed out", rx_[0], rx_.size()));
    decoded_request(t_s, "rejected {:02X}: incomplete command ({} bytes) timed out", rx_[0], rx_.size());
    rx_.clear();
  }
}

void Microstrain3dmGx3Twin::on_port_reopened(double t_s) {
  // Replies still queued belong to the closed port; a new session must start clean.
  counters_.discarded_bytes += rx_.size();
  rx_.clear();
  discard_unsent();
  log_event(t_s, "port_reopened", booting(t_s) ? "device still booting" : "device ready");
}

void Microstrain3dmGx3Twin::on_baud_changed(int baud, double t_s) {
  line_baud_ok_ = baud == default_baud();
  rx_.clear();
  if (!line_baud_ok_) log_event(t_s, "baud_mismatch", fmt::format("line at {} baud, device at {}: commands unreadable", baud, default_baud()));
}

void Microstrain3dmGx3Twin::reset(double t_s) {
  boot_start_s_ = t_s;
  rx_.clear();
  discard_unsent();
  log_event(t_s, "power_cycle", fmt::format("booting for {:.2f} s; EEPROM kept", params_.boot_time_s));
}

}  // namespace lauv::shim
