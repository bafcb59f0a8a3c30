// One fault as a scenario file or the control socket describes it: what fails, where, how,
// and when. Plain data; the loader validates it, the FaultEngine carries it out.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "can_frame.h"
#include "condition.h"

namespace lauv::bridge {

enum class FaultKind {
  // On a link (CAN frames or serial bytes), filtered by target.
  kDrop,          // lose frames/chunks: probability or every Nth
  kDelay,         // hold them delay_s (+ uniform jitter_s); keep_order or not
  kDuplicate,     // send them copies+1 times
  kReorder,       // swap each matching frame with the next one
  kCorrupt,       // flip bits, break the CRC, wrong DLC, truncate serial bytes
  kInject,        // put a given frame/bytes on the link (once, or at rate_hz)
  kFlood,         // a babbling node: a frame at rate_hz
  kSilence,       // a node says nothing at all
  kBusOff,        // the bridge's side of a CAN interface is gone (nothing in or out)
  kGarbage,       // random bytes on a serial line at rate_hz
  kBaudMismatch,  // every byte arrives garbled as at a wrong baud rate
  kSignal,        // a DBC signal set to / offset by a value in matching frames (then re-sealed)
  kCounter,       // E2E counter frozen, reset or skipping (then re-sealed)
  // In a device twin: what it samples is wrong, so the wire looks like a failing device.
  kFrozen,   // the device's view of the vehicle stuck at the activation instant
  kBias,     // field += value
  kDrift,    // field += rate * (t - t_on)
  kNoise,    // field += N(0, sigma)
  kSpikes,   // field += +-magnitude on a fraction of the steps
  kDropout,  // data messages / replies stop (heartbeats go on)
  kReboot,   // power cycle: the device boots again
  kErrorReply,  // every request answered with the protocol's error reply (Keller exception, LUCL error frame)
  kGpsNoFix, // the antenna is under water as far as the receiver knows
  // In the physics.
  kFinStuck,          // fin jammed at angle_deg (or where it is)
  kFinSlow,           // servo slew limited to slew_deg_s
  kThrustLoss,        // thrust fraction
  kThrusterDead,
  kThrusterReversed,
  kLeak,              // added weight rate_N_s up to max_N at position_m
  kCurrent,           // water current set to current_ned_m_s (restored when cleared)
};

const char* to_string(FaultKind kind);
std::optional<FaultKind> fault_kind_from_string(const std::string& name);
// The kinds acting on links, devices or the physics (for validation and listing).
bool is_link_fault(FaultKind kind);
bool is_device_fault(FaultKind kind);
bool is_physics_fault(FaultKind kind);

enum class FaultDirection { kToOnboard, kFromOnboard, kBoth };

struct FaultTarget {
  // As given: a device-registry id (can/ahrs, serial/keller) or a short name (ahrs, MCU, keller);
  // FaultEngine::add stores the resolved id.
  std::string link;    // "can" (or the interface) or a serial device; empty: any link
  std::string device;
  std::vector<std::uint32_t> can_ids;  // from `id:` and `message:` (resolved with the DBC)
  std::vector<std::string> messages;   // as written, for listing
  FaultDirection direction = FaultDirection::kToOnboard;
  int fin = -1;        // physics faults on one fin
  std::string field;   // device faults: depth_m, roll_deg, pitch_deg, heading_deg, p/q/r_deg_s, u_m_s, x_m, y_m
  // CAN frames whose signal has this value only (`where: {BeaconId: 2}`: one LBL beacon lost).
  std::string where_signal;
  double where_value = 0.0;
};

struct FaultParams {
  double probability = 1.0;        // per frame/chunk (drop, duplicate, corrupt, spikes per step)
  int every_nth = 0;               // drop: every Nth matching frame instead of a probability
  double delay_s = 0.0;
  double jitter_s = 0.0;
  bool keep_order = true;
  int copies = 1;
  std::string corrupt_mode = "bits";  // bits | crc | dlc | truncate
  int bits = 1;
  int dlc = -1;                    // corrupt dlc: the wrong length (default: one less)
  int keep_bytes = -1;             // corrupt truncate: bytes kept (default: half)
  std::string frame;               // inject/flood: candump syntax ID#DATA, as written
  can::CanFrame can_frame;         // ... and parsed (at load)
  std::vector<std::uint8_t> bytes; // inject on a serial link
  double rate_hz = 0.0;            // inject (0: once), flood, garbage
  std::string signal;              // kSignal
  std::optional<double> set_value;
  double offset = 0.0;
  std::string counter_mode = "freeze";  // freeze | reset | skip
  int skip = 2;
  double value = 0.0;              // bias value, thrust fraction
  double rate = 0.0;               // drift per second
  double sigma = 0.0;
  double magnitude = 0.0;
  std::optional<double> angle_deg; // fin stuck (absent: where the fin is at activation)
  double slew_deg_s = 0.0;
  double rate_N_s = 0.0;           // leak
  double max_N = 0.0;
  std::vector<double> position_m{0.0, 0.0, 0.0};
  std::vector<double> current_ned_m_s{0.0, 0.0, 0.0};
  int baud = 0;                    // baud mismatch: the speed the far end believes in
  std::optional<int> code;         // error_reply: the protocol's code (default: the device's choice)
};

struct FaultTrigger {
  double at_s = 0.0;                   // virtual time (the default: at once)
  std::string after_event;             // first_command | first_serial_request | start
  double plus_s = 0.0;                 // after the event
  std::optional<Condition> when;       // a condition on the vehicle's state (edge: false -> true)
  std::string when_text;
};

struct FaultSpec {
  std::string name;
  FaultKind kind = FaultKind::kDrop;
  FaultTarget target;
  std::string vehicle;  // target.vehicle: which vehicle of a world (empty: the only one)
  FaultParams params;
  FaultTrigger trigger;
  std::optional<double> duration_s;  // absent: until cleared (one-shot kinds: reboot, inject once)
  double chance = 1.0;               // probability that an activation happens at all
  int repeat_count = 1;              // activations in all (0: forever)
  double repeat_every_s = 0.0;       // between activation starts (time triggers)
  std::string origin;                // "file:line" or "control socket", for messages
};

}  // namespace lauv::bridge
