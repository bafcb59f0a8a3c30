// What the live view shows of one vehicle over time: the last 60 s of its truth and
// actuators, sampled every 0.1 s of virtual time; what its twins last put on the wire (their
// reported depth and attitude, on either bus); the period of every CAN ID the
// bridge sends; the new lines of its events log. Fed on the loop's thread (the log tap and one
// call per step); read by the runner when it builds the page's messages (bridge/web/page/PROTOCOL.md).
// Bounded: the samples by history, the events between two updates by kMaxEventsPerUpdate.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "actuator_dynamics.h"
#include "dbc.h"
#include "logging/run_logs.h"
#include "vehicle_state.h"

namespace lauv::bridge {

// A CAN ID's recent periods (wall clock: what the on-board side sees), for its jitter histogram.
struct IdPeriods {
  static constexpr std::size_t kWindow = 256;
  static constexpr int kBins = 20;
  static constexpr double kHalfRange_s = 0.005;  // the histogram covers median ± 5 ms
  std::uint64_t frames = 0;
  double last_wall_s = -1.0;
  std::array<double, kWindow> periods_s{};
  std::size_t count = 0;  // periods held, up to kWindow
  std::size_t next = 0;   // where the next one goes
  void add(double wall_s);
  nlohmann::ordered_json json(std::uint32_t id, const std::string& name) const;
};

class VehicleFeed : public LiveLogTap {
 public:
  static constexpr double kSamplePeriod_s = 0.1;
  static constexpr double kHistory_s = 60.0;
  static constexpr std::size_t kMaxEventsPerUpdate = 200;
  // A reading older than this is not shown beside the truth: the twin went quiet.
  static constexpr double kReportedFresh_s = 2.0;

  // dbc: the vehicle's CAN database, for the IDs' names (null: no CAN bus).
  explicit VehicleFeed(const can::Database* dbc);

  // After every physics step: a sample when its 0.1 s has come.
  void after_step(double t_s, const sim::VehicleState& truth, const sim::ActuatorState& actuators,
                  const sim::ActuatorSetpoints& setpoints);

  // LiveLogTap
  void can_frame(double wall_time_s, const can::CanFrame& frame, bool received, double sim_time_s) override;
  void event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) override;
  void measured(double t_s, const std::string& device, const char* quantity, double value) override;

  // Every sample held (the hello), or those after the last take_new_samples() (an update).
  nlohmann::ordered_json all_samples() const;
  nlohmann::ordered_json take_new_samples();
  // Events since the last call (at most kMaxEventsPerUpdate; events_skipped() counts the rest).
  nlohmann::ordered_json take_new_events();
  // The last events (up to 50), for a page that connects.
  nlohmann::ordered_json recent_events() const;
  std::uint64_t events_skipped() const { return events_skipped_; }
  // No page to send them to: what is new is passed over (the history stays for a hello).
  void skip_to_now();
  // Per CAN ID the bridge sent, in ID order.
  nlohmann::ordered_json id_periods_json() const;
  std::size_t sample_count() const { return samples_.size(); }

 private:
  struct Sample {
    double t_s = 0.0;
    double depth_m = 0.0, roll_deg = 0.0, pitch_deg = 0.0, heading_deg = 0.0, north_m = 0.0, east_m = 0.0, u_m_s = 0.0;
    double rpm = 0.0, rpm_set = 0.0;
    std::vector<double> fins_deg, fins_set_deg;
    std::optional<double> reported_depth_m, reported_roll_deg, reported_pitch_deg, reported_heading_deg;
  };
  struct Reading {
    std::optional<double> value;
    double t_s = 0.0;
  };
  struct EventLine {
    double t_s;
    std::string device, kind, detail;
  };
  static nlohmann::ordered_json sample_json(const Sample& s);
  static nlohmann::ordered_json event_json(const EventLine& e);

  const can::Database* dbc_;
  std::deque<Sample> samples_;
  std::uint64_t samples_taken_ = 0;  // over the run
  std::uint64_t samples_sent_ = 0;   // the first not yet in an update
  double next_sample_s_ = 0.0;
  Reading reported_depth_m_, reported_roll_deg_, reported_pitch_deg_, reported_heading_deg_;
  std::deque<EventLine> new_events_;
  std::deque<EventLine> recent_events_;
  std::uint64_t events_skipped_ = 0;
  std::map<std::uint32_t, IdPeriods> periods_;
};

}  // namespace lauv::bridge
