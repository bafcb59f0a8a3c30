// A serial device twin: the firmware of one real serial device as a state machine on the
// virtual clock. Bytes in (exactly as the on-board driver wrote them, in any fragmentation),
// bytes out with the virtual time the device starts sending them. No file descriptors,
// no clocks: the bridge moves the bytes and paces them at the line's baud rate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "device_twin.h"
#include "device_world.h"

namespace lauv::shim {

// One human-readable line per complete frame or sentence: what the twin understood of the
// driver's bytes (from_driver), why it rejected them, and what it answered (with physical
// values). t_s: virtual time the request took effect / the reply starts sending.
class DecodedSink {
 public:
  virtual ~DecodedSink() = default;
  virtual void decoded(double t_s, bool from_driver, std::string_view text) = 0;
};

struct SerialCounters {
  std::uint64_t bytes_in = 0;
  std::uint64_t bytes_out = 0;
  std::uint64_t requests = 0;      // complete, valid requests/sentences handled
  std::uint64_t bad_requests = 0;  // checksum, framing or format errors (the device's reaction applied)
  std::uint64_t discarded_bytes = 0;  // noise skipped while resynchronising
};

class SerialTwin : public DeviceTwin {
 public:
  const SerialCounters& counters() const { return counters_; }
  // A serial device answers from power-on; a device with a boot phase or error states says so.
  DeviceHealth health() const override { return DeviceHealth::kNormal; }
  virtual int default_baud() const = 0;

  // Bytes from the on-board driver at virtual time t_s (the step they take effect in).
  virtual void receive(const std::uint8_t* data, std::size_t n, double t_s, const DeviceWorld& world) = 0;
  // The physics published the truth of t_s and next_deadline_s() falls before t_s + dt_s:
  // the twin's timers run and what is due in [t_s, t_s + dt_s) goes out (called when nothing
  // is due, it does nothing).
  virtual void advance(double t_s, double dt_s, const DeviceWorld& world, TwinOutput& out) = 0;
  // Output the device has already decided on (replies after their latency, queued lines)
  // that is due before t_end_s, without running its own timers: the bridge calls it right
  // after receive(), so a reply leaves at arrival + latency instead of at the next advance().
  // (Never beyond the end of the last advance(): t_end_s is at most that.)
  virtual void emit_replies(double /*t_s*/, double /*t_end_s*/, TwinOutput& /*out*/) {}
  // The on-board side closed and reopened the port, or changed its line settings.
  virtual void on_port_reopened(double /*t_s*/) {}
  virtual void on_baud_changed(int /*baud*/, double /*t_s*/) {}
  // Power cycle.
  virtual void reset(double /*t_s*/) {}
  // Fault injection: answer every request with the protocol's error reply (code: the
  // protocol's error/exception code, -1 the device's usual one; empty: answer normally again).
  // False: the device's protocol has no error replies (or not that code).
  virtual bool set_error_reply(std::optional<int> /*code*/) { return false; }
  // Where decoded lines go (nullptr: none, and decoding costs nothing).
  void set_decoded_sink(DecodedSink* sink) { decoded_ = sink; }

 protected:
  SerialTwin(std::string name, EventSink* events) : DeviceTwin(std::move(name), events) {}
  // Decoded lines. The format is only evaluated when a sink is set; wrap expensive
  // arguments in `if (decoding())`.
  bool decoding() const { return decoded_ != nullptr; }
  DecodedSink* decoded_sink() const { return decoded_; }
  template <class... Args>
  void decoded_request(double t_s, fmt::format_string<Args...> format, Args&&... args) {
    if (decoded_ != nullptr) decoded_->decoded(t_s, true, fmt::format(format, std::forward<Args>(args)...));
  }
  template <class... Args>
  void decoded_reply(double t_s, fmt::format_string<Args...> format, Args&&... args) {
    if (decoded_ != nullptr) decoded_->decoded(t_s, false, fmt::format(format, std::forward<Args>(args)...));
  }
  // The text of a reply line to send later with its bytes (empty without a sink).
  template <class... Args>
  std::string decoded_text(fmt::format_string<Args...> format, Args&&... args) const {
    return decoded_ != nullptr ? fmt::format(format, std::forward<Args>(args)...) : std::string();
  }
  SerialCounters counters_;

 private:
  DecodedSink* decoded_ = nullptr;
};

}  // namespace lauv::shim
