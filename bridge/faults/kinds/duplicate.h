// duplicate: send matching frames or chunks `copies` more times.
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct DuplicateParams final : FaultParams {
  double probability = 1.0;
  int copies = 1;
  void declare(ParamSchema& s) override {
    s.number("probability", &probability, 0.0, 1.0, "", "per frame or chunk")
        .integer("copies", &copies, 1, 100, "sent after the frame itself");
  }
};

class DuplicateEffect final : public FaultEffect {
 public:
  explicit DuplicateEffect(const DuplicateParams& p) : p_(p) {}
  FaultPass can_out(FaultEntry& e, FaultEngine& engine, CanPass& pass) override {
    if (!engine.matches_can(e, pass.current.frame, true) || !engine.hits(e, p_.probability)) return FaultPass::kOn;
    ++e.frames_touched;
    for (int i = 0; i < p_.copies; ++i) pass.extra.push_back({pass.current.frame, pass.current.t_s, e.id, "duplicated"});
    return FaultPass::kOn;
  }
  FaultPass can_in(FaultEntry& e, FaultEngine& engine, CanPass& pass) override {
    if (!engine.matches_can(e, pass.current.frame, false) || !engine.hits(e, p_.probability)) return FaultPass::kOn;
    ++e.frames_touched;
    for (int i = 0; i < p_.copies; ++i) pass.out.push_back(pass.current);
    engine.mark_can(e, pass.arrived, false, "duplicated");
    return FaultPass::kOn;
  }
  FaultPass serial_out(FaultEntry& e, FaultEngine& engine, SerialPass& pass) override {
    if (!engine.matches_serial(e, pass.device, true) || !engine.hits(e, p_.probability)) return FaultPass::kOn;
    ++e.frames_touched;
    for (int i = 0; i < p_.copies; ++i) pass.extra.push_back(pass.chunk);
    engine.mark_serial(e, pass.device, pass.chunk.bytes.data(), pass.chunk.bytes.size(), true, "duplicated");
    return FaultPass::kOn;
  }

 private:
  const DuplicateParams& p_;
};

inline constexpr FaultKind kDuplicateFault =
    fault_kind<DuplicateParams, DuplicateEffect>("duplicate", "send matching frames again", {.link_or_device = true});

}  // namespace lauv::bridge::kinds
