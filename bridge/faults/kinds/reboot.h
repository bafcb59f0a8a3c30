// reboot: power cycle: the device boots again.
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

class RebootEffect final : public FaultEffect {
 public:
  explicit RebootEffect(const NoParams&) {}
  void on_activate(FaultEntry& e, FaultEngine& engine, const FaultActivation&) override { engine.queue_reboot(e.spec.target.device); }
  bool done_when_activated(const FaultEntry& e) const override { return !e.spec.duration_s; }
};

inline constexpr FaultKind kRebootFault =
    fault_kind<NoParams, RebootEffect>("reboot", "power cycle: the device boots again", {.device = true});

}  // namespace lauv::bridge::kinds
