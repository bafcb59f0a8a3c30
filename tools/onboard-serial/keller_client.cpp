#include "keller_client.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include <fmt/format.h>

namespace lauv::onboard_serial {

namespace {
constexpr std::uint8_t kAddress = 250;  // transparent: any single device answers it
constexpr std::uint8_t kInitialise = 48, kSerialNumber = 69, kReadChannel = 73, kZeroPoint = 95;
constexpr std::uint8_t kChannelP1 = 1, kChannelTob1 = 4;
constexpr std::uint8_t kExceptionNotInitialised = 32;
constexpr std::size_t kFrameOverhead = 4;  // ADDR FUNC CRC_H CRC_L
constexpr float kStandardGravityFloat_m_s2 = 9.80665f;  // in float, as the driver computes depth

float be_float(const std::uint8_t* p) {
  const std::uint32_t bits =
      (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
  return std::bit_cast<float>(bits);
}

bool crc_ok(const std::vector<std::uint8_t>& frame) {
  if (frame.size() < kFrameOverhead) return false;
  const std::uint16_t crc = keller_crc16(frame.data(), frame.size() - 2);
  return frame[frame.size() - 2] == (crc >> 8) && frame[frame.size() - 1] == (crc & 0xFF);
}
}  // namespace

std::uint16_t keller_crc16(const std::uint8_t* data, std::size_t n) {
  std::uint16_t crc = 0xFFFF;
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint16_t>(crc ^ data[i]);
    for (int bit = 0; bit < 8; ++bit)
      crc = static_cast<std::uint16_t>((crc & 1u) ? (crc >> 1) ^ 0xA001u : crc >> 1);
  }
  return crc;
}

std::vector<std::uint8_t> keller_frame(std::uint8_t function, const std::vector<std::uint8_t>& data, std::uint8_t address) {
  std::vector<std::uint8_t> frame{address, function};
  for (const std::uint8_t b : data) frame.push_back(b);
  const std::uint16_t crc = keller_crc16(frame.data(), frame.size());
  frame.push_back(static_cast<std::uint8_t>(crc >> 8));  // high byte first (not Modbus order)
  frame.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  return frame;
}

float keller_depth_m(float p1_bar, float water_density_kg_m3) {
  return p1_bar * 100000.0f / (kStandardGravityFloat_m_s2 * water_density_kg_m3);
}

KellerClient::KellerClient(SerialPort& port, const KellerSettings& settings, RunLog& log)
    : port_(port), settings_(settings), log_(log) {}

std::size_t KellerClient::reply_data_bytes(std::uint8_t function) {
  switch (function) {
    case kInitialise: return 6;
    case kSerialNumber: return 4;
    case kReadChannel: return 5;
    case kZeroPoint: return 1;
    default: return 6;  // DUNE's parser takes 6 for any other function
  }
}

std::optional<std::vector<std::uint8_t>> KellerClient::transact(std::uint8_t function,
                                                                const std::vector<std::uint8_t>& data,
                                                                std::size_t data_bytes) {
  port_.flush_input();
  const std::vector<std::uint8_t> request = keller_frame(function, data, kAddress);
  port_.write_all(request);
  const std::size_t echo_n = settings_.local_echo ? request.size() : 0;
  std::vector<std::uint8_t> rx;
  const double echo_deadline_s = monotonic_now_s() + settings_.echo_timeout_s;
  while (rx.size() < echo_n && monotonic_now_s() < echo_deadline_s) {
    const auto bytes = port_.read_some(0.02);
    rx.insert(rx.end(), bytes.begin(), bytes.end());
  }
  // A missing, short or different echo: DUNE counts it and skips the request.
  if (echo_n > 0 && (rx.size() < echo_n || !std::equal(request.begin(), request.end(), rx.begin()))) return std::nullopt;
  rx.erase(rx.begin(), rx.begin() + static_cast<std::ptrdiff_t>(echo_n));
  double gap_deadline_s = monotonic_now_s() + settings_.reply_gap_timeout_s;
  for (;;) {
    const bool exception = rx.size() >= 2 && (rx[1] & 0x80u);
    const std::size_t want = kFrameOverhead + (exception ? 1 : data_bytes);
    if (rx.size() >= want) {
      rx.resize(want);
      if (!crc_ok(rx) || rx[0] != kAddress) return std::nullopt;
      if (exception) throw DeviceError("keller", fmt::format("F{} answered with exception {}", function, rx[2]));
      return std::vector<std::uint8_t>(rx.begin() + 2, rx.end() - 2);
    }
    if (monotonic_now_s() >= gap_deadline_s) return std::nullopt;
    const auto bytes = port_.read_some(0.02);
    if (!bytes.empty()) gap_deadline_s = monotonic_now_s() + settings_.reply_gap_timeout_s;
    rx.insert(rx.end(), bytes.begin(), bytes.end());
  }
}

void KellerClient::start_up(double timeout_s) {
  const double deadline_s = monotonic_now_s() + timeout_s;
  std::optional<std::vector<std::uint8_t>> identity;
  while (!(identity = transact(kInitialise, {}, reply_data_bytes(kInitialise)))) {
    if (monotonic_now_s() >= deadline_s)
      throw DeviceError("keller", fmt::format("unable to initialize the device on {}: no valid F48 reply (with its "
                                              "local echo) within {:.0f} s", port_.path(), timeout_s));
    sleep_s(0.2);
  }
  const auto serial = transact(kSerialNumber, {}, reply_data_bytes(kSerialNumber));
  if (!serial) throw DeviceError("keller", "no valid F69 (serial number) reply");
  const std::uint32_t serial_number = (std::uint32_t{(*serial)[0]} << 24) | (std::uint32_t{(*serial)[1]} << 16) |
                                      (std::uint32_t{(*serial)[2]} << 8) | std::uint32_t{(*serial)[3]};
  log_.write("startup", {{"device", "keller"},
                         {"step", "initialised"},
                         {"class", (*identity)[0]},
                         {"firmware", fmt::format("{}/{}", (*identity)[2], (*identity)[3])},
                         {"serial_number", serial_number}});
  if (settings_.zero_at_start) {
    // DUNE zeroes P1 once, on the first sign that the vehicle is at the surface; this
    // stand-in starts there, so P1 becomes gauge pressure relative to the air.
    if (!transact(kZeroPoint, {0}, reply_data_bytes(kZeroPoint))) throw DeviceError("keller", "no valid F95 reply");
    log_.write("startup", {{"device", "keller"}, {"step", "P1 zeroed (F95 CMD 0)"}});
  }
  const double now_s = monotonic_now_s();
  last_valid_reply_s_ = now_s;
  next_cycle_s_ = now_s;
}

void KellerClient::begin(const Exchange& exchange, double now_s) {
  current_ = exchange;
  port_.flush_input();
  request_ = keller_frame(exchange.function, exchange.data, kAddress);
  port_.write_all(request_);
  rx_.clear();
  phase_ = settings_.local_echo ? Phase::kEcho : Phase::kReply;
  phase_deadline_s_ = now_s + (settings_.local_echo ? settings_.echo_timeout_s : settings_.reply_gap_timeout_s);
}

void KellerClient::finish(const std::vector<std::uint8_t>& reply, double now_s) {
  phase_ = Phase::kIdle;
  if (!crc_ok(reply) || reply[0] != kAddress) {
    ++crc_errors_;
    return;
  }
  last_valid_reply_s_ = now_s;
  if (reply[1] & 0x80u) {
    ++exceptions_;
    log_.write("warning", {{"device", "keller"}, {"what", fmt::format("F{} exception {}", current_.function, reply[2])}});
    if (reply[2] == kExceptionNotInitialised) {  // the device lost power: initialise again first
      queue_.push_front({kSerialNumber, {}});
      queue_.push_front({kInitialise, {}});
    }
    return;
  }
  if (current_.function != kReadChannel) return;
  const float value = be_float(reply.data() + 2);
  if (std::isnan(value)) return;  // dropped, as DUNE does (but still data received)
  if (current_.data[0] == kChannelP1) {
    pending_.t_s = now_s;
    pending_.pressure_bar = value;
    pending_.depth_m = keller_depth_m(value, settings_.water_density_kg_m3);
    last_sample_ = pending_;
    ++samples_;
  } else if (current_.data[0] == kChannelTob1 && last_sample_) {
    last_sample_->temperature_degC = value;
    pending_.temperature_degC = value;
  }
}

void KellerClient::service(double now_s) {
  if (phase_ != Phase::kIdle) {
    const auto bytes = port_.read_available();
    rx_.insert(rx_.end(), bytes.begin(), bytes.end());
    if (phase_ == Phase::kEcho) {
      if (rx_.size() >= request_.size()) {
        if (!std::equal(request_.begin(), request_.end(), rx_.begin())) {
          ++echo_mismatches_;  // DUNE counts a fault and skips the request
          phase_ = Phase::kIdle;
          return;
        }
        rx_.erase(rx_.begin(), rx_.begin() + static_cast<std::ptrdiff_t>(request_.size()));
        phase_ = Phase::kReply;
        phase_deadline_s_ = now_s + settings_.reply_gap_timeout_s;
      } else if (now_s >= phase_deadline_s_) {
        ++echo_timeouts_;
        phase_ = Phase::kIdle;
        return;
      }
    }
    if (phase_ == Phase::kReply) {
      if (!bytes.empty()) phase_deadline_s_ = now_s + settings_.reply_gap_timeout_s;
      const bool exception = rx_.size() >= 2 && (rx_[1] & 0x80u);
      const std::size_t want = kFrameOverhead + (exception ? 1 : reply_data_bytes(current_.function));
      if (rx_.size() >= want) {
        rx_.resize(want);
        finish(rx_, now_s);
      } else if (now_s >= phase_deadline_s_) {
        ++reply_timeouts_;  // the sample is skipped silently
        phase_ = Phase::kIdle;
      }
    }
    if (phase_ != Phase::kIdle) return;
  }
  if (queue_.empty() && now_s >= next_cycle_s_) {
    queue_.push_back({kReadChannel, {kChannelP1}});
    queue_.push_back({kReadChannel, {kChannelTob1}});
    next_cycle_s_ += settings_.sample_period_s;
    if (next_cycle_s_ < now_s) next_cycle_s_ = now_s + settings_.sample_period_s;
  }
  if (!queue_.empty()) {
    const Exchange next = queue_.front();
    queue_.pop_front();
    begin(next, now_s);
  }
}

nlohmann::ordered_json KellerClient::counters() const {
  return {{"samples", samples_},           {"echo_timeouts", echo_timeouts_}, {"echo_mismatches", echo_mismatches_},
          {"reply_timeouts", reply_timeouts_}, {"crc_errors", crc_errors_},   {"exceptions", exceptions_}};
}

}  // namespace lauv::onboard_serial
