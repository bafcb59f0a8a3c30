// A serial device twin: the firmware of one real serial device as a state machine on the
// virtual clock. Bytes in (exactly as the on-board driver wrote them, in any fragmentation),
// bytes out with the virtual time the device starts sending them, handed over as soon as the
// device has decided them. No file descriptors, no clocks, no queue of its own: the bridge
// holds what is decided until its time, passes it through the faults and paces it at the
// line's baud rate.
#pragma once

#include <algorithm>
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

// What a serial device has decided to send, starting at its time.
struct SerialBlock {
  std::vector<std::uint8_t> bytes;
  std::string decoded;     // its decoded line, reported when it goes out (empty: none)
  bool line_echo = false;  // the line's own echo (an RS-485 transceiver's), not the device's: device faults leave it alone
};

// Where a serial twin's decisions go (the bridge's port runtime, a test's recorder). They are
// held there until their time, so a power cycle still loses them and a fault judges them as
// they leave, not when the device decided them.
class SerialOutput {
 public:
  virtual ~SerialOutput() = default;
  virtual void send(double t_send_s, SerialBlock block) = 0;
  // Everything decided and not yet sent is lost (a power cycle; a port reopen that loses the
  // device's queue). Returns the bytes lost.
  virtual std::size_t discard_unsent() = 0;
};

class SerialTwin : public DeviceTwin {
 public:
  const SerialCounters& counters() const { return counters_; }
  // A serial device answers from power-on; a device with a boot phase or error states says so.
  DeviceHealth health() const override { return DeviceHealth::kNormal; }
  virtual int default_baud() const = 0;

  // Where what the device decides goes (without one: nowhere).
  void set_output(SerialOutput* out) { output_ = out; }

  // Bytes from the on-board driver at virtual time t_s (when they take effect): the replies
  // they cause go to the output at once, each at its own time (arrival + the device's latency).
  virtual void receive(const std::uint8_t* data, std::size_t n, double t_s, const DeviceWorld& world) = 0;
  // The physics published the truth of t_s and next_deadline_s() falls before t_s + dt_s:
  // the twin's timers due in [t_s, t_s + dt_s) run (periodic output, timeouts, a wavefront's
  // arrival) and what they decide goes to the output (called when nothing is due, it does
  // nothing). The truth exists only at the physics steps, so this is when a device samples it.
  virtual void advance(double t_s, double dt_s, const DeviceWorld& world) = 0;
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
  // The device starts sending `bytes` at t_send_s (decoded: its decoded line, if decoding).
  void send(double t_send_s, std::vector<std::uint8_t> bytes, std::string decoded = {}) {
    counters_.bytes_out += bytes.size();
    if (output_ != nullptr) output_->send(t_send_s, SerialBlock{std::move(bytes), std::move(decoded), false});
  }
  // Bytes the line itself returns at t_s (they leave the device's port too).
  void send_line_echo(double t_s, const std::uint8_t* data, std::size_t n) {
    counters_.bytes_out += n;
    if (output_ != nullptr) output_->send(t_s, SerialBlock{std::vector<std::uint8_t>(data, data + n), {}, true});
  }
  // What the device decided and has not sent is lost with its state.
  void discard_unsent() {
    if (output_ != nullptr) counters_.bytes_out -= std::min<std::uint64_t>(counters_.bytes_out, output_->discard_unsent());
  }
  SerialCounters counters_;

 private:
  DecodedSink* decoded_ = nullptr;
  SerialOutput* output_ = nullptr;
};

}  // namespace lauv::shim
