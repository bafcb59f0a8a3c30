// The LBL acoustic modem: a ping request interrogates the beacons of its mask; each reply
// leaves after the two-way acoustic travel time to that beacon plus its turnaround, as it
// would in the water, with configurable dropouts and multipath outliers.
#pragma once

#include <vector>

#include "can_twin.h"
#include "timed_queue.h"

namespace lauv::shim {

struct LblModemParams {
  DeviceCommonParams common;
  double turnaround_s = 0.0125;     // beacon's fixed reply delay
  double max_range_m = 3000.0;      // no reply beyond
  double dropout_probability = 0.0;
  double outlier_probability = 0.0;
  double outlier_extra_s = 0.05;    // a multipath reply arrives this much later
  double timing_noise_s = 2e-5;     // detection jitter (standard deviation)

  template <class Visitor>
  void visit(Visitor& v) {
    common.visit(v);
    v.number("turnaround_s", turnaround_s, 0.0, 1.0, "s", "beacon turnaround time, included in the travel time");
    v.number("max_range_m", max_range_m, 1.0, 20000.0, "m", "beacons farther away do not answer");
    v.number("dropout_probability", dropout_probability, 0.0, 1.0, "", "a reply is lost");
    v.number("outlier_probability", outlier_probability, 0.0, 1.0, "", "a reply comes by a longer (multipath) route");
    v.number("outlier_extra_s", outlier_extra_s, 0.0, 2.0, "s", "extra delay of a multipath reply");
    v.number("timing_noise_s", timing_noise_s, 0.0, 0.01, "s", "detection jitter, standard deviation");
  }
};

class LblModemTwin : public CanDeviceTwin {
 public:
  LblModemTwin(const can::Database& dbc, const LblModemParams& params, std::uint64_t seed, EventSink* events);

 protected:
  void on_command(const can::MessageDef& m, const can::CanFrame& frame, double t_s, const DeviceWorld& world) override;
  void fill_periodic(const Periodic&, double, const DeviceWorld&, can::CanFrame&) override {}
  void on_due(double t_s, double t_until_s, const DeviceWorld& world, TwinOutput& out) override;
  double own_deadline_s() const override;
  void on_reset(double) override { pending_.clear(); }

 private:
  struct PendingReply {
    int beacon_id;
    double travel_time_s;
    int quality_percent;
  };
  LblModemParams params_;
  const can::MessageDef &request_, &range_;
  TimedQueue<PendingReply> pending_;  // by reply time
};

}  // namespace lauv::shim
