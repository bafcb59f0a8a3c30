#include "scrtv4_client.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

namespace lauv::onboard_serial {

namespace {
constexpr std::uint8_t kScrtCmdState = 0x01, kScrtCmdParamsCon = 0x02, kScrtCmdParamsEff = 0x04, kScrtCmdServoSet = 0x09,
                       kScrtCmdCheckFuses = 0x0C;
constexpr std::size_t kStateBlockBytes = 12;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

unsigned le16(const std::vector<std::uint8_t>& p, std::size_t at) { return p[at] | (unsigned{p[at + 1]} << 8); }
}  // namespace

std::uint8_t scrtv4_demand(double angle_rad, int direction, double excursion_min_deg, double excursion_max_deg,
                           int demand_resolution) {
  const double device_deg = std::clamp(direction * angle_rad * kDegPerRad, -excursion_min_deg, excursion_max_deg);
  const double demand = std::round((device_deg + excursion_min_deg) * demand_resolution /
                                   (excursion_min_deg + excursion_max_deg));
  return static_cast<std::uint8_t>(std::clamp(demand, 0.0, static_cast<double>(demand_resolution)));
}

Scrtv4Client::Scrtv4Client(SerialPort& port, const Scrtv4Settings& settings, RunLog& log)
    : port_(port), settings_(settings), log_(log), link_(port) {}

bool Scrtv4Client::start_up_pass() {
  const double wait_s = settings_.step_timeout_s;
  link_.send(kScrtCmdState, {0});
  link_.send(kScrtCmdCheckFuses);
  const auto fuses = link_.await(kScrtCmdCheckFuses, wait_s);
  if (!fuses) return false;
  if (!fuses->payload.empty() && fuses->payload[0] != 0)
    log_.write("warning", {{"device", "scrtv4"}, {"what", "CHECK_FUSES reports blown fuses"}});

  link_.send(kScrtCmdParamsCon);
  const auto constants = link_.await(kScrtCmdParamsCon, wait_s);
  if (!constants) return false;
  if (constants->payload.size() < 7)
    throw DeviceError("scrtv4", fmt::format("PARAMS_CON has {} bytes, expected 7", constants->payload.size()));
  limits_.demand_resolution = constants->payload[6];

  link_.send(kScrtCmdParamsEff);
  const auto effective = link_.await(kScrtCmdParamsEff, wait_s);
  if (!effective) return false;
  if (effective->payload.size() < 34)
    throw DeviceError("scrtv4", fmt::format("PARAMS_EFF has {} bytes, expected at least 34", effective->payload.size()));
  for (std::size_t i = 0; i < kServoCount; ++i) {
    limits_.excursion_min_deg[i] = le16(effective->payload, 18 + 2 * i);
    limits_.excursion_max_deg[i] = le16(effective->payload, 26 + 2 * i);
    // DUNE divides by E- + E+ (the spec's first pitfall): refuse what it could not fly with.
    if (limits_.excursion_min_deg[i] + limits_.excursion_max_deg[i] <= 0.0 || limits_.demand_resolution == 0)
      throw DeviceError("scrtv4", fmt::format("servo {}: excursions {}/{} deg with R = {} are unusable", i,
                                              limits_.excursion_min_deg[i], limits_.excursion_max_deg[i],
                                              limits_.demand_resolution));
  }
  command({0.0, 0.0, 0.0, 0.0});

  link_.send(kScrtCmdState, {settings_.state_rate_Hz});
  return link_.await(kScrtCmdState, wait_s).has_value();
}

void Scrtv4Client::start_up(double timeout_s) {
  const double deadline_s = monotonic_now_s() + timeout_s;
  while (!start_up_pass()) {
    ++startup_timeouts_;
    if (monotonic_now_s() >= deadline_s)
      throw DeviceError("scrtv4", fmt::format("start-up not completed within {:.0f} s on {} (no reply)", timeout_s,
                                              port_.path()));
  }
  log_.write("startup", {{"device", "scrtv4"},
                         {"step", "STATE stream on"},
                         {"R", limits_.demand_resolution},
                         {"excursion_min_deg", limits_.excursion_min_deg},
                         {"excursion_max_deg", limits_.excursion_max_deg}});
  last_state_s_ = monotonic_now_s();
}

void Scrtv4Client::command(const ServoAngles& angles_rad) {
  if (limits_.demand_resolution == 0) return;  // limits unknown yet
  for (std::size_t i = 0; i < kServoCount; ++i) {
    const std::uint8_t demand = scrtv4_demand(angles_rad[i], settings_.servo_directions[i], limits_.excursion_min_deg[i],
                                              limits_.excursion_max_deg[i], limits_.demand_resolution);
    link_.send(kScrtCmdServoSet, {static_cast<std::uint8_t>(i), demand});
    ++servo_sets_;
  }
}

void Scrtv4Client::service(double now_s) {
  for (const auto& frame : link_.receive_now()) {
    if (frame.command != kScrtCmdState) continue;
    if (frame.payload.size() < kServoCount * kStateBlockBytes) {
      ++short_state_frames_;  // DUNE would parse stale bytes; we refuse them
      continue;
    }
    Scrtv4State s;
    s.t_s = now_s;
    for (std::size_t i = 0; i < kServoCount; ++i) {
      const std::size_t block = i * kStateBlockBytes;
      const double position_deg = le16(frame.payload, block + 4);
      s.angle_rad[i] = (position_deg - limits_.excursion_min_deg[i]) / kDegPerRad * settings_.servo_directions[i];
      s.current_A[i] = le16(frame.payload, block + 10) / 1000.0;
    }
    last_state_ = s;
    last_state_s_ = now_s;
    ++state_frames_;
  }
}

nlohmann::ordered_json Scrtv4Client::counters() const {
  return {{"servo_sets", servo_sets_},
          {"state_frames", state_frames_},
          {"short_state_frames", short_state_frames_},
          {"startup_timeouts", startup_timeouts_},
          {"error_frames", link_.error_frames()},
          {"bad_checksums", link_.bad_checksums()}};
}

}  // namespace lauv::onboard_serial
