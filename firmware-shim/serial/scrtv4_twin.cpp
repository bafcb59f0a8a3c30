#include "scrtv4_twin.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "angle_units.h"

namespace lauv::shim {

namespace {

using sim::kDegPerRad;
constexpr double kRawCurrentPerMa = 1.0 / 3.0;  // current ADC counts per mA (bench tool layout)
constexpr double kFeedbackFullScale = 1024.0;   // feedback ADC across the full travel

bool valid_rate(int rate_Hz) { return rate_Hz == 0 || rate_Hz == 1 || rate_Hz == 2 || rate_Hz == 5 || rate_Hz == 10; }

std::uint16_t u16(double v) { return static_cast<std::uint16_t>(std::clamp(std::round(v), 0.0, 65535.0)); }

void put_le16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}

}  // namespace

Scrtv4Twin::Scrtv4Twin(const Scrtv4Params& params, std::uint64_t seed, EventSink* events)
    : LuclDeviceTwin("scrtv4", events, {params.reply_latency_s, params.partial_frame_timeout_s, 64}),
      params_(params),
      random_(seed) {
  reset(0.0);
}

int Scrtv4Twin::resolution() const { return std::clamp(static_cast<int>(std::lround(params_.demand_resolution)), 1, 255); }

int Scrtv4Twin::centre_demand(std::size_t i) const {
  const double e_minus = params_.excursion_min_deg[i], e_plus = params_.excursion_max_deg[i];
  return static_cast<int>(std::lround(e_minus * resolution() / (e_minus + e_plus)));
}

double Scrtv4Twin::target_device_deg(std::size_t i) const {
  const double e_minus = params_.excursion_min_deg[i], e_plus = params_.excursion_max_deg[i];
  return -e_minus + demand_[i] * (e_minus + e_plus) / resolution();
}

void Scrtv4Twin::reset(double t_s) {
  reset_link();
  listening_from_s_ = t_s + params_.boot_time_s;
  for (std::size_t i = 0; i < kServos; ++i) demand_[i] = centre_demand(i);
  setpoints_stale_ = true;
  state_rate_Hz_ = 0.0;
  const int initial = static_cast<int>(std::lround(params_.initial_state_rate_Hz));
  if (initial > 0 && valid_rate(initial)) set_stream_rate(initial, listening_from_s_);
  log_event(t_s, "boot", fmt::format("booting for {:.3f} s", params_.boot_time_s));
}

void Scrtv4Twin::set_stream_rate(double rate_Hz, double t_first_s) {
  state_rate_Hz_ = rate_Hz;
  next_state_s_ = t_first_s;  // the first frame at once, then on the period's grid
}

void Scrtv4Twin::command_servo(std::size_t i, double t_s, const DeviceWorld& world) {
  std::vector<double> fins = world.setpoints.fin_angles_rad;
  if (fins.size() < world.actuators.fin_angles_rad.size()) fins.resize(world.actuators.fin_angles_rad.size(), 0.0);
  if (i < fins.size()) fins[i] = direction(i) * target_device_deg(i) / kDegPerRad;
  command_setpoints(SetpointChange::fins(std::move(fins)), t_s);
}

void Scrtv4Twin::on_frame(const lucl::Frame& f, double t_s, const DeviceWorld& world) {
  const std::size_t n = f.payload.size();
  const auto expect = [&](std::size_t size, const char* name) {
    if (n == size) return true;
    reply_error(lucl::kErrorInvalidArguments, t_s, fmt::format("{} with {} bytes (expects {})", name, n, size));
    return false;
  };
  switch (f.cmd) {
    case kCmdState: {
      if (!expect(1, "STATE")) return;
      const int rate = f.payload[0];
      if (!valid_rate(rate)) return reply_error(lucl::kErrorInvalidArguments, t_s, fmt::format("STATE rate {}", rate));
      ++counters_.requests;
      decoded_request(t_s, "STATE rate {} Hz", rate);
      if (rate != static_cast<int>(state_rate_Hz_)) log_event(t_s, "state_rate", fmt::format("{} Hz", rate));
      set_stream_rate(rate, t_s + params_.reply_latency_s);
      return;
    }
    case kCmdParamsCon:
      if (!expect(0, "PARAMS_CON")) return;
      ++counters_.requests;
      decoded_request(t_s, "PARAMS_CON request");
      return reply(kCmdParamsCon, params_con_payload(), t_s,
                   decoded_text("PARAMS_CON {:.0f} Hz {:.0f} ticks R={}", params_.pwm_frequency_Hz, params_.pwm_period_ticks,
                                resolution()));
    case kCmdParamsEff:
      if (!expect(0, "PARAMS_EFF")) return;
      ++counters_.requests;
      decoded_request(t_s, "PARAMS_EFF request");
      return reply(kCmdParamsEff, params_eff_payload(), t_s,
                   decoded_text("PARAMS_EFF E-={} E+={} deg", fmt::join(params_.excursion_min_deg, "/"),
                                fmt::join(params_.excursion_max_deg, "/")));
    case kCmdCheckFuses: {
      if (!expect(0, "CHECK_FUSES")) return;
      ++counters_.requests;
      const std::uint8_t fuses[] = {static_cast<std::uint8_t>(params_.fuses_ok ? 0 : 1)};
      decoded_request(t_s, "CHECK_FUSES request");
      return reply(kCmdCheckFuses, fuses, t_s, decoded_text("CHECK_FUSES {}", params_.fuses_ok ? "ok" : "bad"));
    }
    case kCmdServoSet: {
      if (!expect(2, "SERVO_SET")) return;
      const std::size_t servo = f.payload[0];
      if (servo >= kServos) return reply_error(lucl::kErrorInvalidArguments, t_s, fmt::format("SERVO_SET servo {}", servo));
      ++counters_.requests;
      demand_[servo] = std::min<int>(f.payload[1], resolution());  // no reply: DUNE ignores CMD 0x09
      command_servo(servo, t_s, world);
      decoded_request(t_s, "SERVO_SET servo {} demand {} -> device {:+.1f} deg, fin {:+.1f} deg", servo, f.payload[1],
                      target_device_deg(servo) + 0.0, direction(servo) * target_device_deg(servo) + 0.0);  // no "-0.0"
      return;
    }
    default:
      // PARAMS_FAC, calibration, SERVO_PWR, SELF_TEST: bench-tool commands DUNE never sends.
      return reply_error(lucl::kErrorInvalidCommand, t_s, fmt::format("unsupported CMD {:02X}", f.cmd));
  }
}

std::vector<std::uint8_t> Scrtv4Twin::params_con_payload() const {
  std::vector<std::uint8_t> p;
  put_le16(p, u16(params_.pwm_frequency_Hz));
  const auto period = static_cast<std::uint32_t>(std::clamp(std::round(params_.pwm_period_ticks), 0.0, 4294967295.0));
  for (int shift = 0; shift < 32; shift += 8) p.push_back(static_cast<std::uint8_t>((period >> shift) & 0xFF));
  p.push_back(static_cast<std::uint8_t>(resolution()));
  return p;
}

std::vector<std::uint8_t> Scrtv4Twin::params_eff_payload() const {
  std::vector<std::uint8_t> p;
  put_le16(p, u16(params_.pulse_width_increment_ticks));
  for (std::size_t i = 0; i < kServos; ++i) put_le16(p, u16(params_.min_pulse_width_ticks));
  for (std::size_t i = 0; i < kServos; ++i) put_le16(p, u16(params_.max_pulse_width_ticks));
  for (std::size_t i = 0; i < kServos; ++i) put_le16(p, u16(params_.excursion_min_deg[i]));
  for (std::size_t i = 0; i < kServos; ++i) put_le16(p, u16(params_.excursion_max_deg[i]));
  for (std::size_t i = 0; i < kServos; ++i) put_le16(p, u16(params_.excursion_min_deg[i] + params_.excursion_max_deg[i]));
  return p;
}

std::vector<std::uint8_t> Scrtv4Twin::state_payload(const DeviceWorld& world) {
  std::vector<std::uint8_t> p;
  p.reserve(12 * kServos);
  const auto& fins = world.actuators.fin_angles_rad;
  for (std::size_t i = 0; i < kServos; ++i) {
    const double e_minus = params_.excursion_min_deg[i], travel = e_minus + params_.excursion_max_deg[i];
    // A servo with no fin in the model (3-fin tail) is where it was sent.
    const double device_deg = i < fins.size() ? direction(i) * fins[i] * kDegPerRad : target_device_deg(i);
    const double above_min_deg = std::clamp(device_deg + e_minus, 0.0, travel);
    const double pulse = params_.min_pulse_width_ticks +
                         demand_[i] * (params_.max_pulse_width_ticks - params_.min_pulse_width_ticks) / resolution();
    double current_mA = params_.idle_current_mA + params_.current_per_deg_mA * std::abs(device_deg);
    if (params_.current_noise_mA > 0.0) current_mA += params_.current_noise_mA * random_.normal();
    current_mA = std::max(0.0, current_mA);
    put_le16(p, static_cast<std::uint16_t>(demand_[i]));
    put_le16(p, u16(pulse));
    put_le16(p, u16(above_min_deg));  // P: whole degrees above the minimum stop
    put_le16(p, u16(std::min(kFeedbackFullScale - 1.0, kFeedbackFullScale * above_min_deg / travel)));
    put_le16(p, u16(current_mA * kRawCurrentPerMa));
    put_le16(p, u16(current_mA));
  }
  return p;
}

void Scrtv4Twin::on_advance(double t_s, double dt_s, const DeviceWorld& world) {
  if (!listening(t_s)) return;
  if (setpoints_stale_) {
    for (std::size_t i = 0; i < kServos; ++i) command_servo(i, t_s, world);
    setpoints_stale_ = false;
  }
  if (state_rate_Hz_ <= 0.0) return;
  const double period = 1.0 / state_rate_Hz_;
  const double t_end = t_s + dt_s;
  // A stream that was not advanced for a while (a stalled bridge) resumes on its grid
  // rather than bursting out every missed frame.
  if (next_state_s_ < t_s - period) next_state_s_ += std::floor((t_s - next_state_s_) / period) * period;
  while (next_state_s_ < t_end - 1e-12) {
    const double jitter =
        params_.state_timer_jitter_s > 0.0 ? (2.0 * random_.uniform() - 1.0) * params_.state_timer_jitter_s : 0.0;
    const std::vector<std::uint8_t> payload = state_payload(world);
    std::string decoded;
    if (decoding()) {
      // What DUNE reads: P (whole degrees above the minimum stop) and the current.
      std::string positions, fins, currents;
      for (std::size_t i = 0; i < kServos; ++i) {
        const int p = payload[12 * i + 4] | (payload[12 * i + 5] << 8);
        const int mA = payload[12 * i + 10] | (payload[12 * i + 11] << 8);
        const char* sep = i > 0 ? "/" : "";
        positions += fmt::format("{}{}", sep, p);
        fins += fmt::format("{}{:+.0f}", sep, direction(i) * (p - params_.excursion_min_deg[i]) + 0.0);  // no "-0"
        currents += fmt::format("{}{}", sep, mA);
      }
      decoded = decoded_text("STATE P={} deg -> fin {} deg, {} mA", positions, fins, currents);
    }
    send_at(lucl::encode_frame(kCmdState, payload), std::max(t_s, next_state_s_ + jitter), std::move(decoded));
    next_state_s_ += period;  // on the nominal grid: the jitter never accumulates
  }
}

}  // namespace lauv::shim
