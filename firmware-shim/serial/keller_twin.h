// The Keller Series-30 depth sensor (DUNE `Sensors.Keller`) on the Keller bus: a slave that
// answers F48 (initialise), F69 (serial number), F73 (read channel: P1 pressure in bar,
// TOB1 temperature) and F95 (zero P1), with CRC-16 frames and the line's local echo.
// Uninitialised after power-on: anything but F48 gets exception 32 until the first F48.
// P1 = P_abs - P_zero; P_zero lives in "non-volatile memory": it survives DUNE restarts,
// re-initialisation and power cycles, and only F95 changes it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sensor_models.h"
#include "serial_twin.h"

namespace lauv::shim {

inline constexpr std::uint8_t kKellerTransparentAddress = 250;  // every device answers it

enum class KellerFunction : std::uint8_t { kInitialise = 48, kSerialNumber = 69, kReadChannel = 73, kZeroPoint = 95 };

enum class KellerChannel : std::uint8_t { kCh0 = 0, kP1 = 1, kP2 = 2, kT = 3, kTob1 = 4, kTob2 = 5 };

enum class KellerException : std::uint8_t {
  kNotImplemented = 1,
  kInvalidParameter = 2,
  kWrongLength = 3,
  kNotInitialised = 32,
};

struct KellerParams {
  bool local_echo = true;  // the RS-485 transceiver returns every request byte before the reply
  double reply_latency_s = 0.003;  // a real unit answers within a few ms; DUNE allows 0.1 s
  double boot_time_s = 0.1;        // silent this long after power-on
  double frame_gap_s = 0.03;       // line silence that ends an incomplete request
  double bus_address = 1.0;        // own address (250 is always answered too)
  double serial_number = 123456.0;
  double factory_zero_Pa = 0.0;  // P_zero at first power-up and after F95 CMD 1: 0 for an absolute sensor
  bool match_onboard_depth_conversion = true;  // scale hydrostatic pressure so DUNE's depth = true depth
  double onboard_water_density_kg_m3 = 1025.0;  // DUNE's `Water Density`

  template <class Visitor>
  void visit(Visitor& v) {
    v.flag("local_echo", local_echo, "send every request byte back before the reply (DUNE `Local Echo`)");
    v.number("reply_latency_s", reply_latency_s, 0.0, 0.05, "s", "request to the start of the reply");
    v.number("boot_time_s", boot_time_s, 0.0, 10.0, "s", "no replies this long after power-on");
    v.number("frame_gap_s", frame_gap_s, 0.011, 1.0, "s", "silence after which an incomplete request is dropped");
    v.number("bus_address", bus_address, 1.0, 255.0, "", "the device's own Keller bus address");
    v.number("serial_number", serial_number, 0.0, 4294967295.0, "", "answered to F69");
    v.number("factory_zero_Pa", factory_zero_Pa, 0.0, 2.0e5, "Pa",
             "P1 offset at first power-up and after F95 CMD 1 (0 = absolute sensor, ~101325 = gauge)");
    v.flag("match_onboard_depth_conversion", match_onboard_depth_conversion,
           "report hydrostatic pressure as rho_onboard * 9.80665 * depth so that DUNE's depth equals the true depth");
    v.number("onboard_water_density_kg_m3", onboard_water_density_kg_m3, 900.0, 1100.0, "kg/m^3",
             "water density DUNE converts pressure with");
  }
};

// Reply frames (CRC included), as the device sends them.
std::vector<std::uint8_t> keller_f48_reply(std::uint8_t address, bool already_initialised);
std::vector<std::uint8_t> keller_f69_reply(std::uint8_t address, std::uint32_t serial_number);
std::vector<std::uint8_t> keller_f73_reply(std::uint8_t address, float value, std::uint8_t stat = 0);
std::vector<std::uint8_t> keller_f95_reply(std::uint8_t address);
std::vector<std::uint8_t> keller_exception_reply(std::uint8_t address, std::uint8_t function, KellerException code);
// A request frame, as the master writes it.
std::vector<std::uint8_t> keller_request(std::uint8_t address, std::uint8_t function,
                                         const std::vector<std::uint8_t>& data = {});

class KellerTwin : public SerialTwin {
 public:
  KellerTwin(const KellerParams& params, const sim::DepthSensorParams& sensor, const sim::EnvironmentParams& env,
             std::uint64_t seed, EventSink* events);

  int default_baud() const override { return 9600; }
  void receive(const std::uint8_t* data, std::size_t n, double t_s, const DeviceWorld& world) override;
  // The silence that ends an incomplete request.
  double next_deadline_s() const override {
    return rx_.empty() ? kNoDeadline_s : last_rx_s_ + params_.frame_gap_s;
  }
  void advance(double t_s, double dt_s, const DeviceWorld& world) override;
  void on_port_reopened(double t_s) override;
  void on_baud_changed(int baud, double t_s) override;
  void reset(double t_s) override;
  bool set_error_reply(std::optional<int> code) override;  // an exception reply with this code (1..255)

  bool initialised() const { return initialised_; }
  double p1_zero_Pa() const { return p1_zero_Pa_; }
  // Absolute pressure as the device's cell reports it (before the P1 zero).
  double absolute_pressure_Pa(const sim::DepthSample& sample) const;

 private:
  bool addressed_to_me(std::uint8_t address) const;
  bool booting(double t_s) const { return t_s < power_on_s_ + params_.boot_time_s; }
  std::size_t well_formed_length(std::size_t pos) const;
  std::size_t any_crc_length(std::size_t pos, std::size_t max_n) const;
  std::optional<std::size_t> next_request_after(std::size_t pos) const;
  void parse_requests(double t_s, const DeviceWorld& world, bool line_idle);
  void handle_request(const std::uint8_t* frame, std::size_t n, double t_s, const DeviceWorld& world);
  void handle_zero_point(std::uint8_t address, const std::uint8_t* data, std::size_t data_n, double t_s,
                         const DeviceWorld& world);
  void reply(std::vector<std::uint8_t> bytes, double t_request_s, std::string decoded = {});
  void reject(std::uint8_t address, std::uint8_t function, KellerException code, double t_s, const char* why);
  std::optional<std::uint8_t> forced_exception_;  // fault injection: every request answered with it
  const sim::DepthSample& sample_at(double t_s, const sim::VehicleState& truth);
  std::uint8_t own_address() const { return static_cast<std::uint8_t>(params_.bus_address); }

  KellerParams params_;
  sim::EnvironmentParams env_;
  sim::DepthSensorModel model_;
  sim::DepthSample sample_{};
  double sample_time_s_ = -1.0;

  double power_on_s_ = 0.0;
  bool initialised_ = false;          // a F48 since power-on
  double p1_zero_Pa_;                 // non-volatile
  double ch0_zero_Pa_;                // non-volatile
  bool line_baud_ok_ = true;

  std::vector<std::uint8_t> rx_;
  double last_rx_s_ = 0.0;
};

}  // namespace lauv::shim
