// A fault kind is one row: its name, what it needs its target to name, its own typed
// parameters (declared on the one ParamSchema) and its effect. Each kind is one file in
// kinds/; fault_kind_table.cpp lists them.
#pragma once

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "config/param_schema.h"
#include "dbc.h"
#include "fault_spec.h"

namespace lauv::bridge {

class FaultEffect;
struct FaultRunInfo;

// A mistake in a fault found by looking at more than one key; reported at the line of the
// fault (or of its params) under `key`.
struct FaultProblem {
  enum class At { kFault, kParams };
  At at = At::kFault;
  std::string key;
  std::string message;
};

// What a link can carry, for the kinds that put traffic on it (fault_limits.h).
struct LinkBudget {
  int serial_baud = 0;             // the target serial line's speed (0: not on a serial line)
  std::size_t serial_queue_bytes = 0;  // its transmit/receive buffer
  std::uint32_t can_bitrate_bit_s = 0;
};

// A kind's parameters. Each kind derives its own struct and declares its keys with their
// units and ranges; the checks below are what more than one key decides.
struct FaultParams {
  virtual ~FaultParams() = default;
  virtual void declare(ParamSchema& schema) = 0;
  // What the kind cannot do without, given the keys written.
  virtual std::optional<FaultProblem> missing(const std::set<std::string>& given) const {
    (void)given;
    return std::nullopt;
  }
  // Checked against the DBC right after the params are read.
  virtual std::optional<FaultProblem> against_dbc(const FaultTarget& target, const can::Database& dbc) const {
    (void)target;
    (void)dbc;
    return std::nullopt;
  }
  // Checked after the target's generic needs (FaultTargetNeeds).
  virtual std::optional<FaultProblem> against_target(const char* kind, const FaultTarget& target) const {
    (void)kind;
    (void)target;
    return std::nullopt;
  }
  // When a fault is added to a run: the run has no CAN bus and this needs one.
  virtual bool needs_can_bus() const { return false; }
  // When a fault is added: why this run cannot take it (device: the resolved target device).
  virtual std::optional<std::string> refusal(const FaultSpec& spec, const FaultRunInfo& run, const std::string& device) const {
    (void)spec;
    (void)run;
    (void)device;
    return std::nullopt;
  }
  // When a fault is added: traffic the link could never carry.
  virtual std::optional<std::string> over_budget(const LinkBudget& link) const {
    (void)link;
    return std::nullopt;
  }
};

// For the kinds that take no parameters.
struct NoParams final : FaultParams {
  void declare(ParamSchema&) override {}
};

// What a kind's target must name (checked in this order, at the fault's line).
struct FaultTargetNeeds {
  bool link_or_device = false;  // link, device, id or message
  bool device = false;
  bool field = false;
  bool fin = false;
  bool serial_link = false;     // target.link or target.device
};

class FaultKind {
 public:
  const char* name;
  const char* summary;
  FaultTargetNeeds needs;
  bool samples;  // changes what its device samples (FaultEngine::truth_for)
  std::unique_ptr<FaultParams> (*make_params)();
  std::unique_ptr<FaultEffect> (*make_effect)(const FaultSpec& spec);

  std::vector<std::string> param_keys() const;
};

template <typename Params, typename Effect>
constexpr FaultKind fault_kind(const char* name, const char* summary, FaultTargetNeeds needs, bool samples = false) {
  return FaultKind{name, summary, needs, samples, []() -> std::unique_ptr<FaultParams> { return std::make_unique<Params>(); },
                   [](const FaultSpec& spec) -> std::unique_ptr<FaultEffect> {
                     return std::make_unique<Effect>(spec.params_as<Params>());
                   }};
}

inline const char* to_string(const FaultKind* kind) { return kind != nullptr ? kind->name : "?"; }

template <typename P>
const P& FaultSpec::params_as() const {
  return dynamic_cast<const P&>(*params);
}

}  // namespace lauv::bridge
