// Runs a command line as a user would, capturing stdout and the exit status.
#pragma once

#include <string>

namespace lauv::test {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

CommandResult run_command(const std::string& command_line);

}  // namespace lauv::test
