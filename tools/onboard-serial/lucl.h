// LUCL, the LSTS framing of the BROOM and the SCRTv4 (broom.md, scrtv4.md): sync 0x2A,
// SIZE = payload length + 1, CMD, payload, CSUM = XOR of every earlier byte OR 0x80.
// The parser behaves like DUNE's: non-sync bytes are skipped while idle, SIZE and CMD are
// taken without checks, a bad checksum drops the frame and is counted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <deque>
#include <optional>
#include <vector>

namespace lauv::onboard_serial {

inline constexpr std::uint8_t kLuclSync = 0x2A;

struct LuclFrame {
  std::uint8_t command = 0;
  std::vector<std::uint8_t> payload;
  bool is_error() const { return command >= 0xE0 && command <= 0xEF; }
};

std::vector<std::uint8_t> lucl_encode(std::uint8_t command, const std::vector<std::uint8_t>& payload = {});

class LuclParser {
 public:
  void feed(const std::vector<std::uint8_t>& bytes);
  std::optional<LuclFrame> next();  // the next complete, intact frame
  std::uint64_t bad_checksums() const { return bad_checksums_; }
  std::uint64_t skipped_bytes() const { return skipped_bytes_; }
  void reset() { state_ = State::kIdle; pending_.clear(); }

 private:
  enum class State { kIdle, kSize, kCommand, kBody };
  void consume(std::uint8_t byte);

  State state_ = State::kIdle;
  std::uint8_t size_ = 0;
  std::uint8_t command_ = 0;
  std::uint8_t checksum_ = 0;
  std::vector<std::uint8_t> body_;
  std::deque<LuclFrame> pending_;
  std::uint64_t bad_checksums_ = 0;
  std::uint64_t skipped_bytes_ = 0;
};

// What DUNE's LUCL table calls the device error codes 0xE0..0xE8.
const char* lucl_error_text(std::uint8_t command);

}  // namespace lauv::onboard_serial

#include "serial_port.h"

namespace lauv::onboard_serial {

// A LUCL device on its serial line: frames out, intact frames in; device error frames are
// counted and kept apart from replies.
class LuclLink {
 public:
  explicit LuclLink(SerialPort& port) : port_(port) {}
  void send(std::uint8_t command, const std::vector<std::uint8_t>& payload = {});
  // Blocks until an intact frame with this command arrives (other frames are dropped, as
  // DUNE's start-up waits do) or the timeout passes.
  std::optional<LuclFrame> await(std::uint8_t command, double timeout_s);
  // Every intact non-error frame that has arrived, without waiting.
  std::vector<LuclFrame> receive_now();
  void clear() { parser_.reset(); }

  SerialPort& port() { return port_; }
  std::uint64_t error_frames() const { return error_frames_; }
  std::uint64_t bad_checksums() const { return parser_.bad_checksums(); }
  std::uint8_t last_error_code() const { return last_error_code_; }

 private:
  void take_errors(std::vector<LuclFrame>& frames);

  SerialPort& port_;
  LuclParser parser_;
  std::uint64_t error_frames_ = 0;
  std::uint8_t last_error_code_ = 0;
};

}  // namespace lauv::onboard_serial
