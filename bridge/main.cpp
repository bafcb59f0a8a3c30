// lauv-hil: the LAUV's hardware in the loop. One binary, one subcommand per job.
// Exit statuses (README "Commands"): 0 ok, 1 runtime error, 2 bad config or arguments,
// 3 no equilibrium (trim), 4 diverged (sim, run), 5 a link cannot be opened (run); `ctl`
// has its own (0 ok, 1 error reply, 2 usage, 3 cannot connect, 4 no reply in time).
#include <csignal>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "commands/bus_analysis_command.h"
#include "commands/campaign_command.h"
#include "commands/config_command.h"
#include "commands/ctl_command.h"
#include "commands/jitter_command.h"
#include "commands/replay_command.h"
#include "commands/run_command.h"
#include "commands/sim_command.h"
#include "commands/trim_command.h"
#include "config/config_error.h"
#include "config/data_paths.h"
#include "divergence.h"
#include "log_text.h"
#include "lauv_version.h"
#include "logging/run_folder.h"
#include "runtime/exit_status.h"

using lauv::bridge::kExitBadArguments;
using lauv::bridge::kExitDiverged;
using lauv::bridge::kExitOk;
using lauv::bridge::kExitRuntimeError;

int main(int argc, char** argv) {
  // A write to a pipe or FIFO whose reader quit (--pcap into tshark) is EPIPE, reported and
  // counted as every write error is, not a silent death by SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  CLI::App app{"lauv-hil: hardware-in-the-loop bridge for the LAUV AUV"};
  app.require_subcommand(1);
  app.set_version_flag("--version", lauv::version_line("lauv-hil"));
  app.footer("Exit status: 0 ok, 1 runtime error, 2 bad config or arguments, 3 no equilibrium, 4 diverged, "
             "5 a CAN interface or serial line cannot be opened (ctl: see lauv-hil ctl --help).");
  int exit_code = kExitOk;
  lauv::bridge::add_trim_command(app, exit_code);
  lauv::bridge::add_sim_command(app, exit_code);
  lauv::bridge::add_config_command(app, exit_code);
  lauv::bridge::add_run_command(app, exit_code);
  lauv::bridge::add_ctl_command(app, exit_code);
  lauv::bridge::add_jitter_command(app, exit_code);
  lauv::bridge::add_replay_command(app, exit_code);
  lauv::bridge::add_bus_analysis_command(app, exit_code);
  lauv::bridge::add_campaign_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // A first word that names no subcommand: say which exist (CLI11 would only ask for one).
    if (e.get_exit_code() != 0 && argc > 1 && argv[1][0] != '-' && app.get_subcommands().empty()) {
      std::vector<std::string> names;
      for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(sub->get_name());
      fmt::print(stderr, "lauv-hil: unknown command '{}'; the commands are: {} (lauv-hil COMMAND --help)\n",
                 lauv::bridge::log_text(argv[1]), fmt::join(names, ", "));
      return kExitBadArguments;
    }
    // CLI11's own codes (105, 106, 109, ...) are one class for scripts: bad arguments.
    // Help and --version are its "errors" with code 0.
    const int cli11_code = app.exit(e);
    return cli11_code == 0 ? kExitOk : kExitBadArguments;
  } catch (const lauv::bridge::ConfigError& e) {
    fmt::print(stderr, "config error: {}\n", e.what());
    return kExitBadArguments;
  } catch (const lauv::bridge::DataFileError& e) {
    fmt::print(stderr, "config error: {}\n", e.what());
    return kExitBadArguments;
  } catch (const lauv::bridge::RunFolderRefused& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitBadArguments;
  } catch (const lauv::sim::DivergedError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitDiverged;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitRuntimeError;
  }
  return exit_code;
}
