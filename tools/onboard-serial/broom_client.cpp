#include "broom_client.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace lauv::onboard_serial {

namespace {
constexpr std::uint8_t kBroomCmdVersion = 0x00, kBroomCmdState = 0x01, kBroomCmdActuate = 0x02;
constexpr std::uint8_t kModeRpm = 3;
constexpr int kSetpointLimit = 511;  // 10-bit two's complement

std::int16_t be16(const std::vector<std::uint8_t>& p, std::size_t at) {
  return static_cast<std::int16_t>((p[at] << 8) | p[at + 1]);
}

void put_le16(std::vector<std::uint8_t>& out, int v) {
  const auto u = static_cast<std::uint16_t>(v);
  out.push_back(static_cast<std::uint8_t>(u & 0xFF));
  out.push_back(static_cast<std::uint8_t>(u >> 8));
}

// DCYC, IADC and ERPM share one layout: u16 max, u8 increment, three int16 "NegL".
std::vector<std::uint8_t> limit_area(int max, int increment, int a, int b, int c) {
  std::vector<std::uint8_t> out;
  put_le16(out, max);
  out.push_back(static_cast<std::uint8_t>(increment));
  put_le16(out, a);
  put_le16(out, b);
  put_le16(out, c);
  return out;
}

struct ConfigArea {
  std::uint8_t command;
  const char* name;
  std::vector<std::uint8_t> bytes;  // what DUNE writes on lauv-xplore-1
};

std::vector<ConfigArea> lauv_config_areas() {
  return {
      {0x03, "general", {0, 30, 85, 75, 100, 50}},
      {0x04, "DCYC", limit_area(511, 1, 0, 0, 0)},
      {0x05, "IADC", limit_area(173, 2, 82, -272, -610)},
      {0x06, "ERPM", limit_area(2400, 10, -381, 329, -331)},
  };
}
}  // namespace

std::array<std::uint8_t, 2> broom_actuate_payload(double rpm, const BroomSettings& settings) {
  const double u = std::clamp(rpm / settings.max_rotor_rpm, -1.0, 1.0);
  const int rpm_int = static_cast<int>(std::trunc(u * settings.max_rotor_rpm));
  int a = std::clamp(rpm_int * settings.pole_pairs / 100, -kSetpointLimit, kSetpointLimit);  // electrical rpm / 100
  if (settings.inverted_rotation) a = -a;
  const auto bits = static_cast<unsigned>(a) & 0x3FFu;
  return {static_cast<std::uint8_t>((kModeRpm << 6) | (bits >> 8)), static_cast<std::uint8_t>(bits & 0xFF)};
}

BroomClient::BroomClient(SerialPort& port, const BroomSettings& settings, RunLog& log)
    : port_(port), settings_(settings), log_(log), link_(port) {}

bool BroomClient::probe_baud(int baud) {
  port_.reopen_at(baud);
  port_.write_all(std::vector<std::uint8_t>(10, 0x00));
  sleep_s(0.1);
  port_.flush_input();
  port_.write_all(std::vector<std::uint8_t>{0x00});
  const std::vector<std::uint8_t> answer = port_.read_some(0.1);
  const bool accepted = !answer.empty() && answer.front() == kLuclSync;
  // The rest of the error frame(s) the stray zeros provoked is not a reply to anything.
  sleep_s(0.05);
  port_.flush_input();
  link_.clear();
  return accepted;
}

void BroomClient::check_config_area(std::uint8_t command, const std::vector<std::uint8_t>& wanted, double deadline_s) {
  for (;;) {
    if (monotonic_now_s() >= deadline_s)
      throw DeviceError(port_.device_name(), fmt::format("no reply to the configuration read 0x{:02X}", command));
    link_.send(command);
    const auto stored = link_.await(command, settings_.reply_timeout_s);
    if (!stored) continue;
    if (stored->payload.size() != wanted.size())
      throw DeviceError(port_.device_name(), fmt::format("configuration area 0x{:02X}: data size doesn't match ({} bytes, "
                                                         "expected {})", command, stored->payload.size(), wanted.size()));
    if (stored->payload == wanted) {
      log_.write("startup", {{"device", "broom"}, {"step", fmt::format("config 0x{:02X} up to date", command)}});
      return;
    }
    link_.send(command, wanted);
    if (link_.await(command, settings_.reply_timeout_s)) {  // DUNE does not check the echo's content
      log_.write("startup", {{"device", "broom"}, {"step", fmt::format("config 0x{:02X} rewritten", command)}});
      return;
    }
  }
}

void BroomClient::start_up(double timeout_s) {
  const double deadline_s = monotonic_now_s() + timeout_s;
  std::optional<int> baud;
  while (!baud) {
    for (const int candidate : settings_.probe_bauds) {
      if (probe_baud(candidate)) {
        baud = candidate;
        break;
      }
    }
    if (!baud && monotonic_now_s() >= deadline_s)
      throw DeviceError("broom", fmt::format("no answer to the baud probe on {} within {:.0f} s", port_.path(), timeout_s));
  }
  log_.write("startup", {{"device", "broom"}, {"step", "baud probe answered"}, {"baud", *baud}});

  std::optional<LuclFrame> version;
  while (!version) {
    if (monotonic_now_s() >= deadline_s)
      throw DeviceError("broom", fmt::format("no VERSION reply within {:.0f} s", timeout_s));
    link_.send(kBroomCmdVersion);
    version = link_.await(kBroomCmdVersion, 1.0);
  }
  std::string version_text = "invalid";
  const auto& v = version->payload;
  if (v.size() == 3) version_text = fmt::format("{}.{}.{}", v[0], v[1], v[2]);
  if (v.size() == 2) version_text = fmt::format("{}.{}", v[0], v[1]);
  if (v.size() == 1) version_text = fmt::format("{}.{}.{}", v[0] >> 5, (v[0] >> 2) & 7, v[0] & 3);
  log_.write("startup", {{"device", "broom"}, {"step", "version"}, {"version", version_text}});

  for (const auto& area : lauv_config_areas()) check_config_area(area.command, area.bytes, deadline_s);
  log_.write("startup", {{"device", "broom"}, {"step", "setup completed"}});
  const double now_s = monotonic_now_s();
  last_valid_reply_s_ = now_s;
  next_actuate_s_ = now_s;
  next_state_s_ = now_s + settings_.state_period_s;
}

void BroomClient::handle(const LuclFrame& frame, double now_s) {
  if (frame.command == kBroomCmdActuate) {
    if (frame.payload.size() == 6) {
      BroomActuateReply r;
      r.t_s = now_s;
      r.motor_voltage_V = be16(frame.payload, 0) * 0.125;
      r.motor_current_A = be16(frame.payload, 2) / 32.0;
      const int sign = settings_.inverted_rotation ? -1 : 1;
      r.rpm = sign * be16(frame.payload, 4) * 10 / settings_.pole_pairs;  // integer, truncating like DUNE
      last_actuate_ = r;
      ++actuate_replies_;
    } else {
      ++wrong_length_;  // still the awaited reply
    }
  } else if (frame.command == kBroomCmdState) {
    if (frame.payload.size() == 8) {
      const auto& p = frame.payload;
      BroomStateReply s;
      s.error_bits = p[0];
      s.mcu_temperature_degC = static_cast<std::int8_t>(p[1]);
      s.bridge_temperature_degC = static_cast<std::int8_t>(p[2]);
      s.motor_temperature_degC = static_cast<std::int8_t>(p[3]);
      s.mcu_voltage_V = p[4] * 0.025;
      s.bridge_voltage_V = p[5] * 0.25;
      s.bridge_current_A = be16(p, 6) * 10.0 / 511.0;
      if (s.error_bits != 0 && s.error_bits != error_mask_)
        log_.write("warning", {{"device", "broom"}, {"what", fmt::format("STATE error bits 0x{:02X}", s.error_bits)}});
      error_mask_ = s.error_bits;
      last_state_ = s;
      ++state_replies_;
    }
  } else {
    return;  // not a reply anything waits for
  }
  if (awaiting_ && *awaiting_ == frame.command) {
    awaiting_.reset();
    last_valid_reply_s_ = now_s;
  }
}

void BroomClient::service(double now_s) {
  for (const auto& frame : link_.receive_now()) handle(frame, now_s);
  if (awaiting_ && now_s >= await_deadline_s_) {
    ++timeouts_;
    awaiting_.reset();
  }
  if (awaiting_) return;
  if (now_s >= next_actuate_s_) {
    const auto payload = broom_actuate_payload(rpm_setpoint_, settings_);
    link_.send(kBroomCmdActuate, {payload[0], payload[1]});
    ++actuates_;
    awaiting_ = kBroomCmdActuate;
    await_deadline_s_ = now_s + settings_.reply_timeout_s;
    next_actuate_s_ += settings_.actuate_period_s;
    if (next_actuate_s_ < now_s) next_actuate_s_ = now_s + settings_.actuate_period_s;  // a slow reply stretches the tick
    return;
  }
  if (now_s >= next_state_s_) {  // after the tick's ACTUATE exchange
    link_.send(kBroomCmdState, {error_mask_});
    awaiting_ = kBroomCmdState;
    await_deadline_s_ = now_s + settings_.reply_timeout_s;
    next_state_s_ = now_s + settings_.state_period_s;
  }
}

nlohmann::ordered_json BroomClient::counters() const {
  return {{"actuate_sent", actuates_},        {"actuate_replies", actuate_replies_}, {"state_replies", state_replies_},
          {"timeouts", timeouts_},            {"wrong_length", wrong_length_},       {"error_frames", link_.error_frames()},
          {"bad_checksums", link_.bad_checksums()}};
}

}  // namespace lauv::onboard_serial
