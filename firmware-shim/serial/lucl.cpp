#include "lucl.h"

#include <algorithm>

#include <fmt/format.h>

namespace lauv::shim::lucl {

std::uint8_t checksum(const std::uint8_t* data, std::size_t n) {
  std::uint8_t x = 0;
  for (std::size_t i = 0; i < n; ++i) x = static_cast<std::uint8_t>(x ^ data[i]);
  return static_cast<std::uint8_t>(x | 0x80);
}

std::vector<std::uint8_t> encode_frame(std::uint8_t cmd, std::span<const std::uint8_t> payload) {
  if (payload.size() > kMaxPayload) return {};
  std::vector<std::uint8_t> f;
  f.reserve(payload.size() + 4);
  f.push_back(kSync);
  f.push_back(static_cast<std::uint8_t>(payload.size() + 1));
  f.push_back(cmd);
  f.insert(f.end(), payload.begin(), payload.end());
  f.push_back(checksum(f.data(), f.size()));
  return f;
}

FrameParser::Result FrameParser::push(std::uint8_t byte) {
  switch (state_) {
    case State::kIdle:
      if (byte != kSync) return Result::kStrayByte;
      running_xor_ = byte;
      state_ = State::kSize;
      return Result::kPending;
    case State::kSize:
      if (byte == 0 || byte > max_size_) {
        state_ = State::kIdle;
        return byte == 0 ? Result::kSizeZero : Result::kSizeTooLarge;
      }
      size_ = byte;
      running_xor_ = static_cast<std::uint8_t>(running_xor_ ^ byte);
      state_ = State::kCmd;
      return Result::kPending;
    case State::kCmd:
      frame_.cmd = byte;
      frame_.payload.clear();
      running_xor_ = static_cast<std::uint8_t>(running_xor_ ^ byte);
      state_ = size_ > 1 ? State::kPayload : State::kChecksum;
      return Result::kPending;
    case State::kPayload:
      frame_.payload.push_back(byte);
      running_xor_ = static_cast<std::uint8_t>(running_xor_ ^ byte);
      if (frame_.payload.size() + 1 >= size_) state_ = State::kChecksum;
      return Result::kPending;
    case State::kChecksum:
      state_ = State::kIdle;
      return byte == (running_xor_ | 0x80) ? Result::kFrame : Result::kBadChecksum;
  }
  return Result::kPending;
}

std::size_t FrameParser::partial_bytes() const {
  switch (state_) {
    case State::kIdle: return 0;
    case State::kSize: return 1;
    case State::kCmd: return 2;
    case State::kPayload:
    case State::kChecksum: return 3 + frame_.payload.size();
  }
  return 0;
}

void FrameParser::reset() {
  state_ = State::kIdle;
  frame_.payload.clear();
}

std::string to_hex(std::span<const std::uint8_t> bytes) {
  std::string s;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (i > 0) s += ' ';
    s += fmt::format("{:02X}", bytes[i]);
  }
  return s;
}

const char* error_name(std::uint8_t code) {
  switch (code) {
    case kErrorInvalidCommand: return "invalid command";
    case kErrorLostSync: return "lost synchronization";
    case kErrorParser: return "parser error";
    case kErrorDataOverrun: return "data overrun";
    case kErrorBufferOverflow: return "buffer overflow";
    case kErrorInvalidChecksum: return "invalid checksum";
    case kErrorParserBug: return "parser bug";
    case kErrorInvalidArguments: return "invalid command arguments";
    default: return "unknown error";
  }
}

}  // namespace lauv::shim::lucl

namespace lauv::shim {

LuclDeviceTwin::LuclDeviceTwin(std::string name, EventSink* events, const LinkParams& link)
    : SerialTwin(std::move(name), events), link_(link), parser_(std::min(link.receive_buffer_size, lucl::kMaxSize)) {}

void LuclDeviceTwin::receive(const std::uint8_t* data, std::size_t n, double t_s, const DeviceWorld& world) {
  counters_.bytes_in += n;
  if (n == 0) return;
  if (!listening(t_s)) {
    counters_.discarded_bytes += n;
    return;
  }
  // A frame that stalled (the driver died mid-write, the port was reopened): drop it, so
  // the first byte of the next write starts from idle.
  if (parser_.partial_bytes() > 0 && t_s - last_byte_s_ > link_.partial_frame_timeout_s) {
    counters_.discarded_bytes += parser_.partial_bytes();
    ++counters_.bad_requests;
    log_event(t_s, "partial_frame_dropped", fmt::format("{} bytes, stalled {:.3f} s", parser_.partial_bytes(), t_s - last_byte_s_));
    parser_.reset();
  }
  last_byte_s_ = t_s;
  for (std::size_t i = 0; i < n; ++i) {
    if (!listening(t_s)) {  // a RESET earlier in this chunk rebooted the MCU
      counters_.discarded_bytes += n - i;
      return;
    }
    handle_parser_result(parser_.push(data[i]), data[i], t_s, world);
  }
}

void LuclDeviceTwin::handle_parser_result(lucl::FrameParser::Result result, std::uint8_t byte, double t_s,
                                          const DeviceWorld& world) {
  using Result = lucl::FrameParser::Result;
  switch (result) {
    case Result::kPending:
      return;
    case Result::kFrame:
      if (forced_error_) {
        reply_error(*forced_error_, t_s, "fault injection: error reply");
      } else {
        on_frame(parser_.frame(), t_s, world);
      }
      return;
    case Result::kStrayByte:
      // The firmware reports every byte outside a frame (DUNE's BROOM baud probe relies on it).
      ++counters_.discarded_bytes;
      decoded_request(t_s, "stray byte {:02X} outside a frame", byte);
      reply(lucl::kErrorLostSync, {}, t_s, decoded_text("E1 lost synchronization"));
      return;
    case Result::kSizeZero:
    case Result::kSizeTooLarge:
      counters_.discarded_bytes += 2;
      reply_error(result == Result::kSizeZero ? lucl::kErrorParser : lucl::kErrorBufferOverflow, t_s,
                  fmt::format("2A {:02X}: SIZE {}", byte, byte == 0 ? "0" : "too large"));
      return;
    case Result::kBadChecksum: {
      const lucl::Frame& f = parser_.frame();
      counters_.discarded_bytes += f.payload.size() + 4;
      reply_error(lucl::kErrorInvalidChecksum, t_s,
                  fmt::format("bad checksum {:02X} (expected {:02X}) on CMD {:02X} with {} payload bytes", byte,
                              lucl::encode_frame(f.cmd, f.payload).back(), f.cmd, f.payload.size()));
      return;
    }
  }
}

void LuclDeviceTwin::on_port_reopened(double t_s) {
  // Whatever half frame was on the line belongs to the old session.
  if (parser_.partial_bytes() > 0) {
    counters_.discarded_bytes += parser_.partial_bytes();
    log_event(t_s, "partial_frame_dropped", fmt::format("{} bytes at port reopen", parser_.partial_bytes()));
  }
  parser_.reset();
}

void LuclDeviceTwin::reply(std::uint8_t cmd, std::span<const std::uint8_t> payload, double t_request_s,
                           std::string decoded) {
  send_at(lucl::encode_frame(cmd, payload), t_request_s + link_.reply_latency_s, std::move(decoded));
}

void LuclDeviceTwin::reply_error(std::uint8_t code, double t_request_s, const std::string& why) {
  ++counters_.bad_requests;
  log_event(t_request_s, "bad_request", fmt::format("E{:X}: {}", code & 0x0F, why));
  decoded_request(t_request_s, "rejected: {}", why);
  reply(code, {}, t_request_s, decoded_text("{:02X} {}", code, lucl::error_name(code)));
}

void LuclDeviceTwin::send_at(std::vector<std::uint8_t> frame, double t_send_s, std::string decoded) {
  if (frame.empty()) return;
  send(t_send_s, std::move(frame), std::move(decoded));
}

void LuclDeviceTwin::reset_link() {
  parser_.reset();
  discard_unsent();
}

bool LuclDeviceTwin::set_error_reply(std::optional<int> code) {
  if (code && *code == -1) code = 0xE2;  // "parser error"
  if (code && (*code < 0xE0 || *code > 0xEF)) return false;
  forced_error_ = code ? std::optional<std::uint8_t>(static_cast<std::uint8_t>(*code)) : std::nullopt;
  return true;
}

}  // namespace lauv::shim
