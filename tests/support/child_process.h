// A background process for end-to-end tests: started with its output in a file, stopped
// with a signal like a user or a service manager would.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "test_files.h"  // read_file, as before

namespace lauv::test {

class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const std::string& output_file);
  ~ChildProcess();  // SIGKILL if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Sends the signal and waits up to timeout_s; returns the exit status (-1: killed/timeout).
  int stop(int signal_number, double timeout_s = 10.0);
  // Waits for a normal exit; returns the exit status or -1 on timeout (then kills).
  int wait(double timeout_s);
  bool running();
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
  bool exited_ = false;
};

}  // namespace lauv::test
