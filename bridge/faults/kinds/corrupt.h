// corrupt: flip payload bits, break the CRC, give a wrong DLC, or truncate serial bytes.
#pragma once

#include "e2e.h"
#include "kind_tools.h"

namespace lauv::bridge::kinds {

enum class CorruptMode { kBits, kCrc, kDlc, kTruncate };

struct CorruptParams final : FaultParams {
  double probability = 1.0;
  CorruptMode mode = CorruptMode::kBits;
  int bits = 1;
  int dlc = -1;         // mode dlc: the wrong length (default: one less)
  int keep_bytes = -1;  // mode truncate: bytes kept (default: half)
  void declare(ParamSchema& s) override {
    s.number("probability", &probability, 0.0, 1.0, "", "per frame or chunk")
        .choice("mode", {"bits", "crc", "dlc", "truncate"}, [this](size_t i) { mode = static_cast<CorruptMode>(i); },
                "what is broken")
        .integer("bits", &bits, 1, 64, "bits flipped")
        .integer("dlc", &dlc, 0, 8, "mode dlc: the length sent")
        .integer("keep_bytes", &keep_bytes, 0, 4096, "mode truncate: bytes kept");
  }
};

class CorruptEffect final : public FaultEffect {
 public:
  explicit CorruptEffect(const CorruptParams& p) : p_(p) {}
  FaultPass can_out(FaultEntry& e, FaultEngine& engine, CanPass& pass) override { return can(e, engine, pass, true); }
  FaultPass can_in(FaultEntry& e, FaultEngine& engine, CanPass& pass) override { return can(e, engine, pass, false); }
  FaultPass serial_out(FaultEntry& e, FaultEngine& engine, SerialPass& pass) override {
    if (!engine.matches_serial(e, pass.device, true) || !engine.hits(e, p_.probability)) return FaultPass::kOn;
    auto& bytes = pass.chunk.bytes;
    if (p_.mode == CorruptMode::kTruncate || p_.mode == CorruptMode::kDlc) {
      const std::size_t keep = p_.keep_bytes >= 0 ? static_cast<std::size_t>(p_.keep_bytes) : bytes.size() / 2;
      bytes.resize(std::min(keep, bytes.size()));
    } else {
      flip_bits(e.random, bytes, p_.bits);
    }
    ++e.frames_touched;
    engine.mark_serial(e, pass.device, bytes.data(), bytes.size(), true, p_.mode == CorruptMode::kTruncate ? "truncated" : "corrupted");
    return FaultPass::kOn;
  }
  FaultPass serial_in(FaultEntry& e, FaultEngine& engine, SerialPass& pass) override {
    if (!engine.matches_serial(e, pass.device, false) || !engine.hits(e, p_.probability)) return FaultPass::kOn;
    auto& bytes = pass.chunk.bytes;
    if (p_.mode == CorruptMode::kTruncate) {
      bytes.resize(std::min(bytes.size(), p_.keep_bytes >= 0 ? static_cast<std::size_t>(p_.keep_bytes) : bytes.size() / 2));
    } else {
      flip_bits(e.random, bytes, p_.bits);
    }
    ++e.frames_touched;
    engine.mark_serial(e, pass.device, bytes.data(), bytes.size(), false, "corrupted");
    return FaultPass::kOn;
  }

 private:
  FaultPass can(FaultEntry& e, FaultEngine& engine, CanPass& pass, bool to_onboard) {
    if (!engine.matches_can(e, pass.current.frame, to_onboard) || !engine.hits(e, p_.probability)) return FaultPass::kOn;
    const can::CanFrame original = pass.current.frame;
    alter(e, engine, pass.current.frame);
    ++e.frames_touched;
    engine.mark_can(e, pass.current.frame, to_onboard, "corrupted", &original);
    return FaultPass::kOn;
  }
  void alter(FaultEntry& e, FaultEngine& engine, can::CanFrame& f) const {
    switch (p_.mode) {
      case CorruptMode::kBits: {
        const int payload_bits = std::max(1, 8 * f.len);
        for (int i = 0; i < p_.bits; ++i) {
          const auto bit = static_cast<int>(e.random.uniform() * payload_bits);
          f.data[static_cast<std::size_t>(bit / 8)] ^= static_cast<std::uint8_t>(1u << (bit % 8));
        }
        break;
      }
      case CorruptMode::kCrc: {
        const can::MessageDef* m = engine.dbc().find_message(f.id, f.extended);
        const can::SignalDef* crc = m ? m->find_signal("Crc") : nullptr;
        if (crc != nullptr) {
          const auto good = can::decode_raw(*crc, f.data.data());
          can::encode_raw(*crc, (good + 1 + static_cast<std::int64_t>(e.random.uniform() * 254)) & 0xFF, f.data.data());
        } else {
          f.data[f.len > 0 ? static_cast<std::size_t>(f.len - 1) : 0] ^= 0xFF;
        }
        break;
      }
      case CorruptMode::kDlc:
      case CorruptMode::kTruncate: {  // the frame arrives with another length
        const int len = p_.dlc >= 0 ? p_.dlc : (p_.keep_bytes >= 0 ? std::min(p_.keep_bytes, 8) : std::max(0, f.len - 1));
        f.len = static_cast<std::uint8_t>(len);
        break;
      }
    }
  }
  const CorruptParams& p_;
};

inline constexpr FaultKind kCorruptFault = fault_kind<CorruptParams, CorruptEffect>(
    "corrupt", "flip payload bits, break the CRC, wrong DLC, truncate serial bytes", {.link_or_device = true});

}  // namespace lauv::bridge::kinds
