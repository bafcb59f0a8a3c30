// One bus or line the bridge serves (the CAN interface, one serial port): its link, its
// twins, its queues and counters, behind one interface so that the runner is only a
// scheduler over runtimes. Input is handled when it arrives (the runtime's own handlers on
// the Asio loop); output and held input are deadlines the runner's scheduler waits for.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "can_twin.h"  // shim::EventSink
#include "device_world.h"
#include "devices/device_id.h"

namespace lauv::bridge {

class Clock;
class FaultEngine;
class RunLogs;
class StepTimingRecorder;
struct FaultRunInfo;

inline constexpr double kNothingDue_s = std::numeric_limits<double>::infinity();

// What the twins see, owned by the runner: the latest physics state as one device sees it
// (through the faults), and the set-points they command (their changes come back as outputs).
class DeviceWorldSource {
 public:
  virtual ~DeviceWorldSource() = default;
  // kNoDevice: the physics' truth with no device's faults on it.
  virtual shim::DeviceWorld world_for(std::optional<DeviceId> device) = 0;
  // Where the twins' set-point changes go: the vehicle's set-points, from each change's time on.
  virtual shim::TwinOutput& setpoint_output() = 0;
  // A twin took input at t_s (virtual): whatever it did to the set-points holds from t_s on.
  virtual void input_taken(double t_s) = 0;
  // Called by a runtime after its handler did something that may move the earliest deadline.
  virtual void deadlines_changed() = 0;
};

// Services the runtimes share (all outlive them).
struct RuntimeContext {
  Clock& clock;
  RunLogs& logs;
  shim::EventSink& events;  // the twins' and links' events (rate-limited in a run)
  StepTimingRecorder& timing;
  DeviceWorldSource& world;
  FaultEngine* faults = nullptr;  // set once the faults are built (they need the device list)
};

// Totals for the status line and `ctl status`.
struct StatusTotals {
  std::uint64_t rx_frames = 0, tx_frames = 0, bad_frames = 0;
  std::uint64_t can_rx_kernel_overflow = 0, can_tx_dropped = 0;
  std::uint64_t can_tx_retried = 0;  // sent after waiting for a full transmit queue (ENOBUFS)
  std::uint64_t serial_bytes_in = 0, serial_bytes_out = 0, serial_rx_lost_bytes = 0, serial_tx_lost_bytes = 0;
  bool has_can = false, can_up = false;
  std::string can_state;  // the controller's (ERROR-ACTIVE ... BUS-OFF)
};

class BusRuntime {
 public:
  virtual ~BusRuntime() = default;
  // Opens the link: an error naming it, or nothing.
  virtual std::optional<std::string> open() = 0;
  // Starts receiving; prints the link's startup line unless quiet.
  virtual void start(bool quiet) = 0;
  virtual void close() = 0;

  // Before each physics step at t_s (its start): per-step budgets, line changes, held input.
  virtual void begin_step(double t_s) = 0;
  // The physics reached t_s: the twins queue what they send in [t_s, t_s + dt_s).
  virtual void after_step(double t_s, double dt_s) = 0;
  // The earliest virtual time this runtime has something due (kNothingDue_s: nothing).
  virtual double next_deadline_s() const = 0;
  // Does what is due by virtual time t_s (sends, held input); true when it did anything.
  virtual bool run_due(double t_s) = 0;

  // Faults and control.
  virtual void describe_devices(FaultRunInfo& info) = 0;
  virtual bool reset_device(DeviceId device, double t_s) = 0;  // false: not here
  // nullopt: not a device of this runtime; false: its protocol has no such error reply.
  virtual std::optional<bool> set_error_reply(DeviceId /*device*/, std::optional<int> /*code*/) {
    return std::nullopt;
  }

  virtual void add_totals(StatusTotals& totals) const = 0;
  virtual void devices_json(nlohmann::ordered_json& list) const = 0;
  virtual void links_json(nlohmann::ordered_json& list) const = 0;
  virtual void summary_json(nlohmann::ordered_json& summary) const = 0;
  virtual void flush_logs() = 0;
  // The run is over: what the runtime still holds back for its logs goes in now.
  virtual void finish_logs() {}
};

}  // namespace lauv::bridge
