#include "broom_twin.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "big_endian.h"
#include "sensor_models.h"

namespace lauv::shim {

namespace {

constexpr std::size_t kGeneral = 0;
constexpr double kVoltageLsb_V = 0.125;          // ACTUATE reply motor voltage
constexpr double kCurrentPerLsb_A = 1.0 / 32.0;  // ACTUATE reply motor current (firmware >= 1.1)
constexpr double kLegacyCurrentPerLsb_A = 10.0 / 511.0;
constexpr double kBridgeCurrentPerLsb_A = 10.0 / 511.0;  // STATE bridge current
constexpr double kMcuVoltageLsb_V = 0.025;
constexpr double kBridgeVoltageLsb_V = 0.25;
constexpr double kSetpointFullScale = 511.0;

template <class T>
T saturate(double v) {
  const double r = std::round(v);
  return static_cast<T>(std::clamp(r, static_cast<double>(std::numeric_limits<T>::min()),
                                    static_cast<double>(std::numeric_limits<T>::max())));
}

void put_be_s16(std::vector<std::uint8_t>& out, std::int16_t v) { put_be16(out, static_cast<std::uint16_t>(v)); }

void put_le16(std::vector<std::uint8_t>& out, int v) {
  const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
  out.push_back(static_cast<std::uint8_t>(u & 0xFF));
  out.push_back(static_cast<std::uint8_t>(u >> 8));
}

// A DCYC/IADC/ERPM area: u16 max, u8 increment, 3 x int16 (little-endian).
std::vector<std::uint8_t> table_area(int max, int increment, int a, int b, int c) {
  std::vector<std::uint8_t> out;
  put_le16(out, max);
  out.push_back(static_cast<std::uint8_t>(increment));
  put_le16(out, a);
  put_le16(out, b);
  put_le16(out, c);
  return out;
}

std::string mode_name(BroomTwin::Mode m) {
  switch (m) {
    case BroomTwin::Mode::kNone: return "none";
    case BroomTwin::Mode::kVoltage: return "voltage";
    case BroomTwin::Mode::kCurrent: return "current";
    case BroomTwin::Mode::kRpm: return "rpm";
  }
  return "?";
}

}  // namespace

BroomTwin::BroomTwin(const BroomParams& params, EventSink* events)
    : LuclDeviceTwin("broom", events, {params.reply_latency_s, params.partial_frame_timeout_s, 32}), params_(params) {
  const auto u8 = [](double v) { return static_cast<std::uint8_t>(static_cast<int>(std::lround(v)) & 0xFF); };
  eeprom_[kGeneral] = {u8(params.eeprom_current_raw_offset),       u8(params.eeprom_actuation_watchdog),
                       u8(params.eeprom_motor_temp_max_degC),      u8(params.eeprom_motor_temp_hysteresis_degC),
                       u8(params.eeprom_bridge_temp_max_degC),     u8(params.eeprom_bridge_temp_hysteresis_degC)};
  // The control-loop tables as delivered: DUNE's defaults (the firmware's use is not visible).
  eeprom_[1] = table_area(511, 1, 0, 0, 0);
  eeprom_[2] = table_area(173, 2, 82, -272, -610);
  eeprom_[3] = table_area(2400, 10, -381, 329, -331);
  reset(0.0);
}

void BroomTwin::reset(double t_s) {
  reset_link();
  listening_from_s_ = t_s + params_.boot_time_s;
  mode_ = Mode::kNone;
  setpoint_raw_ = 0;
  shaft_rpm_setpoint_ = 0.0;
  last_actuate_s_ = -1e9;
  watchdog_tripped_ = true;
  active_errors_ = 0;
  latched_errors_ = 0;  // the EEPROM survives, the RAM does not
  log_event(t_s, "boot", fmt::format("booting for {:.3f} s", params_.boot_time_s));
}

const std::vector<std::uint8_t>& BroomTwin::config_area(std::uint8_t cmd) const {
  static const std::vector<std::uint8_t> kNone;
  return cmd >= kCmdConfigGeneral && cmd <= kCmdConfigErpm ? eeprom_[cmd - kCmdConfigGeneral] : kNone;
}

void BroomTwin::set_config_area(std::uint8_t cmd, std::vector<std::uint8_t> bytes) {
  if (cmd < kCmdConfigGeneral || cmd > kCmdConfigErpm) return;
  const std::size_t size = cmd == kCmdConfigGeneral ? kGeneralConfigSize : kTableConfigSize;
  if (bytes.size() == size) eeprom_[cmd - kCmdConfigGeneral] = std::move(bytes);
}

double BroomTwin::watchdog_timeout_s() const { return eeprom_[kGeneral][1] * params_.watchdog_unit_s; }

bool BroomTwin::bridge_enabled() const {
  return (active_errors_ & (kErrorPower | kErrorMcuTemp | kErrorBridgeTemp | kErrorMotorTemp)) == 0;
}

bool BroomTwin::driving() const { return mode_ != Mode::kNone && !watchdog_tripped_ && bridge_enabled(); }

BroomTwin::Electrical BroomTwin::electrical(const DeviceWorld& world) const {
  Electrical e{params_.supply_voltage_V, 0.0, 0.0, 0.0};
  if ((active_errors_ & kErrorPower) != 0) return e;  // bridge off: no draw at all
  const double rpm = std::abs(world.actuators.propeller_rpm);
  if (driving()) {
    e.motor_A = params_.current_per_rpm2_A * rpm * rpm;
    e.motor_V = std::min(params_.back_emf_V_per_rpm * rpm, params_.supply_voltage_V);
  }
  // Power balance across the bridge, then the battery's sag under that load.
  e.bridge_A = params_.bridge_idle_current_A + e.motor_V * e.motor_A / params_.supply_voltage_V;
  e.bus_V = std::max(0.0, params_.supply_voltage_V - params_.internal_resistance_ohm * e.bridge_A);
  return e;
}

void BroomTwin::on_frame(const lucl::Frame& f, double t_s, const DeviceWorld& world) {
  const std::size_t n = f.payload.size();
  switch (f.cmd) {
    case lucl::kCmdVersion: {
      if (n != 0) return reply_error(lucl::kErrorInvalidArguments, t_s, fmt::format("VERSION with {} bytes", n));
      const auto u8 = [](double v) { return static_cast<std::uint8_t>(std::lround(v)); };
      const std::uint8_t version[] = {u8(params_.firmware_major), u8(params_.firmware_minor), u8(params_.firmware_patch)};
      ++counters_.requests;
      decoded_request(t_s, "VERSION request");
      return reply(lucl::kCmdVersion, version, t_s,
                   decoded_text("VERSION {}.{}.{}", version[0], version[1], version[2]));
    }
    case kCmdState:
      return on_state(f, t_s, world);
    case kCmdActuate:
      return on_actuate(f, t_s, world);
    case kCmdConfigGeneral:
    case kCmdConfigDcyc:
    case kCmdConfigIadc:
    case kCmdConfigErpm:
      return on_config(f, t_s);
    case lucl::kCmdReset:
      ++counters_.requests;
      decoded_request(t_s, "RESET: rebooting for {:.3f} s", params_.boot_time_s);
      log_event(t_s, "reset", "RESET command");
      command_setpoints(SetpointChange::rpm(0.0), t_s);
      return reset(t_s);
    default:
      return reply_error(lucl::kErrorInvalidCommand, t_s, fmt::format("unknown CMD {:02X}", f.cmd));
  }
}

void BroomTwin::on_actuate(const lucl::Frame& f, double t_s, const DeviceWorld& world) {
  if (f.payload.size() != 2)
    return reply_error(lucl::kErrorInvalidArguments, t_s, fmt::format("ACTUATE with {} bytes", f.payload.size()));
  ++counters_.requests;
  const std::uint8_t b0 = f.payload[0], b1 = f.payload[1];
  const Mode mode = static_cast<Mode>(b0 >> 6);
  const int raw10 = ((b0 & 0x03) << 8) | b1;
  const int a = raw10 >= 512 ? raw10 - 1024 : raw10;  // 10-bit two's complement
  if (mode != mode_) log_event(t_s, "mode", mode_name(mode));
  mode_ = mode;
  setpoint_raw_ = static_cast<std::int16_t>(a);
  // The set-point in the device's own rotation sense, as a shaft speed it would settle at.
  double device_rpm = 0.0;
  switch (mode) {
    case Mode::kNone: break;
    case Mode::kVoltage:  // duty cycle: the speed whose back-EMF matches the applied voltage
      device_rpm = a / kSetpointFullScale * params_.supply_voltage_V / params_.back_emf_V_per_rpm;
      break;
    case Mode::kCurrent:  // whole amperes: the speed whose propeller load draws them
      device_rpm = params_.current_per_rpm2_A > 0.0 ? std::copysign(std::sqrt(std::abs(a) / params_.current_per_rpm2_A), a) : 0.0;
      break;
    case Mode::kRpm:  // electrical rpm / 100
      device_rpm = a * 100.0 / params_.pole_pairs;
      break;
  }
  shaft_rpm_setpoint_ = rotation_sign() * device_rpm;
  decoded_request(t_s, "ACTUATE mode={} a={:+d} -> {:+.0f} rpm", mode_name(mode), a, shaft_rpm_setpoint_);
  last_actuate_s_ = t_s;
  if (watchdog_tripped_) log_event(t_s, "watchdog_cleared", "ACTUATE frames arriving");
  watchdog_tripped_ = false;
  if (!temperatures_known_) update_temperatures(0.0, world);
  update_errors(t_s);
  apply_setpoint(t_s);

  const Electrical e = electrical(world);
  const bool legacy = std::lround(params_.firmware_major) == 1 && std::lround(params_.firmware_minor) == 0;
  const double speed_raw = rotation_sign() * world.actuators.propeller_rpm * params_.pole_pairs / 10.0;
  std::vector<std::uint8_t> payload;
  put_be_s16(payload, saturate<std::int16_t>(e.motor_V / kVoltageLsb_V));
  put_be_s16(payload, saturate<std::int16_t>(e.motor_A / (legacy ? kLegacyCurrentPerLsb_A : kCurrentPerLsb_A)));
  put_be_s16(payload, saturate<std::int16_t>(speed_raw));
  std::string decoded;
  if (decoding()) {
    const auto be16 = [&](std::size_t i) { return static_cast<std::int16_t>((payload[i] << 8) | payload[i + 1]); };
    const double amps = be16(2) * (legacy ? kLegacyCurrentPerLsb_A : kCurrentPerLsb_A);
    // DUNE's reading: integer arithmetic truncating towards zero, its sign for inverted rotation.
    const long dune_rpm = static_cast<long>(rotation_sign()) * (be16(4) * 10L / std::lround(params_.pole_pairs));
    decoded = decoded_text("ACTUATE reply {:.3f} V {:.3f} A speed {:+d} -> {:+d} rpm", be16(0) * kVoltageLsb_V, amps,
                           be16(4), dune_rpm);
  }
  reply(kCmdActuate, payload, t_s, std::move(decoded));
}

void BroomTwin::on_state(const lucl::Frame& f, double t_s, const DeviceWorld& world) {
  if (f.payload.size() != 1)
    return reply_error(lucl::kErrorInvalidArguments, t_s, fmt::format("STATE with {} bytes", f.payload.size()));
  ++counters_.requests;
  latched_errors_ = static_cast<std::uint8_t>(latched_errors_ & ~f.payload[0]);  // acknowledged
  decoded_request(t_s, "STATE request ack=0x{:02X}", f.payload[0]);
  if (!temperatures_known_) update_temperatures(0.0, world);
  update_errors(t_s);
  const Electrical e = electrical(world);
  const auto temp = [](double degC) { return static_cast<std::uint8_t>(saturate<std::int8_t>(degC)); };
  std::vector<std::uint8_t> payload{
      error_bits(),
      temp(temperatures_.mcu_degC),
      temp(temperatures_.bridge_degC),
      temp(temperatures_.motor_degC),
      saturate<std::uint8_t>(params_.mcu_supply_voltage_V / kMcuVoltageLsb_V),
      saturate<std::uint8_t>(e.bus_V / kBridgeVoltageLsb_V),
  };
  put_be_s16(payload, saturate<std::int16_t>(e.bridge_A / kBridgeCurrentPerLsb_A));
  std::string decoded;
  if (decoding()) {
    const auto s8 = [&](std::size_t i) { return static_cast<int>(static_cast<std::int8_t>(payload[i])); };
    decoded = decoded_text("STATE errors=0x{:02X} MCU {} degC bridge {} degC motor {} degC MCU {:.3f} V bridge {:.2f} V {:.3f} A",
                           payload[0], s8(1), s8(2), s8(3), payload[4] * kMcuVoltageLsb_V, payload[5] * kBridgeVoltageLsb_V,
                           static_cast<std::int16_t>((payload[6] << 8) | payload[7]) * kBridgeCurrentPerLsb_A);
  }
  reply(kCmdState, payload, t_s, std::move(decoded));
}

void BroomTwin::on_config(const lucl::Frame& f, double t_s) {
  const std::size_t size = f.cmd == kCmdConfigGeneral ? kGeneralConfigSize : kTableConfigSize;
  auto& area = eeprom_[f.cmd - kCmdConfigGeneral];
  if (!f.payload.empty() && f.payload.size() != size)
    return reply_error(lucl::kErrorInvalidArguments, t_s,
                       fmt::format("CONFIG {:02X} with {} bytes (expects 0 or {})", f.cmd, f.payload.size(), size));
  ++counters_.requests;
  static constexpr const char* kAreaNames[] = {"general", "DCYC", "IADC", "ERPM"};
  const char* area_name = kAreaNames[f.cmd - kCmdConfigGeneral];
  if (f.payload.empty())
    decoded_request(t_s, "CONFIG {} read", area_name);
  else
    decoded_request(t_s, "CONFIG {} write {}{}", area_name, lucl::to_hex(f.payload), f.payload == area ? " (unchanged)" : "");
  if (!f.payload.empty() && f.payload != area) {
    log_event(t_s, "config_written",
              fmt::format("area {:02X}: {} -> {}", f.cmd, lucl::to_hex(area), lucl::to_hex(f.payload)));
    area = f.payload;
  }
  reply(f.cmd, area, t_s, decoded_text("CONFIG {} = {}", area_name, decoding() ? lucl::to_hex(area) : std::string()));
}

BroomTwin::Temperatures BroomTwin::steady_temperatures(const DeviceWorld& world) const {
  const Electrical e = electrical(world);
  const double water_degC = sim::water_temperature_degC(world.environment, world.truth.depth_m());
  return {water_degC + params_.mcu_temperature_rise_degC,
          water_degC + params_.bridge_temperature_rise_degC + params_.bridge_heating_degC_per_A * e.bridge_A,
          water_degC + params_.motor_heating_degC_per_A * e.motor_A};
}

void BroomTwin::update_temperatures(double dt_s, const DeviceWorld& world) {
  const Temperatures target = steady_temperatures(world);
  if (!temperatures_known_ || params_.thermal_time_constant_s <= 0.0) {
    temperatures_ = target;
    temperatures_known_ = true;
    return;
  }
  const double k = 1.0 - std::exp(-dt_s / params_.thermal_time_constant_s);
  temperatures_.mcu_degC += k * (target.mcu_degC - temperatures_.mcu_degC);
  temperatures_.bridge_degC += k * (target.bridge_degC - temperatures_.bridge_degC);
  temperatures_.motor_degC += k * (target.motor_degC - temperatures_.motor_degC);
}

void BroomTwin::update_errors(double t_s) {
  const std::uint8_t before = error_bits();
  std::uint8_t active = 0;
  if (params_.supply_voltage_V < params_.power_good_min_V) active |= kErrorPower;
  // Over-temperatures switch the bridge off above the limit and back on below the release
  // temperature (the EEPROM's "hysteresis" bytes).
  const auto over = [&](std::uint8_t bit, double temp, double max, double release) {
    const bool was = (active_errors_ & bit) != 0;
    if (temp > max || (was && temp >= release)) active |= bit;
  };
  const auto& g = eeprom_[kGeneral];
  over(kErrorMcuTemp, temperatures_.mcu_degC, params_.mcu_temperature_max_degC, params_.mcu_temperature_max_degC - 10.0);
  over(kErrorBridgeTemp, temperatures_.bridge_degC, g[4], g[5]);
  over(kErrorMotorTemp, temperatures_.motor_degC, g[2], g[3]);
  active_errors_ = active;
  latched_errors_ |= active;
  if (error_bits() != before) log_event(t_s, "error_bits", fmt::format("0x{:02X}", error_bits()));
}

void BroomTwin::apply_setpoint(double t_s) { command_setpoints(SetpointChange::rpm(driving() ? shaft_rpm_setpoint_ : 0.0), t_s); }

void BroomTwin::on_advance(double t_s, double dt_s, const DeviceWorld& world) {
  update_temperatures(dt_s, world);  // the thermal masses do not care whether the MCU runs
  if (!listening(t_s)) {
    command_setpoints(SetpointChange::rpm(0.0), t_s);
    return;
  }
  const double timeout = watchdog_timeout_s();
  if (!watchdog_tripped_ && timeout > 0.0 && t_s - last_actuate_s_ > timeout) {
    watchdog_tripped_ = true;
    log_event(t_s, "watchdog", fmt::format("no ACTUATE for {:.3f} s: motor stopped", t_s - last_actuate_s_));
  }
  update_errors(t_s);
  apply_setpoint(t_s);
}

}  // namespace lauv::shim
