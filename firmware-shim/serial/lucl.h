// LSTS LUCL framing, as DUNE's LUCL protocol and the BROOM and SCRTv4 firmware use it:
//   0x2A  SIZE  CMD  payload[SIZE-1]  CSUM        SIZE = payload length + 1 (1..127)
//   CSUM = (XOR of every earlier byte) | 0x80     no byte stuffing: 0x2A may sit in a payload
// An encoder, an incremental device-side parser, and the base of the twins that speak it
// (parser events -> error frames, replies after the device's latency, counters).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <span>
#include <string>
#include <vector>

#include "serial_twin.h"

namespace lauv::shim::lucl {

constexpr std::uint8_t kSync = 0x2A;
constexpr std::size_t kMaxSize = 127;               // DUNE desynchronises on anything larger
constexpr std::size_t kMaxPayload = kMaxSize - 1;   // SIZE counts the checksum byte

// Error report codes (CMD 0xE0..0xEF, no payload), DUNE's LUCL table.
enum ErrorCode : std::uint8_t {
  kErrorInvalidCommand = 0xE0,
  kErrorLostSync = 0xE1,
  kErrorParser = 0xE2,
  kErrorDataOverrun = 0xE3,
  kErrorBufferOverflow = 0xE4,
  kErrorInvalidChecksum = 0xE5,
  kErrorParserBug = 0xE6,
  kErrorInvalidArguments = 0xE7,
};

// Reserved LUCL command codes.
constexpr std::uint8_t kCmdVersion = 0x00;
constexpr std::uint8_t kCmdReset = 0xFF;

// (XOR of the bytes) | 0x80.
std::uint8_t checksum(const std::uint8_t* data, std::size_t n);

// A complete frame. Empty if the payload does not fit (never a malformed frame).
std::vector<std::uint8_t> encode_frame(std::uint8_t cmd, std::span<const std::uint8_t> payload);
inline std::vector<std::uint8_t> encode_frame(std::uint8_t cmd) { return encode_frame(cmd, {}); }
inline std::vector<std::uint8_t> error_frame(std::uint8_t code) { return encode_frame(code); }

struct Frame {
  std::uint8_t cmd = 0;
  std::vector<std::uint8_t> payload;
};

// Device-side receiver, one byte at a time. Idle: bytes other than 0x2A are stray (the
// device answers them with E1). After a sync byte, SIZE is checked against the receive
// buffer (a SIZE 0 or too large one returns to idle at once: the 0x2A was noise), then
// CMD and SIZE-1 payload bytes are taken whatever their values, then the checksum. A bad
// checksum drops the frame and returns to idle, as the firmware does.
class FrameParser {
 public:
  enum class Result { kPending, kFrame, kStrayByte, kSizeZero, kSizeTooLarge, kBadChecksum };

  explicit FrameParser(std::size_t max_size = kMaxSize) : max_size_(max_size) {}
  Result push(std::uint8_t byte);
  // The frame just completed (kFrame), or the one just dropped (kBadChecksum).
  const Frame& frame() const { return frame_; }
  // Bytes of a frame in progress (0 when idle): what a reset would throw away.
  std::size_t partial_bytes() const;
  void reset();

 private:
  enum class State { kIdle, kSize, kCmd, kPayload, kChecksum };
  std::size_t max_size_;
  State state_ = State::kIdle;
  std::uint8_t size_ = 0;
  std::uint8_t running_xor_ = 0;
  Frame frame_;
};

std::string to_hex(std::span<const std::uint8_t> bytes);
// DUNE's LUCL error text for an error CMD (E0..EF).
const char* error_name(std::uint8_t code);

}  // namespace lauv::shim::lucl

namespace lauv::shim {

// The part every LUCL device shares: its receive parser with the firmware's error reports,
// and its outgoing frames, each at its own virtual time.
class LuclDeviceTwin : public SerialTwin {
 public:
  void receive(const std::uint8_t* data, std::size_t n, double t_s, const DeviceWorld& world) final;
  void advance(double t_s, double dt_s, const DeviceWorld& world) final { on_advance(t_s, dt_s, world); }
  double next_deadline_s() const final { return own_deadline_s(); }
  void on_port_reopened(double t_s) override;
  bool set_error_reply(std::optional<int> code) override;  // an error frame CMD 0xE0-0xEF (default E2)

 protected:
  struct LinkParams {
    double reply_latency_s;
    double partial_frame_timeout_s;  // a frame stalled this long is dropped
    std::size_t receive_buffer_size;  // largest SIZE the firmware accepts
  };
  LuclDeviceTwin(std::string name, EventSink* events, const LinkParams& link);

  // A valid frame from the host. The device answers with reply()/reply_error().
  virtual void on_frame(const lucl::Frame& frame, double t_s, const DeviceWorld& world) = 0;
  // Device logic when its own deadline falls in a physics step (watchdogs, streams).
  virtual void on_advance(double t_s, double dt_s, const DeviceWorld& world) = 0;
  // While booting the MCU does not listen.
  virtual bool listening(double /*t_s*/) const { return true; }
  // The device's own timers (on_advance's work); kNoDeadline_s: none.
  virtual double own_deadline_s() const = 0;

  // A reply, sent after the device's latency. decoded: its decoded line (decoded_text()).
  void reply(std::uint8_t cmd, std::span<const std::uint8_t> payload, double t_request_s, std::string decoded = {});
  // An error report; counts a bad request; the request's decoded line says why.
  void reply_error(std::uint8_t code, double t_request_s, const std::string& why);
  // A frame the device sends on its own at t_send_s.
  void send_at(std::vector<std::uint8_t> frame, double t_send_s, std::string decoded = {});
  // Power cycle: nothing half-received, nothing left to send.
  void reset_link();

 private:
  void handle_parser_result(lucl::FrameParser::Result result, std::uint8_t byte, double t_s, const DeviceWorld& world);

  LinkParams link_;
  lucl::FrameParser parser_;
  double last_byte_s_ = -1e9;
  std::optional<std::uint8_t> forced_error_;  // fault injection: every frame answered with this error
};

}  // namespace lauv::shim
