// delay: hold matching frames or chunks delay_s + U(0, jitter_s); CAN frames of one ID keep
// their order unless keep_order is false.
#pragma once

#include <map>

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct DelayParams final : FaultParams {
  double delay_s = 0.0;
  double jitter_s = 0.0;
  bool keep_order = true;
  void declare(ParamSchema& s) override {
    s.number("delay_s", &delay_s, 0.0, 60.0, "s", "added to every matching frame")
        .number("jitter_s", &jitter_s, 0.0, 60.0, "s", "plus up to this much more, uniformly")
        .boolean("keep_order", &keep_order, "frames of one ID stay in order");
  }
  std::optional<FaultProblem> missing(const std::set<std::string>& given) const override {
    if (given.count("delay_s") || given.count("jitter_s")) return std::nullopt;
    return FaultProblem{FaultProblem::At::kParams, "params.delay_s", "delay needs delay_s and/or jitter_s"};
  }
};

class DelayEffect final : public FaultEffect {
 public:
  explicit DelayEffect(const DelayParams& p) : p_(p) {}
  void on_activate(FaultEntry&, FaultEngine&, const FaultActivation&) override { last_delayed_s_.clear(); }
  FaultPass can_out(FaultEntry& e, FaultEngine& engine, CanPass& pass) override {
    if (!engine.matches_can(e, pass.current.frame, true)) return FaultPass::kOn;
    FaultedFrame& current = pass.current;
    double t = current.t_s + p_.delay_s + p_.jitter_s * e.random.uniform();
    if (p_.keep_order) {
      double& last = last_delayed_s_[current.frame.id];
      t = std::max(t, last);
      last = t;
    }
    current.t_s = t;
    current.fault_id = e.id;
    current.action = "delayed";
    ++e.frames_touched;
    return FaultPass::kOn;
  }
  FaultPass can_in(FaultEntry& e, FaultEngine& engine, CanPass& pass) override {
    if (!engine.matches_can(e, pass.current.frame, false)) return FaultPass::kOn;
    pass.current.t_s += p_.delay_s + p_.jitter_s * e.random.uniform();
    ++e.frames_touched;
    engine.mark_can(e, pass.arrived, false, "delayed");
    return FaultPass::kOn;
  }
  FaultPass serial_out(FaultEntry& e, FaultEngine& engine, SerialPass& pass) override { return serial(e, engine, pass, true); }
  FaultPass serial_in(FaultEntry& e, FaultEngine& engine, SerialPass& pass) override { return serial(e, engine, pass, false); }

 private:
  FaultPass serial(FaultEntry& e, FaultEngine& engine, SerialPass& pass, bool to_onboard) {
    if (!engine.matches_serial(e, pass.device, to_onboard)) return FaultPass::kOn;
    pass.chunk.t_s += p_.delay_s + p_.jitter_s * e.random.uniform();
    ++e.frames_touched;
    engine.mark_serial(e, pass.device, pass.chunk.bytes.data(), pass.chunk.bytes.size(), to_onboard, "delayed");
    return FaultPass::kOn;
  }
  const DelayParams& p_;
  std::map<std::uint32_t, double> last_delayed_s_;  // keep_order: per ID
};

inline constexpr FaultKind kDelayFault =
    fault_kind<DelayParams, DelayEffect>("delay", "hold matching frames delay_s + U(0, jitter_s)", {.link_or_device = true});

}  // namespace lauv::bridge::kinds
