// signal: a DBC signal set to a value or offset by one in matching frames, then re-sealed.
#pragma once

#include "e2e.h"
#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct SignalParams final : FaultParams {
  std::string signal;
  std::optional<double> set_value;
  double offset = 0.0;
  double probability = 1.0;
  void declare(ParamSchema& s) override {
    s.text("signal", &signal, "the DBC signal's name")
        .number("set", &set_value, -1e300, 1e300, "", "the value it is given")
        .number("offset", &offset, -1e300, 1e300, "", "or what is added to it")
        .number("probability", &probability, 0.0, 1.0, "", "per frame")
        .apply_order({"probability", "signal", "set", "offset"});
  }
  std::optional<FaultProblem> missing(const std::set<std::string>& given) const override {
    if (!given.count("signal")) return FaultProblem{FaultProblem::At::kParams, "params.signal", "signal needs the signal's name"};
    if (!given.count("set") && !given.count("offset"))
      return FaultProblem{FaultProblem::At::kParams, "params.set", "signal needs set or offset"};
    return std::nullopt;
  }
  std::optional<FaultProblem> against_dbc(const FaultTarget& t, const can::Database& dbc) const override {
    for (std::uint32_t id : t.can_ids) {
      const can::MessageDef* m = dbc.find_message(id);
      if (m == nullptr || m->find_signal(signal) == nullptr)
        return FaultProblem{FaultProblem::At::kParams, "params.signal", fmt::format("message 0x{:03X} has no signal '{}'", id, signal)};
    }
    if (t.can_ids.empty()) return FaultProblem{FaultProblem::At::kFault, "target.message", "signal needs target.message (or id)"};
    return std::nullopt;
  }
  bool needs_can_bus() const override { return true; }
};

class SignalEffect final : public FaultEffect {
 public:
  explicit SignalEffect(const SignalParams& p) : p_(p) {}
  FaultPass can_out(FaultEntry& e, FaultEngine& engine, CanPass& pass) override { return alter(e, engine, pass, true); }
  FaultPass can_in(FaultEntry& e, FaultEngine& engine, CanPass& pass) override { return alter(e, engine, pass, false); }

 private:
  FaultPass alter(FaultEntry& e, FaultEngine& engine, CanPass& pass, bool to_onboard) {
    if (!engine.matches_can(e, pass.current.frame, to_onboard) || !engine.hits(e, p_.probability)) return FaultPass::kOn;
    can::CanFrame& f = pass.current.frame;
    const can::CanFrame original = f;
    const can::MessageDef* m = engine.dbc().find_message(f.id, f.extended);
    if (m != nullptr) {
      if (const can::SignalDef* sig = m->find_signal(p_.signal)) {
        const double v = p_.set_value ? *p_.set_value : can::decode(*sig, f.data.data()) + p_.offset;
        can::encode(*sig, v, f.data.data());
        const can::SignalDef* counter = m->find_signal("Counter");
        can::seal(*m, f, counter ? static_cast<std::uint8_t>(can::decode_raw(*counter, f.data.data())) : 0);
      }
    }
    ++e.frames_touched;
    engine.mark_can(e, f, to_onboard, "altered", &original);
    return FaultPass::kOn;
  }
  const SignalParams& p_;
};

inline constexpr FaultKind kSignalFault = fault_kind<SignalParams, SignalEffect>(
    "signal", "a DBC signal set or offset, frame re-sealed", {.link_or_device = true});

}  // namespace lauv::bridge::kinds
