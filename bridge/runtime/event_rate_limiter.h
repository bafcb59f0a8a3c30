// Bounds the event lines a flood can cause: at most kMaxPerSecond events of one kind from one
// device per second of virtual time reach events.jsonl; the rest are counted, and the first
// event of that kind after its second says how many were left out. A garbage burst or a
// flood of bad frames then costs a bounded number of writes, and nothing is silently lost.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "can_twin.h"  // shim::EventSink

namespace lauv::bridge {

class EventRateLimiter : public shim::EventSink {
 public:
  static constexpr int kMaxPerSecond = 50;
  explicit EventRateLimiter(shim::EventSink& out) : out_(out) {}
  void event(double t_s, const std::string& device, const std::string& kind, const std::string& detail) override;
  void measured(double t_s, const std::string& device, const char* quantity, double value) override {
    out_.measured(t_s, device, quantity, value);  // not events: never limited
  }
  std::uint64_t suppressed() const { return suppressed_; }

 private:
  struct Window {
    double start_s = -1.0;
    int passed = 0;
    std::uint64_t suppressed = 0;
  };
  shim::EventSink& out_;
  std::map<std::pair<std::string, std::string>, Window> windows_;
  std::uint64_t suppressed_ = 0;
};

}  // namespace lauv::bridge
