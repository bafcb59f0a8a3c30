// error_reply: every request answered with the protocol's error reply (a Keller exception,
// a LUCL error frame), for the devices whose protocol has one.
#pragma once

#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct ErrorReplyParams final : FaultParams {
  std::optional<int> code;  // the protocol's code (default: the device's choice)
  void declare(ParamSchema& s) override { s.integer("code", &code, 1, 255, "the protocol's error code"); }
  std::optional<std::string> refusal(const FaultSpec& spec, const FaultRunInfo& run, const std::string& device) const override {
    const auto& with = run.error_reply_devices;
    if (std::find(with.begin(), with.end(), device) != with.end()) return std::nullopt;
    std::string list;
    for (const auto& d : with) list += (list.empty() ? "" : ", ") + d;
    return fmt::format("'{}' has no error replies in its protocol (devices with them: {})", spec.target.device,
                       list.empty() ? "none in this run" : list);
  }
};

class ErrorReplyEffect final : public FaultEffect {
 public:
  explicit ErrorReplyEffect(const ErrorReplyParams& p) : p_(p) {}
  void on_activate(FaultEntry& e, FaultEngine& engine, const FaultActivation&) override {
    engine.queue_error_reply(e.spec.target.device, p_.code.value_or(-1));
  }
  // Back to normal replies at the next update.
  void on_deactivate(FaultEntry& e, FaultEngine& engine) override { engine.queue_error_reply(e.spec.target.device, std::nullopt); }

 private:
  const ErrorReplyParams& p_;
};

inline constexpr FaultKind kErrorReplyFault = fault_kind<ErrorReplyParams, ErrorReplyEffect>(
    "error_reply", "every request answered with the protocol's error reply (Keller exception 2, LUCL error frame E2 by default)",
    {.device = true});

}  // namespace lauv::bridge::kinds
