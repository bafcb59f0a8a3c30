// lauv-candump-decode: decodes `candump -l` logs with a DBC, one line (or JSON object) per
// frame, with the E2E verdict (CRC, counter) of every protected message.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "candump.h"
#include "config/data_paths.h"
#include "dbc.h"
#include "frame_reporter.h"
#include "lauv_version.h"

namespace {

constexpr std::size_t kFlushBytes = 1 << 16;

void flush(fmt::memory_buffer& out) {
  std::fwrite(out.data(), 1, out.size(), stdout);
  out.clear();
}

struct Input {
  std::FILE* file;
  std::string name;  // for warnings
};

// Reads one line (without its '\n') into `line`; false at the end of the input. Throws at a
// line longer than can::kMaxCandumpLineBytes: the input is no candump log.
bool read_line(std::FILE* file, const Input& input, std::uint64_t line_number, std::string& line) {
  line.clear();
  int c;
  while ((c = ::getc_unlocked(file)) != EOF) {
    if (c == '\n') return true;
    if (line.size() == lauv::can::kMaxCandumpLineBytes)
      throw std::runtime_error(fmt::format("{}:{}: line longer than {} bytes: not a candump -l log", input.name, line_number,
                                           lauv::can::kMaxCandumpLineBytes));
    line += static_cast<char>(c);
  }
  return !line.empty();
}

// Returns the number of malformed lines; throws std::runtime_error on a read error.
std::uint64_t decode_stream(const Input& input, lauv::tools::FrameReporter& reporter, fmt::memory_buffer& out) {
  std::uint64_t line_number = 0;
  std::uint64_t malformed = 0;
  lauv::can::CandumpLine line;
  std::string error;
  std::string text;
  while (read_line(input.file, input, line_number + 1, text)) {
    ++line_number;
    switch (lauv::can::parse_candump_line(text, line, error)) {
      case lauv::can::CandumpLineKind::kFrame:
        reporter.report(line, out);
        if (out.size() >= kFlushBytes) flush(out);
        break;
      case lauv::can::CandumpLineKind::kBlank:
        break;
      case lauv::can::CandumpLineKind::kErrorFrame:
        flush(out);
        std::fflush(stdout);
        fmt::print(stderr, "{}:{}: note: an error frame (classes 0x{:X}), no message to decode\n", input.name, line_number,
                   line.frame.id);
        break;
      case lauv::can::CandumpLineKind::kMalformed:
        ++malformed;
        flush(out);  // keep stdout and stderr in order on a terminal
        std::fflush(stdout);
        fmt::print(stderr, "{}:{}: warning: malformed line: {}\n", input.name, line_number, error);
        break;
    }
  }
  if (std::ferror(input.file)) throw std::runtime_error(fmt::format("cannot read {}: {}", input.name, std::strerror(errno)));
  return malformed;
}

int decode_logs(const std::string& dbc_path, bool json, std::vector<std::string> logs);

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lauv-candump-decode: decodes candump -l logs with a DBC (signals, units, E2E verdicts)"};
  std::string dbc_path;
  bool json = false;
  std::vector<std::string> logs;
  app.set_version_flag("--version", lauv::version_line("lauv-candump-decode"));
  app.add_option("--dbc", dbc_path,
                 "the bus definition (default: the shipped can-defs/lauv.dbc, found as lauv-hil finds it: ./, "
                 "$LAUV_HIL_DATA, the install)");
  app.add_flag("--json", json, "one JSON object per frame instead of text");
  app.add_option("logs", logs, "candump -l log files; none or '-': standard input");
  app.footer(
      "Input lines: (1702450000.123456) vcan0 123#DEADBEEF  (123#R: remote, 8 hex digits: extended ID), optionally\n"
      "followed by candump -x's T (sent by the logging host) or R (received), kept after the interface.\n"
      "Exit status: 0 ok, 1 some lines were malformed, 2 bad arguments, DBC or unreadable log.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  // Out of memory, a read error or a full stdout is an error, never a short "ok" run.
  try {
    return decode_logs(dbc_path, json, logs);
  } catch (const std::bad_alloc&) {
    std::fflush(stdout);
    fmt::print(stderr, "error: out of memory\n");
    return 2;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  }
}

namespace {

int decode_logs(const std::string& dbc_path, bool json, std::vector<std::string> logs) {
  lauv::can::Database dbc;
  try {
    dbc = lauv::can::Database::load_file(dbc_path.empty() ? lauv::bridge::require_data_file("can-defs/lauv.dbc") : dbc_path);
  } catch (const lauv::bridge::DataFileError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const lauv::can::DbcError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  }
  for (const auto& warning : dbc.warnings()) fmt::print(stderr, "warning: {}\n", warning);
  if (logs.empty()) logs.push_back("-");

  lauv::tools::FrameReporter reporter(dbc, json ? lauv::tools::FrameReporter::Format::kJson : lauv::tools::FrameReporter::Format::kText);
  fmt::memory_buffer out;
  std::uint64_t malformed = 0;
  for (const std::string& log : logs) {
    Input input{stdin, "<stdin>"};
    if (log != "-") {
      input = {std::fopen(log.c_str(), "r"), log};
      if (input.file == nullptr) {
        flush(out);
        fmt::print(stderr, "error: cannot open {}: {}\n", log, std::strerror(errno));
        return 2;
      }
    }
    malformed += decode_stream(input, reporter, out);
    if (input.file != stdin) std::fclose(input.file);
  }
  flush(out);
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) throw std::runtime_error(fmt::format("cannot write the output: {}", std::strerror(errno)));

  const auto& c = reporter.counts();
  fmt::print(stderr, "lauv-candump-decode: frames={} decoded={} remote={} unknown={} malformed={} e2e_errors={}\n", c.frames,
             c.decoded, c.remote, c.unknown, malformed, c.e2e_errors);
  return malformed > 0 ? 1 : 0;
}

}  // namespace
