// The sensing devices: AHRS (Euler angles, rates, accelerations at 50 Hz, magnetic field at
// 10 Hz), depth sensor (pressure, temperature, depth at 10 Hz) and GPS (fix at 1 Hz, no fix
// with the antenna under water). Each samples its sim-core sensor model when its firmware
// would, i.e. when a frame is due.
#pragma once

#include "can_twin.h"
#include "sensor_models.h"

namespace lauv::shim {

struct SensorDeviceParams {
  DeviceCommonParams common;
  template <class Visitor>
  void visit(Visitor& v) {
    common.visit(v);
  }
};

class AhrsTwin : public CanDeviceTwin {
 public:
  AhrsTwin(const can::Database& dbc, const SensorDeviceParams& params, const sim::AhrsParams& sensor,
           const sim::EnvironmentParams& env, std::uint64_t seed, EventSink* events);

 protected:
  void on_command(const can::MessageDef&, const can::CanFrame&, double, const DeviceWorld&) override {}
  void fill_periodic(const Periodic& p, double t_send_s, const DeviceWorld& world, can::CanFrame& frame) override;

 private:
  const sim::AhrsSample& sample_at(double t_s, const sim::VehicleState& truth);
  sim::AhrsModel model_;
  const can::MessageDef &euler_, &rates_, &accel_, &mag_;
  sim::AhrsSample sample_{};
  double sample_time_s_ = -1.0;
};

class DepthSensorTwin : public CanDeviceTwin {
 public:
  DepthSensorTwin(const can::Database& dbc, const SensorDeviceParams& params, const sim::DepthSensorParams& sensor,
                  const sim::EnvironmentParams& env, std::uint64_t seed, EventSink* events);

 protected:
  void on_command(const can::MessageDef&, const can::CanFrame&, double, const DeviceWorld&) override {}
  void fill_periodic(const Periodic& p, double t_send_s, const DeviceWorld& world, can::CanFrame& frame) override;

 private:
  sim::DepthSensorModel model_;
  const can::MessageDef& data_;
  double last_sample_s_ = 0.0;
};

class GpsTwin : public CanDeviceTwin {
 public:
  GpsTwin(const can::Database& dbc, const SensorDeviceParams& params, const sim::GpsParams& sensor,
          const sim::EnvironmentParams& env, std::uint64_t seed, EventSink* events);

 protected:
  void on_command(const can::MessageDef&, const can::CanFrame&, double, const DeviceWorld&) override {}
  void fill_periodic(const Periodic& p, double t_send_s, const DeviceWorld& world, can::CanFrame& frame) override;

 private:
  sim::GpsModel model_;
  const can::MessageDef &latitude_, &longitude_;
  sim::GpsSample fix_{};
  double last_sample_s_ = 0.0;
  bool had_fix_ = false;
};

}  // namespace lauv::shim
