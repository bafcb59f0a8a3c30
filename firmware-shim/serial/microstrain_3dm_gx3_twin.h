// The MicroStrain 3DM-GX3-25 AHRS (DUNE `Sensors.Microstrain3DMGX3`), strictly polled: one
// command, exactly one whole reply (none for a soft reset), never an unsolicited byte.
// E9 firmware version, E5/E4 EEPROM words (non-volatile: kept across port reopens, soft
// resets and power cycles; unwritten words read 0x0000), FE soft reset (silent while it
// reboots), CC acceleration/rate/field/orientation frame sampled from sim::AhrsModel.
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "microstrain_3dm_gx3_frames.h"
#include "sensor_models.h"
#include "serial_twin.h"

namespace lauv::shim {

struct Microstrain3dmGx3Params {
  double firmware_version = 1130.0;
  double reply_latency_s = 0.0005;   // the device answers at once
  double boot_time_s = 0.5;          // silent this long after power-on and after a soft reset
  double command_timeout_s = 0.05;   // an incomplete multi-byte command older than this is dropped
  bool magnetic_heading = true;      // yaw relative to magnetic north (the environment's field)

  template <class Visitor>
  void visit(Visitor& v) {
    v.number("firmware_version", firmware_version, 0.0, 4294967295.0, "", "answered to E9");
    v.number("reply_latency_s", reply_latency_s, 0.0, 0.01, "s", "command to the start of the reply");
    v.number("boot_time_s", boot_time_s, 0.0, 2.5, "s",
             "no replies this long after power-on or a soft reset (DUNE flags 3 s without data)");
    v.number("command_timeout_s", command_timeout_s, 0.011, 1.0, "s", "an incomplete command is dropped after this");
    v.flag("magnetic_heading", magnetic_heading, "orientation and yaw relative to magnetic north, as the device measures it");
  }
};

class Microstrain3dmGx3Twin : public SerialTwin {
 public:
  Microstrain3dmGx3Twin(const Microstrain3dmGx3Params& params, const sim::AhrsParams& sensor,
                        const sim::EnvironmentParams& env, std::uint64_t seed, EventSink* events);

  int default_baud() const override { return 115200; }
  void receive(const std::uint8_t* data, std::size_t n, double t_s, const DeviceWorld& world) override;
  // The timeout of an incomplete command.
  double next_deadline_s() const override {
    return rx_.empty() ? kNoDeadline_s : last_rx_s_ + params_.command_timeout_s;
  }
  void advance(double t_s, double dt_s, const DeviceWorld& world) override;
  void on_port_reopened(double t_s) override;
  void on_baud_changed(int baud, double t_s) override;
  void reset(double t_s) override;

  bool booting(double t_s) const { return t_s < boot_start_s_ + params_.boot_time_s; }
  std::uint16_t eeprom_word(std::uint16_t address) const;
  // A model sample in the device's units and frames, with the timer at t_s.
  Gx3Measurement measurement(const sim::AhrsSample& sample, double t_s) const;

 private:
  void parse_commands(double t_s, const DeviceWorld& world);
  void handle_command(const std::uint8_t* command, double t_s, const DeviceWorld& world);
  void reply(std::vector<std::uint8_t> bytes, double t_request_s, std::string decoded = {});
  void soft_reset(double t_s);

  Microstrain3dmGx3Params params_;
  sim::AhrsModel model_;
  double declination_rad_ = 0.0;
  double last_sample_s_ = -1.0;

  double boot_start_s_ = 0.0;  // the timer counts from here
  bool line_baud_ok_ = true;
  std::map<std::uint16_t, std::uint16_t> eeprom_;  // even addresses

  std::vector<std::uint8_t> rx_;
  double last_rx_s_ = 0.0;
};

}  // namespace lauv::shim
