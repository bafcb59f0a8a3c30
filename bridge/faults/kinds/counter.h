// counter: the E2E counter of matching frames frozen, reset at activation, or skipping;
// the frames are sealed again, so only the counter is wrong.
#pragma once

#include <map>

#include "e2e.h"
#include "kind_tools.h"

namespace lauv::bridge::kinds {

enum class CounterMode { kFreeze, kReset, kSkip };

struct CounterParams final : FaultParams {
  CounterMode mode = CounterMode::kFreeze;
  int skip = 2;
  void declare(ParamSchema& s) override {
    s.choice("mode", {"freeze", "reset", "skip"}, [this](size_t i) { mode = static_cast<CounterMode>(i); }, "what the counter does")
        .integer("skip", &skip, 1, 15, "mode skip: the step");
  }
  bool needs_can_bus() const override { return true; }
};

class CounterEffect final : public FaultEffect {
 public:
  explicit CounterEffect(const CounterParams& p) : p_(p) {}
  void on_activate(FaultEntry&, FaultEngine&, const FaultActivation&) override {
    base_.clear();
    frames_.clear();
  }
  FaultPass can_out(FaultEntry& e, FaultEngine& engine, CanPass& pass) override {
    if (!engine.matches_can(e, pass.current.frame, true)) return FaultPass::kOn;
    can::CanFrame& f = pass.current.frame;
    const can::CanFrame original = f;
    const can::MessageDef* m = engine.dbc().find_message(f.id, f.extended);
    if (m != nullptr) {
      if (const can::SignalDef* counter = m->find_signal("Counter")) {
        const int now = static_cast<int>(can::decode_raw(*counter, f.data.data()));
        const auto base = base_.try_emplace(f.id, now).first;
        const std::uint64_t k = frames_[f.id]++;
        int value = now;
        if (p_.mode == CounterMode::kFreeze) value = base->second;
        if (p_.mode == CounterMode::kReset) value = now - base->second;  // restarts at 0 at activation
        if (p_.mode == CounterMode::kSkip) value = base->second + static_cast<int>(k % 16) * p_.skip;
        can::seal(*m, f, static_cast<std::uint8_t>(((value % 16) + 16) % 16));
      }
    }
    ++e.frames_touched;
    engine.mark_can(e, f, true, "altered", &original);
    return FaultPass::kOn;
  }

 private:
  const CounterParams& p_;
  std::map<std::uint32_t, int> base_;              // per ID: the counter at activation
  std::map<std::uint32_t, std::uint64_t> frames_;  // per ID: frames since
};

inline constexpr FaultKind kCounterFault = fault_kind<CounterParams, CounterEffect>(
    "counter", "E2E counter frozen, reset at activation, or skipping", {.link_or_device = true});

}  // namespace lauv::bridge::kinds
