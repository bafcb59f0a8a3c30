// Carries out the faults of a run: arms them, fires their triggers on the virtual clock,
// applies them to the frames and bytes on the links, to what each device twin samples and to
// the physics, and records every activation and every frame it touched. What each kind does
// is its effect's (fault_effect.h, kinds/); the engine runs the lifecycle and the passes.
// All randomness comes from the run seed (one stream per fault), so a fast run with the same
// scenario and seed is byte-identical.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "can_frame.h"
#include "can_twin.h"  // EventSink
#include "dbc.h"
#include "fault_effect.h"
#include "fault_kind.h"
#include "fault_spec.h"
#include "fault_traffic.h"
#include "logging/fault_mark_log.h"
#include "random.h"
#include "vehicle_simulation.h"

namespace lauv::bridge {

// What the run has, to check targets against. Devices by their device-registry ids
// (can/mcu, serial/keller): every target is resolved to one of these when its fault is added.
struct FaultRunInfo {
  std::string can_interface;              // empty: no CAN in this run
  std::vector<std::string> can_devices;   // wired CAN twins' ids
  std::vector<std::string> can_nodes;     // their DBC nodes, same order
  std::vector<std::string> serial_devices;  // wired serial twins' ids
  std::vector<std::string> error_reply_devices;  // the serial devices whose protocol has error replies
  std::size_t fin_count = 4;
  std::map<std::string, int> serial_baud;   // each serial device's line speed, by id
  std::size_t serial_buffer_bytes = 4096;   // the lines' transmit/receive buffers
  std::uint32_t can_bitrate_bit_s = 500000;  // the DBC's BS_, else 500 kbit/s
  bool can_bus_model = false;  // can.bus_timing classic: frames arbitrate and can fail on the modelled bus
};

enum class FaultState { kArmed, kActive, kFinished, kCleared };
const char* to_string(FaultState state);

// A fault this run cannot take: what() is "origin: fault 'name': why", detail() the same
// without the origin (for a ConfigError that names the file and line itself).
class FaultRefused : public std::invalid_argument {
 public:
  FaultRefused(const FaultSpec& spec, const std::string& why);
  const std::string& detail() const { return detail_; }

 private:
  std::string detail_;
};

struct FaultEntry {
  int id = 0;
  FaultSpec spec;
  FaultState state = FaultState::kArmed;
  int activations = 0;
  double on_s = 0.0;        // start of the current/last activation
  double next_try_s = 0.0;  // time triggers: next activation attempt
  bool condition_was = true;  // when-triggers fire on false -> true (so a state already true waits)
  std::uint64_t frames_touched = 0;
  sim::Random random{0};
  std::uint64_t matched = 0;  // frames/chunks the fault matched since activation (every Nth)
  std::unique_ptr<FaultEffect> effect;  // the kind's, with its state
};

class FaultEngine {
 public:
  using Entry = FaultEntry;

  FaultEngine(const can::Database& dbc, std::uint64_t seed, FaultRunInfo run, shim::EventSink& events, FaultMarkLog& marks);

  // Adds a fault (armed); throws FaultRefused naming a device, link or fin this run does not
  // have, or a short name that matches two of its devices. Its target's device and link are
  // stored as ids. Returns its id (1, 2, ...).
  int add(const FaultSpec& spec, double t_s);
  bool clear(int id, double t_s);
  int clear_all(double t_s);
  void notify(const std::string& event, double t_s);  // start, first_command, first_serial_request

  const std::vector<Entry>& faults() const { return entries_; }
  const Entry* find(int id) const;
  std::string describe(const Entry& e) const;

  // Every step, before the twins and the physics: triggers fire and end, reboots are queued,
  // and the physics faults' effect on this step is returned (step_inputs() makes it part of
  // the step; the simulation is only read, for a fin that sticks where it is).
  const PhysicsFaultInputs& update(double t_s, double wall_s, const sim::VehicleState& truth,
                                   const sim::VehicleSimulation& simulation);
  const PhysicsFaultInputs& physics_inputs() const { return physics_inputs_; }  // of the last update
  std::vector<std::string> take_reboots();  // device names, once each
  // Error-reply modes to switch (device, code; empty code: back to normal), once each.
  std::vector<std::pair<std::string, std::optional<int>>> take_error_reply_changes();

  // What a device twin samples this step (the truth itself when nothing is wrong with it).
  const sim::VehicleState& truth_for(const std::string& device, const sim::VehicleState& truth);

  // CAN frames from the twins at the moment they would leave (t_s, wall_s): what really goes.
  void can_out(const can::CanFrame& frame, double t_s, double wall_s, std::vector<FaultedFrame>& out);
  // A transmission attempt of ours on the modelled bus at t_s (SOF): the bus error it fails
  // with, if an active fault says so.
  std::optional<can::BusErrorType> can_bus_error(const can::CanFrame& frame, double t_s, double wall_s);
  // Frames from the on-board side: what reaches the twins, and when.
  void can_in(const can::CanFrame& frame, double t_s, double wall_s, std::vector<FaultedFrame>& out);
  // Frames the faults put on the bus during [t0_s, t1_s).
  void can_injections(double t0_s, double t1_s, std::vector<FaultedFrame>& out);

  // Byte chunks on one serial device's link (to_onboard: the twin's writes).
  void serial_out(const std::string& device, const std::uint8_t* data, std::size_t n, double t_s, std::vector<ByteChunk>& out);
  void serial_in(const std::string& device, const std::uint8_t* data, std::size_t n, double t_s, std::vector<ByteChunk>& out);
  void serial_injections(const std::string& device, double t0_s, double t1_s, bool to_onboard, std::vector<ByteChunk>& out);

  bool any_active() const { return active_count_ > 0; }
  std::uint64_t marks_written() const { return marks_.lines(); }

  // For the kinds' effects (kinds/).
  const can::Database& dbc() const { return dbc_; }
  bool on_can_link(const FaultTarget& t) const;  // the target's link is the CAN bus (or any link)
  bool matches_can(const Entry& e, const can::CanFrame& frame, bool to_onboard) const;
  bool matches_serial(const Entry& e, const std::string& device, bool to_onboard) const;
  bool hits(Entry& e, double probability, int every_nth = 0);  // the per-frame probability / every Nth
  void mark_can(const Entry& e, const can::CanFrame& frame, bool to_onboard, const char* action,
                const can::CanFrame* original = nullptr);
  void mark_serial(const Entry& e, const std::string& device, const std::uint8_t* data, std::size_t n, bool to_onboard,
                   const char* action);
  bool is_heartbeat(std::uint32_t id) const;
  std::string transmitter_device(std::uint32_t id) const;
  bool receiver_is(std::uint32_t id, const std::string& device) const;
  void done(Entry& e, double t_s);  // a one-shot fault acted: off, then finished or armed again
  void queue_reboot(const std::string& device) { reboots_.push_back(device); }
  void queue_error_reply(const std::string& device, std::optional<int> code) { error_reply_changes_.emplace_back(device, code); }
  void release(const FaultedFrame& held) { released_.push_back(held); }           // at the next injection pass

 private:
  void activate(Entry& e, double t_s, const sim::VehicleState& truth, FaultPhysicsPort& physics);
  void deactivate(Entry& e, double t_s, const char* why);
  void finish_or_rearm(Entry& e, double t_s);
  void add_up_physics(double t_s);
  std::string can_device_of_node(const std::string& node) const;  // a DBC node's wired CAN device id
  [[noreturn]] void refuse(const FaultSpec& spec, const std::string& why) const;

  const can::Database& dbc_;
  std::uint64_t seed_;
  FaultRunInfo run_;
  shim::EventSink& events_;
  FaultMarkLog& marks_;
  std::vector<Entry> entries_;
  std::map<std::string, double> events_seen_s_;
  std::vector<std::string> reboots_;
  std::vector<std::pair<std::string, std::optional<int>>> error_reply_changes_;
  std::map<std::string, sim::VehicleState> device_views_;
  PhysicsFaultInputs physics_inputs_;
  std::vector<FaultedFrame> released_;  // held frames freed when their fault ended
  int next_id_ = 1;
  int active_count_ = 0;
  double t_now_s_ = 0.0;
  double wall_now_s_ = 0.0;
};

}  // namespace lauv::bridge
