#include "servo_controller_twin.h"

#include <algorithm>

#include <fmt/format.h>

namespace lauv::shim {

namespace {
constexpr int kDbcFins = 4;
}

ServoControllerTwin::ServoControllerTwin(const can::Database& dbc, const ServoControllerParams& params,
                                         std::size_t fin_count, std::uint64_t seed, EventSink* events)
    : CanDeviceTwin("servo_controller", "SCU", dbc, params.common, seed, events),
      params_(params),
      command_(dbc.message("OBC_FinCmd")),
      status_(dbc.message("SCU_FinStatus")),
      commanded_rad_(std::min<std::size_t>(fin_count, kDbcFins), 0.0) {
  for (int i = 0; i < kDbcFins; ++i) {
    command_angles_.push_back(&command_.signal(fmt::format("Fin{}Angle", i)));
    status_angles_.push_back(&status_.signal(fmt::format("Fin{}Actual", i)));
  }
  add_periodic(status_.name);
}

void ServoControllerTwin::on_reset(double) {
  // A rebooting servo controller centres its servos.
  std::fill(commanded_rad_.begin(), commanded_rad_.end(), 0.0);
  clamped_mask_ = 0;
}

void ServoControllerTwin::on_command(const can::MessageDef& m, const can::CanFrame& frame, double t_s, const DeviceWorld&) {
  if (&m != &command_) return;
  unsigned mask = 0;
  for (std::size_t i = 0; i < commanded_rad_.size(); ++i) {
    const double wanted = can::decode(*command_angles_[i], frame.data.data());
    commanded_rad_[i] = std::clamp(wanted, -params_.max_angle_rad, params_.max_angle_rad);
    if (commanded_rad_[i] != wanted) mask |= 1u << i;
  }
  if (mask != clamped_mask_) log_event(t_s, "setpoint_clamped", fmt::format("fin mask 0x{:X}", mask));
  clamped_mask_ = mask;
  command_setpoints(SetpointChange::fins(commanded_rad_), t_s);
}

void ServoControllerTwin::fill_periodic(const Periodic&, double, const DeviceWorld& world, can::CanFrame& frame) {
  auto* d = frame.data.data();
  for (std::size_t i = 0; i < kDbcFins; ++i) {
    const double actual = i < world.actuators.fin_angles_rad.size() ? world.actuators.fin_angles_rad[i] : 0.0;
    can::encode(*status_angles_[i], actual, d);
  }
  can::encode(status_.signal("FaultClampedMask"), clamped_mask_, d);
}

}  // namespace lauv::shim
