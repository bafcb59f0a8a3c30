#include "gx3_client.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include <fmt/format.h>

namespace lauv::onboard_serial {

namespace {
constexpr std::uint8_t kGx3CmdVersion = 0xE9, kGx3CmdReadWord = 0xE5, kGx3CmdWriteWord = 0xE4, kGx3CmdSoftReset = 0xFE,
                       kGx3CmdSample = 0xCC;
constexpr std::uint16_t kHardIronFirstAddress = 0x0400;
constexpr double kStandardGravity_m_s2 = 9.80665;
constexpr double kTimerHz = 62500.0;

float be_float(const std::vector<std::uint8_t>& p, std::size_t at) {
  const std::uint32_t bits = (std::uint32_t{p[at]} << 24) | (std::uint32_t{p[at + 1]} << 16) |
                             (std::uint32_t{p[at + 2]} << 8) | std::uint32_t{p[at + 3]};
  return std::bit_cast<float>(bits);
}
}  // namespace

bool gx3_checksum_ok(const std::vector<std::uint8_t>& reply) {
  if (reply.size() < 3) return false;
  std::uint16_t sum = 0;
  for (std::size_t i = 0; i + 2 < reply.size(); ++i) sum = static_cast<std::uint16_t>(sum + reply[i]);
  return reply[reply.size() - 2] == (sum >> 8) && reply[reply.size() - 1] == (sum & 0xFF);
}

std::optional<Gx3Sample> parse_gx3_cc_frame(const std::vector<std::uint8_t>& frame, double t_s) {
  if (frame.size() != kGx3CcReplyBytes || frame[0] != kGx3CmdSample || !gx3_checksum_ok(frame)) return std::nullopt;
  Gx3Sample s;
  s.t_s = t_s;
  for (std::size_t i = 0; i < 3; ++i) {
    s.acceleration_m_s2[i] = kStandardGravity_m_s2 * be_float(frame, 1 + 4 * i);
    s.angular_rate_rad_s[i] = be_float(frame, 13 + 4 * i);
    s.magnetic_field_G[i] = be_float(frame, 25 + 4 * i);
  }
  const auto m = [&](int row, int column) {  // 1-based, row-major from offset 37
    return static_cast<double>(be_float(frame, 37 + 4 * static_cast<std::size_t>((row - 1) * 3 + (column - 1))));
  };
  // IMU Rotation Matrix = identity: roll = atan2(M23, M33), pitch = -asin(M13), yaw = atan2(M12, M11).
  s.roll_rad = std::atan2(m(2, 3), m(3, 3));
  s.pitch_rad = -std::asin(std::clamp(m(1, 3), -1.0, 1.0));
  s.yaw_rad = std::atan2(m(1, 2), m(1, 1));
  const std::uint32_t timer = (std::uint32_t{frame[73]} << 24) | (std::uint32_t{frame[74]} << 16) |
                              (std::uint32_t{frame[75]} << 8) | std::uint32_t{frame[76]};
  s.device_time_s = timer / kTimerHz;
  return s;
}

Gx3Client::Gx3Client(SerialPort& port, const Gx3Settings& settings, RunLog& log)
    : port_(port), settings_(settings), log_(log) {}

std::optional<std::vector<std::uint8_t>> Gx3Client::command(const std::vector<std::uint8_t>& bytes, std::size_t reply_n,
                                                            double timeout_s) {
  port_.write_all(bytes);
  std::vector<std::uint8_t> reply;
  const double deadline_s = monotonic_now_s() + timeout_s;
  while (reply.size() < reply_n && monotonic_now_s() < deadline_s) {
    const auto in = port_.read_some(0.02);
    reply.insert(reply.end(), in.begin(), in.end());
  }
  if (reply.size() != reply_n || reply[0] != bytes[0] || !gx3_checksum_ok(reply)) return std::nullopt;
  return reply;
}

bool Gx3Client::hard_iron_matches() {
  bool matches = true;
  for (std::size_t k = 0; k < settings_.hard_iron_words.size(); ++k) {
    const auto address = static_cast<std::uint16_t>(kHardIronFirstAddress + 2 * k);
    const auto reply = command({kGx3CmdReadWord, 0x00, static_cast<std::uint8_t>(address >> 8),
                                static_cast<std::uint8_t>(address & 0xFF)}, 5, 1.0);
    if (!reply) return false;
    const auto word = static_cast<std::uint16_t>(((*reply)[1] << 8) | (*reply)[2]);
    if (word != settings_.hard_iron_words[k]) matches = false;
  }
  return matches;
}

void Gx3Client::start_up(double timeout_s) {
  const double deadline_s = monotonic_now_s() + timeout_s;
  for (int attempt = 0;; ++attempt) {
    std::optional<std::vector<std::uint8_t>> version;
    while (!(version = command({kGx3CmdVersion}, 7, 1.0))) {
      if (monotonic_now_s() >= deadline_s)
        throw DeviceError("ahrs", fmt::format("activation timeout - synchronize with device on {} (no valid E9 reply "
                                              "within {:.0f} s)", port_.path(), timeout_s));
      port_.flush_input();  // a late or broken reply must not shift the next one
    }
    const std::uint32_t firmware = (std::uint32_t{(*version)[1]} << 24) | (std::uint32_t{(*version)[2]} << 16) |
                                   (std::uint32_t{(*version)[3]} << 8) | std::uint32_t{(*version)[4]};
    log_.write("startup", {{"device", "ahrs"}, {"step", "synchronised"}, {"firmware", firmware}});
    if (hard_iron_matches()) break;
    if (attempt > 0) throw DeviceError("ahrs", "hard-iron offsets still differ after writing them");
    for (std::size_t k = 0; k < settings_.hard_iron_words.size(); ++k) {
      const auto address = static_cast<std::uint16_t>(kHardIronFirstAddress + 2 * k);
      const std::uint16_t value = settings_.hard_iron_words[k];
      if (!command({kGx3CmdWriteWord, 0xC1, 0x29, 0x00, static_cast<std::uint8_t>(address >> 8),
                    static_cast<std::uint8_t>(address & 0xFF), static_cast<std::uint8_t>(value >> 8),
                    static_cast<std::uint8_t>(value & 0xFF)}, 5, 1.0))
        throw DeviceError("ahrs", fmt::format("no reply to the EEPROM write at 0x{:04X}", address));
    }
    port_.write_all(std::vector<std::uint8_t>{kGx3CmdSoftReset, 0x9E, 0x3A});
    log_.write("startup", {{"device", "ahrs"}, {"step", "hard-iron written, soft reset"}});
    port_.close();
    sleep_s(settings_.boot_wait_s);
    port_.open(2.0);
  }
  log_.write("startup", {{"device", "ahrs"}, {"step", "hard-iron offsets match, polling"}});
  next_poll_s_ = monotonic_now_s();
}

void Gx3Client::service(double now_s) {
  if (polling_) {
    const auto in = port_.read_available();
    if (!in.empty() && rx_.empty()) first_byte_s_ = now_s;
    rx_.insert(rx_.end(), in.begin(), in.end());
    if (rx_.size() >= kGx3CcReplyBytes) {
      polling_ = false;
      if (auto sample = parse_gx3_cc_frame(rx_, now_s)) {
        last_sample_ = *sample;
        ++frames_;
      } else {
        ++bad_frames_;  // wrong length, wrong first byte or bad checksum: dropped
      }
    } else if (rx_.empty() && now_s - poll_sent_s_ >= settings_.first_byte_timeout_s) {
      polling_ = false;
      ++timeouts_;
    } else if (!rx_.empty() && now_s - first_byte_s_ >= settings_.rest_timeout_s) {
      polling_ = false;
      ++bad_frames_;
    }
    if (polling_) return;
  }
  if (now_s < next_poll_s_) return;
  rx_.clear();
  port_.write_all(std::vector<std::uint8_t>{kGx3CmdSample});
  polling_ = true;
  poll_sent_s_ = now_s;
  ++polls_;
  next_poll_s_ += settings_.poll_period_s;
  if (next_poll_s_ < now_s) next_poll_s_ = now_s + settings_.poll_period_s;
}

nlohmann::ordered_json Gx3Client::counters() const {
  return {{"polls", polls_}, {"frames", frames_}, {"timeouts", timeouts_}, {"bad_frames", bad_frames_}};
}

}  // namespace lauv::onboard_serial
