#include "lucl.h"

namespace lauv::onboard_serial {

std::vector<std::uint8_t> lucl_encode(std::uint8_t command, const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> frame{kLuclSync, static_cast<std::uint8_t>(payload.size() + 1), command};
  for (const std::uint8_t b : payload) frame.push_back(b);
  std::uint8_t checksum = 0;
  for (const std::uint8_t b : frame) checksum ^= b;
  frame.push_back(static_cast<std::uint8_t>(checksum | 0x80u));
  return frame;
}

void LuclParser::feed(const std::vector<std::uint8_t>& bytes) {
  for (const std::uint8_t b : bytes) consume(b);
}

void LuclParser::consume(std::uint8_t byte) {
  switch (state_) {
    case State::kIdle:
      if (byte == kLuclSync) {
        checksum_ = byte;
        state_ = State::kSize;
      } else {
        ++skipped_bytes_;
      }
      return;
    case State::kSize:
      size_ = byte;
      checksum_ ^= byte;
      state_ = State::kCommand;
      return;
    case State::kCommand:
      command_ = byte;
      checksum_ ^= byte;
      body_.clear();
      state_ = State::kBody;
      if (size_ == 0) state_ = State::kIdle;  // never valid: DUNE would get lost here, we resync
      return;
    case State::kBody:
      body_.push_back(byte);
      if (body_.size() < size_) {
        checksum_ ^= byte;
        return;
      }
      state_ = State::kIdle;
      if (static_cast<std::uint8_t>(checksum_ | 0x80u) != byte) {
        ++bad_checksums_;
        return;
      }
      body_.pop_back();
      pending_.push_back(LuclFrame{command_, body_});
      return;
  }
}

std::optional<LuclFrame> LuclParser::next() {
  if (pending_.empty()) return std::nullopt;
  LuclFrame frame = std::move(pending_.front());
  pending_.pop_front();
  return frame;
}

const char* lucl_error_text(std::uint8_t command) {
  switch (command) {
    case 0xE0: return "invalid command";
    case 0xE1: return "lost synchronization";
    case 0xE2: return "parser error";
    case 0xE3: return "data overrun";
    case 0xE4: return "buffer overflow";
    case 0xE5: return "invalid checksum";
    case 0xE6: return "parser bug";
    case 0xE7: return "invalid command arguments";
    default: return "unknown error";
  }
}

}  // namespace lauv::onboard_serial

namespace lauv::onboard_serial {

void LuclLink::send(std::uint8_t command, const std::vector<std::uint8_t>& payload) {
  port_.write_all(lucl_encode(command, payload));
}

void LuclLink::take_errors(std::vector<LuclFrame>& frames) {
  std::erase_if(frames, [&](const LuclFrame& f) {
    if (!f.is_error()) return false;
    ++error_frames_;
    last_error_code_ = f.command;
    return true;
  });
}

std::vector<LuclFrame> LuclLink::receive_now() {
  parser_.feed(port_.read_available());
  std::vector<LuclFrame> frames;
  while (auto f = parser_.next()) frames.push_back(std::move(*f));
  take_errors(frames);
  return frames;
}

std::optional<LuclFrame> LuclLink::await(std::uint8_t command, double timeout_s) {
  const double deadline_s = monotonic_now_s() + timeout_s;
  for (;;) {
    parser_.feed(port_.read_some(std::min(0.02, std::max(0.0, deadline_s - monotonic_now_s()))));
    std::vector<LuclFrame> frames;
    while (auto f = parser_.next()) frames.push_back(std::move(*f));
    take_errors(frames);
    for (auto& f : frames)
      if (f.command == command) return std::move(f);
    if (monotonic_now_s() >= deadline_s) return std::nullopt;
  }
}

}  // namespace lauv::onboard_serial
