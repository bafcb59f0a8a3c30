// The serial port's outbox in small, for benches without a bridge: what a twin decides is held
// until the bench releases its time (a power cycle can still lose it), as SerialPortRuntime
// holds it.
#pragma once

#include <cstddef>
#include <utility>

#include "serial_twin.h"
#include "timed_queue.h"

namespace lauv::test {

class HeldSerialOutput : public shim::SerialOutput {
 public:
  void send(double t_send_s, shim::SerialBlock block) override { held_.push(t_send_s, std::move(block)); }
  std::size_t discard_unsent() override {
    std::size_t n = 0;
    for (const auto& [t, block] : held_) n += block.bytes.size();
    held_.clear();
    return n;
  }
  bool holding() const { return !held_.empty(); }

 protected:
  // Every block due before t_end_s, in order, to f(t_send_s, block).
  template <class F>
  void release_before(double t_end_s, F&& f) {
    held_.pop_before(t_end_s, std::forward<F>(f));
  }

 private:
  shim::TimedQueue<shim::SerialBlock> held_;
};

}  // namespace lauv::test
