// The live status line as a person at a terminal sees it: `lauv-hil run` in a pseudo-terminal
// 40 columns wide keeps its status on one row (each rewrite cut to the width, the last line
// whole); with TERM=dumb every status is a plain line without escapes; --quiet prints nothing.
#include <gtest/gtest.h>

#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <vector>

#include "runtime/terminal_line.h"
#include "test_files.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

struct TerminalRun {
  int exit_code = -1;
  std::string output;  // everything the terminal got, escapes included
};

// `lauv-hil run` (serial twins, real time, 1.5 s) with its stdout and stderr on a pty of `columns`.
TerminalRun run_on_terminal(unsigned short columns, const char* term, const std::vector<std::string>& extra) {
  const std::string dir = fresh_test_dir(std::string("lauv-status-") + term + std::to_string(columns));
  std::vector<std::string> args = {binary_path("lauv-hil"), "run", "--config", source_path("config/lauv-serial.yaml"),
                                   "--realtime", "--duration", "1.5", "--control", "none", "--log-dir", dir + "/run"};
  args.insert(args.end(), extra.begin(), extra.end());
  winsize size{};
  size.ws_col = columns;
  size.ws_row = 24;
  int master = -1;
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, &size);
  if (pid == 0) {
    ::setenv("TERM", term, 1);
    ::unsetenv("COLUMNS");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  TerminalRun r;
  if (pid < 0) return r;
  char buffer[4096];
  for (;;) {  // until the child closes the terminal (EIO on Linux)
    const ssize_t n = ::read(master, buffer, sizeof buffer);
    if (n > 0) {
      r.output.append(buffer, static_cast<std::size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;
    }
  }
  ::close(master);
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(TerminalLine, FitToWidthCutsAtACharacterWithAnEllipsis) {
  using bridge::fit_to_width;
  EXPECT_EQ(fit_to_width("short", 40), "short");
  EXPECT_EQ(fit_to_width("abcdefghij", 11), "abcdefghij");        // 10 of the 10 columns left
  EXPECT_EQ(fit_to_width("abcdefghijk", 11), "abcdefghi\u2026");  // 10 columns: 9 and the ellipsis
  EXPECT_EQ(fit_to_width("h\u00e9ading 45\u00b0", 8), "h\u00e9adin\u2026");  // UTF-8 characters, not bytes
}

TEST(TerminalLine, ANarrowTerminalKeepsTheStatusOnOneRowAndTheLastLineWhole) {
  const TerminalRun r = run_on_terminal(40, "xterm", {});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Each rewrite: "\r" + the line + "\033[K", never wider than 39 columns.
  std::size_t rewrites = 0;
  for (std::size_t at = r.output.find("\033[K"); at != std::string::npos; at = r.output.find("\033[K", at + 1)) {
    const std::size_t start = r.output.rfind('\r', at);
    ASSERT_NE(start, std::string::npos);
    const std::string line = r.output.substr(start + 1, at - start - 1);
    if (line.empty()) continue;  // a message printed over the status line clears it first
    std::size_t columns = 0;
    for (unsigned char c : line) columns += (c & 0xC0u) != 0x80u;
    EXPECT_LE(columns, 39u) << line;
    ++rewrites;
  }
  EXPECT_GE(rewrites, 1u) << r.output;  // 0.5 s a status over 1.5 s
  // The last status is a whole line of its own.
  const std::size_t last = r.output.rfind("t    1.50 s");
  ASSERT_NE(last, std::string::npos) << r.output;
  EXPECT_NE(r.output.find("overruns", last), std::string::npos);
}

TEST(TerminalLine, TermDumbGetsPlainLinesWithoutEscapes) {
  const TerminalRun r = run_on_terminal(40, "dumb", {});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find('\033'), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("overruns"), std::string::npos) << r.output;
}

TEST(TerminalLine, QuietPrintsNothing) {
  const TerminalRun r = run_on_terminal(80, "xterm", {"--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "") << r.output;
}

}  // namespace
}  // namespace lauv::test
