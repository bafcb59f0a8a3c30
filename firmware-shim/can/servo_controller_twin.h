// The tail's servo controller: four fin angle set-points clamped to the fins' limit (fault
// mask), positions held without commands, measured angles at 20 Hz from the servo model.
#pragma once

#include <vector>

#include "can_twin.h"

namespace lauv::shim {

struct ServoControllerParams {
  DeviceCommonParams common;
  double max_angle_rad = 0.4363;  // +-25 deg

  template <class Visitor>
  void visit(Visitor& v) {
    common.visit(v);
    v.number("max_angle_rad", max_angle_rad, 0.01, 1.0, "rad", "set-points beyond this are clamped (FaultClampedMask)");
  }
};

class ServoControllerTwin : public CanDeviceTwin {
 public:
  ServoControllerTwin(const can::Database& dbc, const ServoControllerParams& params, std::size_t fin_count,
                      std::uint64_t seed, EventSink* events);
  const std::vector<double>& commanded_rad() const { return commanded_rad_; }

 protected:
  void on_command(const can::MessageDef& m, const can::CanFrame& frame, double t_s, const DeviceWorld& world) override;
  void fill_periodic(const Periodic& p, double t_send_s, const DeviceWorld& world, can::CanFrame& frame) override;
  void on_reset(double t_s) override;

 private:
  ServoControllerParams params_;
  const can::MessageDef& command_;
  const can::MessageDef& status_;
  std::vector<const can::SignalDef*> command_angles_;  // Fin<i>Angle, resolved once by name
  std::vector<const can::SignalDef*> status_angles_;   // Fin<i>Actual
  std::vector<double> commanded_rad_;
  unsigned clamped_mask_ = 0;
};

}  // namespace lauv::shim
