// A program a campaign job starts (the bridge, the program under test, a job of the local
// executor): fork and exec in its own process group, output to a file, polled without
// blocking, stopped with SIGTERM and after a grace time SIGKILL — the whole group, so the
// program's own children go with it.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace lauv::bridge {

struct ChildSpec {
  std::vector<std::string> argv;        // argv[0] is looked up on PATH
  std::string cwd;                      // empty: the caller's
  std::string output_file;              // stdout and stderr (appended); empty: inherited
  std::vector<std::string> environment; // NAME=VALUE added to the caller's
  std::optional<int> cpu;               // pinned to this CPU
};

class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess();  // stops it if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;

  // Starts it; the error says why not (exec failures are reported through a pipe, so a
  // missing program is an error here, not a child that exits 127).
  std::optional<std::string> start(const ChildSpec& spec);
  bool running();                          // polls
  std::optional<int> exit_status() const;  // once ended: its status, or -SIGNAL when killed
  pid_t pid() const { return pid_; }
  // SIGTERM to the group; SIGKILL after `grace` if it has not ended. Returns its status.
  std::optional<int> stop(std::chrono::milliseconds grace = std::chrono::seconds(5));
  void signal_group(int signal_number) const;
  // Blocks until it ends or `timeout` passes; true when it ended.
  bool wait_for(std::chrono::milliseconds timeout);

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
};

}  // namespace lauv::bridge
