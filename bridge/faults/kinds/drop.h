// drop: lose matching frames or chunks, by probability or every Nth.
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct DropParams final : FaultParams {
  double probability = 1.0;
  int every_nth = 0;  // instead of a probability
  void declare(ParamSchema& s) override {
    s.number("probability", &probability, 0.0, 1.0, "", "per frame or chunk")
        .integer("every_nth", &every_nth, 1, 1000000, "every Nth matching frame instead");
  }
};

class DropEffect final : public FaultEffect {
 public:
  explicit DropEffect(const DropParams& p) : p_(p) {}
  FaultPass can_out(FaultEntry& e, FaultEngine& engine, CanPass& pass) override {
    if (!engine.matches_can(e, pass.current.frame, true) || !engine.hits(e, p_.probability, p_.every_nth)) return FaultPass::kOn;
    ++e.frames_touched;
    engine.mark_can(e, pass.current.frame, true, "dropped");
    return FaultPass::kStop;
  }
  FaultPass can_in(FaultEntry& e, FaultEngine& engine, CanPass& pass) override {
    if (!engine.matches_can(e, pass.current.frame, false) || !engine.hits(e, p_.probability, p_.every_nth)) return FaultPass::kOn;
    ++e.frames_touched;
    engine.mark_can(e, pass.arrived, false, "dropped");
    return FaultPass::kStop;
  }
  FaultPass serial_out(FaultEntry& e, FaultEngine& engine, SerialPass& pass) override { return serial(e, engine, pass, true); }
  FaultPass serial_in(FaultEntry& e, FaultEngine& engine, SerialPass& pass) override { return serial(e, engine, pass, false); }

 private:
  FaultPass serial(FaultEntry& e, FaultEngine& engine, SerialPass& pass, bool to_onboard) {
    if (!engine.matches_serial(e, pass.device, to_onboard) || !engine.hits(e, p_.probability, p_.every_nth)) return FaultPass::kOn;
    ++e.frames_touched;
    engine.mark_serial(e, pass.device, pass.chunk.bytes.data(), pass.chunk.bytes.size(), to_onboard, "dropped");
    return FaultPass::kStop;
  }
  const DropParams& p_;
};

inline constexpr FaultKind kDropFault =
    fault_kind<DropParams, DropEffect>("drop", "lose matching frames/chunks", {.link_or_device = true});

}  // namespace lauv::bridge::kinds
