#include "commands/startup_signals.h"

#include <signal.h>
#include <unistd.h>

#include <cstring>

#include "runtime/exit_status.h"

namespace lauv::bridge {
namespace {

// Written by the handler: only async-signal-safe calls (write, _exit) and text made beforehand.
char g_startup_stop_prefix[96];

void write_to_stderr(const char* text) {
  std::size_t left = std::strlen(text);
  while (left > 0) {
    const ssize_t n = ::write(STDERR_FILENO, text, left);
    if (n <= 0) return;
    text += n;
    left -= static_cast<std::size_t>(n);
  }
}

void stop_during_startup(int signal_number) {
  write_to_stderr(g_startup_stop_prefix);
  write_to_stderr(signal_number == SIGINT ? "SIGINT" : signal_number == SIGTERM ? "SIGTERM" : "SIGHUP");
  write_to_stderr(" before the run started (while loading its config and inputs): stopped, nothing written\n");
  ::_exit(kExitOk);
}

}  // namespace

void stop_cleanly_on_signals_while_starting(const char* command) {
  std::strncpy(g_startup_stop_prefix, "lauv-hil ", sizeof g_startup_stop_prefix - 1);
  std::strncat(g_startup_stop_prefix, command, sizeof g_startup_stop_prefix - std::strlen(g_startup_stop_prefix) - 3);
  std::strncat(g_startup_stop_prefix, ": ", sizeof g_startup_stop_prefix - std::strlen(g_startup_stop_prefix) - 1);
  struct sigaction action {};
  action.sa_handler = stop_during_startup;
  sigemptyset(&action.sa_mask);
  for (const int s : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(s, &action, nullptr);
}

}  // namespace lauv::bridge
