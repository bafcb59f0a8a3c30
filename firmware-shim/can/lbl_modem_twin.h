// The LBL acoustic modem: a ping request interrogates the beacons of its mask; each reply
// comes when its wavefront is back at the moving vehicle (sim-core's one acoustic model, as
// the serial Micro-Modem hears it), with configurable dropouts and multipath outliers.
#pragma once

#include <vector>

#include "acoustic_propagation.h"
#include "can_twin.h"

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
  void on_reset(double) override { in_flight_.clear(); }

 private:
  // One beacon's reply on its way, its fate drawn at the query.
  struct RangeQuery : sim::BeaconRoundTrip {
    int beacon_id = 0;
    double detection_jitter_s = 0.0;
    int quality_percent = 100;
  };
  LblModemParams params_;
  const can::MessageDef &request_, &range_;
  std::vector<RangeQuery> in_flight_;  // in query order
};

}  // namespace lauv::shim
