// A CAN device twin: the firmware of one real device, as a state machine on the virtual
// clock. Frames in (already routed to it), frames out with the virtual time at which the
// device would put them on the bus; no sockets, no clocks, no files.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "can_frame.h"
#include "dbc.h"
#include "device_twin.h"
#include "device_world.h"
#include "e2e.h"
#include "param_spec.h"
#include "random.h"

namespace lauv::shim {

enum class NodeState : std::uint8_t { kBooting = 0, kOperational = 1, kError = 2 };

struct TwinCounters {
  std::uint64_t frames_in = 0;   // accepted commands
  std::uint64_t frames_out = 0;
  std::uint64_t wrong_length = 0;
  std::uint64_t bad_crc = 0;
  std::uint64_t stale = 0;
  std::uint64_t ignored_while_booting = 0;
  std::uint64_t lost_commands = 0;  // from counter jumps
  std::uint64_t bad_frames() const { return wrong_length + bad_crc + stale; }
};

class CanDeviceTwin : public DeviceTwin {
 public:
  const std::string& node() const { return node_; }
  NodeState state() const { return state_; }
  const TwinCounters& counters() const { return counters_; }
  // IDs of the DBC messages this device receives (the bridge routes by them).
  const std::vector<std::uint32_t>& subscribed_ids() const { return subscribed_ids_; }

  // A frame addressed to this device, at virtual time t_s (the step it takes effect in).
  void receive(const can::CanFrame& frame, double t_s, const DeviceWorld& world);
  DeviceHealth health() const override;
  double next_deadline_s() const override;
  // The timers due before t_until_s (next_deadline_s() < t_until_s), sampling the truth the
  // physics published at t_s: watchdogs react, the frames due go out at their own times.
  void run_due(double t_s, double t_until_s, const DeviceWorld& world, TwinOutput& out);
  // Power cycle: boot phase again.
  void reset(double t_s);

 protected:
  CanDeviceTwin(std::string name, std::string node, const can::Database& dbc, const DeviceCommonParams& common,
                std::uint64_t seed, EventSink* events);

  struct Periodic {
    const can::MessageDef* message;
    double default_period_s;
    double period_s;
    double next_nominal_s = 0.0;
    std::uint8_t counter = 0;
  };
  // A data message sent on its period (the DBC's GenMsgCycleTime unless given).
  void add_periodic(const std::string& message_name, std::optional<double> period_s = std::nullopt);

  // Hooks for the device: commands (fresh and intact), filling a periodic frame, own timing.
  virtual void on_command(const can::MessageDef& message, const can::CanFrame& frame, double t_s, const DeviceWorld& world) = 0;
  virtual void fill_periodic(const Periodic& periodic, double t_send_s, const DeviceWorld& world, can::CanFrame& frame) = 0;
  virtual void on_due(double /*t_s*/, double /*t_until_s*/, const DeviceWorld& /*world*/, TwinOutput& /*out*/) {}
  // The device's own timers beyond the periodic frames (a watchdog, held replies).
  virtual double own_deadline_s() const { return kNoDeadline_s; }
  virtual void on_reset(double /*t_s*/) {}

  // Seals (counter + CRC) and sends an event-driven frame.
  void send_event_frame(const can::MessageDef& message, can::CanFrame& frame, double t_send_s, TwinOutput& out);

  const can::Database& dbc() const { return dbc_; }
  sim::Random& random() { return random_; }
  bool operational() const { return state_ == NodeState::kOperational; }

 private:
  void handle_node_command(const can::CanFrame& frame, double t_s);
  void emit_due(Periodic& p, double t_end_s, const DeviceWorld& world, TwinOutput& out, bool data);
  double jitter_s();

  std::string node_;
  const can::Database& dbc_;
  DeviceCommonParams common_;
  sim::Random random_;
  int node_number_ = -1;
  NodeState state_ = NodeState::kBooting;
  double power_on_s_ = 0.0;
  const can::MessageDef* node_command_ = nullptr;
  Periodic heartbeat_;
  std::vector<Periodic> periodic_;
  std::vector<std::uint32_t> subscribed_ids_;
  std::map<std::uint32_t, can::E2eReceiver> receivers_;
  std::map<std::uint32_t, std::uint8_t> event_counters_;
  TwinCounters counters_;
};

}  // namespace lauv::shim
