// bus_off: the bridge's side of the CAN interface is gone: nothing in or out.
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct BusOffParams final : FaultParams {
  void declare(ParamSchema&) override {}
  bool needs_can_bus() const override { return true; }
};

class BusOffEffect final : public FaultEffect {
 public:
  explicit BusOffEffect(const BusOffParams&) {}
  FaultPass can_out(FaultEntry& e, FaultEngine& engine, CanPass& pass) override {
    if (!engine.on_can_link(e.spec.target)) return FaultPass::kOn;
    ++e.frames_touched;
    engine.mark_can(e, pass.current.frame, true, "bus_off");
    return FaultPass::kStop;
  }
  FaultPass can_in(FaultEntry& e, FaultEngine& engine, CanPass& pass) override {
    ++e.frames_touched;
    engine.mark_can(e, pass.arrived, false, "bus_off");
    return FaultPass::kStop;
  }
};

inline constexpr FaultKind kBusOffFault = fault_kind<BusOffParams, BusOffEffect>(
    "bus_off", "the bridge's side of the CAN interface is gone: nothing in or out", {});

}  // namespace lauv::bridge::kinds
