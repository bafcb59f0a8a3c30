// The CAN bus as the bridge serves it: the SocketCAN link, the CAN twins and the routes to
// them, the frames waiting to leave (each at its own time), the faults on the bus, and the
// bus's counters. A received frame passes the ingress faults and reaches its twins when it
// arrives (at its kernel timestamp's virtual time); the twins' frames leave at their times.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "can_twin.h"
#include "config/bridge_config.h"
#include "dbc.h"
#include "timed_queue.h"
#include "faults/fault_engine.h"
#include "runtime/bus_runtime.h"
#include "runtime/can_bus_timing.h"
#include "runtime/replay_schedule.h"
#include "runtime/replayed_actuators.h"
#include "transport/socketcan_link.h"

namespace lauv::bridge {

class FaultMarkLog;

struct BusCounters {
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_frames = 0;
  std::uint64_t unknown_from_obc = 0;  // an ID in the OBC's block that the DBC does not define
  std::uint64_t not_for_a_twin = 0;    // a DBC message no twin receives (another device's)
  std::uint64_t tx_queue_overflow = 0;   // frames not queued: kMaxQueuedFrames were waiting already
  std::uint64_t injections_clamped = 0;  // fault-injected frames beyond what the bus carries in a step
  // Kernel receive stamps that map to after the frame was read (CLOCK_REALTIME set since the
  // mapping's last resync): the frame arrived when it was read.
  std::uint64_t rx_stamps_after_read = 0;
  // Real time: each sent frame is logged with the kernel's stamp of its copy on the bus
  // (CAN_RAW_RECV_OWN_MSGS, candump's stamp); one whose copy did not come within
  // kEchoTimeout_s (the link went down, a fault's frame on an ID we do not send) with its send time.
  std::uint64_t tx_stamped_by_bus = 0;
  std::uint64_t tx_stamped_at_send = 0;
  std::uint64_t tx_echoes_unmatched = 0;  // copies of frames already logged at their send time
};

// `lauv-hil replay`: the recorded frames this bus sent, and how late.
struct ReplayCounters {
  std::uint64_t sent = 0;      // on the bus and in can.log (` T`), at once or from the link's retry queue
  std::uint64_t not_sent = 0;  // the link refused them, or dropped them from its retry queue (tx_dropped counts them too)
  std::uint64_t late = 0;     // sent more than kReplayLate_s after their recorded time (real time)
  double max_late_s = 0.0;
  std::uint64_t actuator_updates = 0;  // replayed status frames that moved the simulated actuators
};

class CanBusRuntime : public BusRuntime, public shim::TwinOutput {
 public:
  CanBusRuntime(boost::asio::io_context& io, const BridgeConfig& config, const can::Database& dbc, RuntimeContext& context,
                FaultMarkLog& fault_marks);
  ~CanBusRuntime() override;

  std::optional<std::string> open() override;
  void start(bool quiet) override;
  void close() override;
  void begin_step(double t_s) override;
  void after_step(double t_s, double dt_s) override;
  double next_deadline_s() const override;
  bool run_due(double t_s) override;
  void describe_devices(FaultRunInfo& info) override;
  bool reset_device(DeviceId device, double t_s) override;
  void add_totals(StatusTotals& totals) const override;
  void devices_json(nlohmann::ordered_json& list) const override;
  void links_json(nlohmann::ordered_json& list) const override;
  void summary_json(nlohmann::ordered_json& summary) const override;
  void flush_logs() override { log_unconfirmed(false); }
  void finish_logs() override {
    link_->take_remaining();  // the copies of the last frames sent
    log_unconfirmed(true);
  }

  void send(const can::CanFrame& frame, double t_send_s) override;  // TwinOutput, for the twins
  // The twins' power-on frames (heartbeats) before the first step.
  void power_on(double step_s);
  std::size_t twin_count() const { return twins_.size(); }
  const std::string& interface() const { return link_->interface(); }
  // The bus timing: its mode and why; classic: the load and each ID's queueing and response.
  nlohmann::ordered_json bus_timing_json() const;

  // Restbus replay: these recorded frames go out at their times beside the twins' (whose
  // nodes the run does not wire). Set before start.
  void set_replay(std::shared_ptr<ReplaySchedule> schedule);
  const ReplayCounters& replay_counters() const { return replay_counters_; }
  // `ctl status` while replaying: the pass, the frames replayed, refused, waiting and late so far.
  std::optional<nlohmann::ordered_json> replay_status() const;
  // A replayed frame sent later than this after its time is late (counted, the worst kept).
  static constexpr double kReplayLate_s = 0.002;

  // Frames waiting to be sent (twins' frames at their times, faults' held frames): a bound on
  // memory, far above any real traffic (a 60 s delay fault on every twin frame fits).
  static constexpr std::size_t kMaxQueuedFrames = 1 << 17;

 private:
  struct TimedFrame {
    double t_s;
    can::CanFrame frame;
    bool faults_applied = false;  // already through the fault engine (delayed, injected)
    double t_arrival_s = 0.0;     // received commands: when they arrived (virtual)
    int fault_id = 0;
    const char* fault_action = nullptr;  // marked in faults.log when it is sent
    bool replayed = false;               // from the replay schedule
  };
  void build_twins(const BridgeConfig& config);
  std::vector<can_filter> receive_filters() const;
  void on_frame(const ReceivedCanFrame& rx);
  double arrival_time_s(double kernel_stamp_s);
  // A frame that went: logged now (fast mode) or when its copy on the bus comes (real time).
  void log_sent(const can::CanFrame& frame, double send_stamp_s, double t_sim_s);
  void on_echo(const can::CanFrame& frame, double wall_time_s);
  void log_unconfirmed(bool all);  // all: the run is over; else those waiting past kEchoTimeout_s
  struct AwaitingEcho {
    can::CanFrame frame;
    double send_stamp_s = 0.0;
    double t_sim_s = 0.0;
    std::int64_t sent_ns = 0;  // CLOCK_MONOTONIC
  };
  static constexpr double kEchoTimeout_s = 0.1;
  static constexpr std::size_t kMaxAwaitingEcho = 4096;
  void route_command(const can::CanFrame& frame, double t_arrival_s, double t_effect_s);
  void queue_egress(TimedFrame f);
  // A frame that left its device: onto the wire at once (ideal), or to its node's controller
  // in the bus model (classic), which hands it to outgoing_ at its EOF.
  void to_bus(const TimedFrame& f);
  void release_egress(double t_s);
  void bus_model_advance(double t_s, double t_decided_until_s);
  void log_bus_error(const CanTransmission& t);   // a failed attempt's error frame (can.log, pcapng)
  void log_node_state(const CanNodeEvent& e);     // a controller's state change (events, can.log)
  void flush_outgoing();
  void count_replayed(bool sent, double t_s);

  const can::Database& dbc_;
  RuntimeContext& context_;
  FaultMarkLog& fault_marks_;
  std::unique_ptr<SocketCanLink> link_;
  std::vector<std::unique_ptr<shim::CanDeviceTwin>> twins_;
  std::vector<DeviceId> twin_ids_;  // twins_[i]'s registry id
  // can.bus_timing: the bus model (null: ideal) and the frames on their way through it.
  CanBusTiming bus_timing_configured_ = CanBusTiming::kAuto;
  BusTimingChoice bus_timing_;
  std::unique_ptr<CanBusTimingModel> bus_model_;
  std::unordered_map<std::uint64_t, TimedFrame> on_bus_;  // by the tag the model hands back
  std::uint64_t next_bus_tag_ = 0;
  std::vector<CanTransmission> transmissions_;
  std::vector<CanNodeEvent> node_events_;
  struct Route {
    shim::CanDeviceTwin* twin;
    DeviceId id;
  };
  std::unordered_map<std::uint32_t, std::vector<Route>> routes_;
  std::uint32_t obc_block_first_ = 0, obc_block_last_ = 0;
  shim::TimedQueue<TimedFrame> egress_;
  shim::TimedQueue<TimedFrame> delayed_ingress_;  // by a delay fault
  std::vector<FaultedFrame> faulted_scratch_;
  std::vector<TimedFrame> outgoing_;
  std::vector<can::CanFrame> outgoing_frames_;
  std::vector<std::uint8_t> outgoing_sent_;
  // The frames waiting in the link's retry queue, in its order: what each was, to count it
  // when it goes (on_sent_later) or is dropped after all (on_dropped_later).
  struct WaitingFrame {
    bool replayed = false;
    double t_s = 0.0;
  };
  std::deque<WaitingFrame> retry_waiting_;
  std::size_t max_injected_per_step_ = 1;  // the bus's capacity per step, in the shortest frames
  bool first_command_seen_ = false;
  double read_now_s_ = 0.0;  // virtual now, read when a stamp seemed later than the last reading
  std::deque<AwaitingEcho> awaiting_echo_;  // sent, in send order, their copies not yet back
  BusCounters bus_;
  std::shared_ptr<ReplaySchedule> replay_;
  std::unique_ptr<ReplayedActuators> replayed_actuators_;
  ReplayCounters replay_counters_;
  bool quiet_ = false;
  // An error-frame storm (a bench bus flapping into bus-off thousands of times a second):
  // the BUS-OFF warning on stderr at most once a second, the rest counted into the next one.
  double next_bus_off_warning_s_ = 0.0;
  std::uint64_t bus_off_warnings_held_ = 0;
};

}  // namespace lauv::bridge
