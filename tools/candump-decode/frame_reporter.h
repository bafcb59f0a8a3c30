// Turns parsed log lines into decoded output (text or JSON lines), with an E2E receiver per
// (interface, message) and the counts for the final summary.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "candump.h"
#include "dbc.h"
#include "e2e.h"

namespace lauv::tools {

struct DecodeCounts {
  std::uint64_t frames = 0;
  std::uint64_t decoded = 0;     // data frames of known messages
  std::uint64_t remote = 0;      // remote frames of known messages
  std::uint64_t unknown = 0;     // IDs not in the DBC
  std::uint64_t e2e_errors = 0;  // verdicts other than ok
};

class FrameReporter {
 public:
  enum class Format { kText, kJson };

  FrameReporter(const can::Database& dbc, Format format);

  // Appends one line (with '\n') for the frame.
  void report(const can::CandumpLine& line, fmt::memory_buffer& out);
  const DecodeCounts& counts() const { return counts_; }

 private:
  struct SignalFormat {
    int decimals = 0;       // enough for the signal's resolution
    bool integer = false;   // factor 1, offset 0: print the raw value exactly
    bool hex = false;       // the E2E Crc
  };

  can::E2eReceiver& receiver(std::string_view iface, const can::MessageDef& message);
  void write_value(const can::SignalDef& signal, const SignalFormat& format, const std::uint8_t* data, fmt::memory_buffer& out) const;
  void write_text(const can::CandumpLine& line, const can::MessageDef* message, const char* e2e, fmt::memory_buffer& out) const;
  void write_json(const can::CandumpLine& line, const can::MessageDef* message, const char* e2e, fmt::memory_buffer& out) const;

  const can::Database& dbc_;
  Format format_;
  std::vector<std::vector<SignalFormat>> signal_formats_;  // [message index][signal index]
  std::vector<std::string> ifaces_;                       // interned: few, compared as views
  std::unordered_map<std::uint64_t, can::E2eReceiver> receivers_;
  DecodeCounts counts_;
};

}  // namespace lauv::tools
