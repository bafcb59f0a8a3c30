// What inject and flood share: a CAN frame or serial bytes, put on the link once or at a rate.
#pragma once

#include "faults/fault_limits.h"
#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct TrafficParams : FaultParams {
  std::string frame;             // candump syntax ID#DATA, as written
  can::CanFrame can_frame;       // ... and parsed
  std::vector<std::uint8_t> bytes;  // on a serial link
  double rate_hz = 0.0;          // 0: once

  void declare(ParamSchema& s) override {
    s.custom("frame", "text: a CAN frame in candump syntax, ID#DATA",
             [this](const YAML::Node& n, const std::string& file, const std::string& path) {
               read_candump_frame(n, file, path, frame, can_frame);
             })
        .custom("bytes", "text: hex bytes for a serial link",
                [this](const YAML::Node& n, const std::string& file, const std::string& path) {
                  bytes = read_hex_bytes(n, file, path);
                })
        .number("rate_hz", &rate_hz, 0.0, 100000.0, "Hz", "how often (0: once)");
  }
  // Exactly one of frame or bytes.
  std::optional<FaultProblem> one_of_frame_or_bytes(const char* kind, const std::set<std::string>& given) const {
    if (given.count("frame") != given.count("bytes")) return std::nullopt;
    return FaultProblem{FaultProblem::At::kParams, "params.frame",
                        fmt::format("{} needs exactly one of frame (CAN) or bytes (serial)", kind)};
  }
  std::optional<FaultProblem> against_target(const char* kind, const FaultTarget& t) const override {
    if (bytes.empty() || !t.link.empty() || !t.device.empty()) return std::nullopt;
    return FaultProblem{FaultProblem::At::kFault, "target.link",
                        fmt::format("{} bytes needs a serial link (target.link or target.device)", kind)};
  }
  bool needs_can_bus() const override { return !frame.empty(); }
};

class TrafficEffect : public FaultEffect {
 public:
  explicit TrafficEffect(const TrafficParams& p) : p_(p) {}
  void on_activate(FaultEntry&, FaultEngine&, const FaultActivation&) override {
    emitted_ = 0;
    emitted_once_ = false;
  }
  void can_injections(FaultEntry& e, FaultEngine& engine, double t0_s, double t1_s, std::vector<FaultedFrame>& out) override {
    if (p_.frame.empty()) return;
    const auto send = [&](double t) {
      out.push_back({p_.can_frame, t, e.id, "injected"});
      ++e.frames_touched;
    };
    if (p_.rate_hz <= 0.0) {
      once(e, engine, t0_s, send);
    } else {
      at_rate(e, p_.rate_hz, emitted_, t0_s, t1_s, send);
    }
  }
  void serial_injections(FaultEntry& e, FaultEngine& engine, const std::string& device, double t0_s, double t1_s, bool to_onboard,
                         std::vector<ByteChunk>& out) override {
    if (!engine.matches_serial(e, device, to_onboard) || p_.bytes.empty()) return;
    const auto send = [&](double t) {
      ByteChunk c{p_.bytes, t};
      ++e.frames_touched;
      engine.mark_serial(e, device, c.bytes.data(), c.bytes.size(), to_onboard, "injected");
      out.push_back(std::move(c));
    };
    if (p_.rate_hz <= 0.0) {
      once(e, engine, t0_s, send);
    } else {
      at_rate(e, p_.rate_hz, emitted_, t0_s, t1_s, send);
    }
  }

 private:
  // Once, at the first injection pass after the activation; without a duration that is all.
  template <typename Send>
  void once(FaultEntry& e, FaultEngine& engine, double t0_s, Send&& send) {
    if (emitted_once_) return;
    send(t0_s);
    emitted_once_ = true;
    if (!e.spec.duration_s) engine.done(e, t0_s);
  }
  const TrafficParams& p_;
  std::uint64_t emitted_ = 0;  // since activation: the k-th is due at on_s + k / rate_hz
  bool emitted_once_ = false;
};

}  // namespace lauv::bridge::kinds
