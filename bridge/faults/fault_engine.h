// Carries out the faults of a run: arms them, fires their triggers on the virtual clock,
// applies them to the frames and bytes on the links, to what each device twin samples and to
// the physics, and records every activation and every frame it touched. All randomness comes
// from the run seed (one stream per fault), so a fast run with the same scenario and seed is
// byte-identical.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "can_frame.h"
#include "can_twin.h"  // EventSink
#include "dbc.h"
#include "fault_spec.h"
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
};

enum class FaultState { kArmed, kActive, kFinished, kCleared };
const char* to_string(FaultState state);

// A frame the faults let through, made, or held, and when it goes. `action` (if any) is
// marked in faults.log when it is really sent.
struct FaultedFrame {
  can::CanFrame frame;
  double t_s = 0.0;
  int fault_id = 0;
  const char* action = nullptr;
};

struct ByteChunk {
  std::vector<std::uint8_t> bytes;
  double t_s = 0.0;
};

class FaultEngine {
 public:
  FaultEngine(const can::Database& dbc, std::uint64_t seed, FaultRunInfo run, shim::EventSink& events, FaultMarkLog& marks);

  // Adds a fault (armed); throws std::invalid_argument naming a device, link or fin this run
  // does not have, or a short name that matches two of its devices. Its target's device and
  // link are stored as ids. Returns its id (1, 2, ...).
  int add(const FaultSpec& spec, double t_s);
  bool clear(int id, double t_s);
  int clear_all(double t_s);
  void notify(const std::string& event, double t_s);  // start, first_command, first_serial_request

  struct Entry {
    int id = 0;
    FaultSpec spec;
    FaultState state = FaultState::kArmed;
    int activations = 0;
    double on_s = 0.0;        // start of the current/last activation
    double next_try_s = 0.0;  // time triggers: next activation attempt
    bool condition_was = true;  // when-triggers fire on false -> true (so a state already true waits)
    std::uint64_t frames_touched = 0;
    // Effect state.
    sim::Random random{0};
    std::uint64_t matched = 0;
    std::optional<FaultedFrame> held;  // reorder
    std::map<std::uint32_t, double> last_delayed_s;  // keep_order: per ID
    std::map<std::uint32_t, int> counter_base;       // counter faults: per ID
    std::map<std::uint32_t, std::uint64_t> counter_frames;
    std::optional<sim::VehicleState> frozen;
    std::map<std::uint32_t, can::CanFrame> frozen_frames;  // CAN devices: the payload each message is stuck at
    std::uint64_t emitted = 0;  // injections since activation: the k-th is due at on_s + k / rate_hz
    bool emitted_once = false;
    std::optional<double> stuck_rad;
    sim::Vector3 saved_current = sim::Vector3::Zero();
  };
  const std::vector<Entry>& faults() const { return entries_; }
  const Entry* find(int id) const;
  std::string describe(const Entry& e) const;

  // Every step, before the twins and the physics: triggers fire and end, physics faults are
  // applied to the simulation, reboots are queued.
  void update(double t_s, double wall_s, const sim::VehicleState& truth, sim::VehicleSimulation& simulation);
  std::vector<std::string> take_reboots();  // device names, once each
  // Error-reply modes to switch (device, code; empty code: back to normal), once each.
  std::vector<std::pair<std::string, std::optional<int>>> take_error_reply_changes();

  // What a device twin samples this step (the truth itself when nothing is wrong with it).
  const sim::VehicleState& truth_for(const std::string& device, const sim::VehicleState& truth);

  // CAN frames from the twins at the moment they would leave (t_s, wall_s): what really goes.
  void can_out(const can::CanFrame& frame, double t_s, double wall_s, std::vector<FaultedFrame>& out);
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

 private:
  void activate(Entry& e, double t_s, const sim::VehicleState& truth, sim::VehicleSimulation& simulation);
  void deactivate(Entry& e, double t_s, const char* why);
  void finish_or_rearm(Entry& e, double t_s);
  void apply_physics(double t_s, sim::VehicleSimulation& simulation);
  std::string can_device_of_node(const std::string& node) const;  // a DBC node's wired CAN device id
  bool matches_can(const Entry& e, const can::CanFrame& frame, bool to_onboard) const;
  bool matches_serial(const Entry& e, const std::string& device, bool to_onboard) const;
  bool hits(Entry& e);  // the per-frame probability / every Nth
  void mark_can(const Entry& e, const can::CanFrame& frame, bool to_onboard, const char* action,
                const can::CanFrame* original = nullptr);
  void mark_serial(const Entry& e, const std::string& device, const std::uint8_t* data, std::size_t n, bool to_onboard,
                   const char* action);
  void alter_can(Entry& e, can::CanFrame& frame);
  bool is_heartbeat(std::uint32_t id) const;
  std::string transmitter_device(std::uint32_t id) const;
  bool receiver_is(std::uint32_t id, const std::string& device) const;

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
  std::optional<sim::Vector3> restore_current_;
  std::vector<FaultedFrame> released_;  // held frames freed when their fault ended
  int next_id_ = 1;
  int active_count_ = 0;
  double t_now_s_ = 0.0;
  double wall_now_s_ = 0.0;
};

}  // namespace lauv::bridge
