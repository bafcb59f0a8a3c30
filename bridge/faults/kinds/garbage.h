// garbage: random bytes (1 to 16 a chunk) on a serial line at rate_hz.
#pragma once

#include "faults/fault_limits.h"
#include "kind_tools.h"

namespace lauv::bridge::kinds {

struct GarbageParams final : FaultParams {
  double rate_hz = 0.0;
  void declare(ParamSchema& s) override { s.number("rate_hz", &rate_hz, 0.0, 100000.0, "Hz", "chunks a second"); }
  std::optional<FaultProblem> missing(const std::set<std::string>&) const override {
    if (rate_hz > 0) return std::nullopt;
    return FaultProblem{FaultProblem::At::kParams, "params.rate_hz", "garbage needs rate_hz > 0"};
  }
  std::optional<std::string> over_budget(const LinkBudget& link) const override {
    if (link.serial_baud <= 0) return std::nullopt;
    const double line_bytes_per_s = serial_line_bytes_per_s(link.serial_baud);
    if (kGarbageMeanChunkBytes * rate_hz <= line_bytes_per_s) return std::nullopt;
    return fmt::format("garbage at {} Hz ({} bytes a chunk on average) needs {:.0f} bytes/s; the line carries {:.0f} bytes/s at {} baud",
                       rate_hz, kGarbageMeanChunkBytes, kGarbageMeanChunkBytes * rate_hz, line_bytes_per_s, link.serial_baud);
  }
};

class GarbageEffect final : public FaultEffect {
 public:
  explicit GarbageEffect(const GarbageParams& p) : p_(p) {}
  void on_activate(FaultEntry&, FaultEngine&, const FaultActivation&) override { emitted_ = 0; }
  void serial_injections(FaultEntry& e, FaultEngine& engine, const std::string& device, double t0_s, double t1_s, bool to_onboard,
                         std::vector<ByteChunk>& out) override {
    if (!engine.matches_serial(e, device, to_onboard)) return;
    at_rate(e, p_.rate_hz, emitted_, t0_s, t1_s, [&](double t) {
      ByteChunk c{{}, t};
      c.bytes.resize(1 + static_cast<std::size_t>(e.random.uniform() * 16));
      for (auto& b : c.bytes) b = static_cast<std::uint8_t>(e.random.next_u64());
      ++e.frames_touched;
      engine.mark_serial(e, device, c.bytes.data(), c.bytes.size(), to_onboard, "garbage");
      out.push_back(std::move(c));
    });
  }

 private:
  const GarbageParams& p_;
  std::uint64_t emitted_ = 0;
};

inline constexpr FaultKind kGarbageFault = fault_kind<GarbageParams, GarbageEffect>(
    "garbage", "random bytes on a serial line", {.link_or_device = true, .serial_link = true});

}  // namespace lauv::bridge::kinds
