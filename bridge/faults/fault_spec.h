// One fault as a scenario file or the control socket describes it: what fails, where, how,
// and when. Plain data; the loader validates it, the FaultEngine carries it out. What a
// fault does is its kind's (fault_kind.h, one file per kind in kinds/).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "condition.h"

namespace lauv::bridge {

class FaultKind;
struct FaultParams;

// Where a fault was written: a scenario file's line, or "control socket" and the line of
// the request's YAML.
struct FaultOrigin {
  std::string file;
  int line = 0;  // 1-based; 0 when unknown
};
inline std::string to_string(const FaultOrigin& origin) { return origin.file + ":" + std::to_string(origin.line); }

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

struct FaultTrigger {
  double at_s = 0.0;                   // virtual time (the default: at once)
  std::string after_event;             // first_command | first_serial_request | start
  double plus_s = 0.0;                 // after the event
  std::optional<Condition> when;       // a condition on the vehicle's state (edge: false -> true)
  std::string when_text;
};

struct FaultSpec {
  std::string name;
  const FaultKind* kind = nullptr;
  FaultTarget target;
  std::string vehicle;  // target.vehicle: which vehicle of a world (empty: the only one)
  // The kind's own parameters (kinds/<kind>.h), shared by the copies of this spec.
  std::shared_ptr<const FaultParams> params;
  FaultTrigger trigger;
  std::optional<double> duration_s;  // absent: until cleared (one-shot kinds: reboot, inject once)
  double chance = 1.0;               // probability that an activation happens at all
  int repeat_count = 1;              // activations in all (0: forever)
  double repeat_every_s = 0.0;       // between activation starts (time triggers)
  FaultOrigin origin;

  // The parameters as their kind's type (DropParams for a drop); std::bad_cast for another kind's.
  template <typename P>
  const P& params_as() const;
};

}  // namespace lauv::bridge
