// lauv-hil: the LAUV's hardware in the loop. One binary, one subcommand per job.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "commands/config_command.h"
#include "commands/ctl_command.h"
#include "commands/jitter_command.h"
#include "commands/run_command.h"
#include "commands/sim_command.h"
#include "commands/trim_command.h"
#include "config/config_error.h"

int main(int argc, char** argv) {
  CLI::App app{"lauv-hil: hardware-in-the-loop bridge for the LAUV AUV"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lauv-hil 0.1.0");
  int exit_code = 0;
  lauv::bridge::add_trim_command(app, exit_code);
  lauv::bridge::add_sim_command(app, exit_code);
  lauv::bridge::add_config_command(app, exit_code);
  lauv::bridge::add_run_command(app, exit_code);
  lauv::bridge::add_ctl_command(app, exit_code);
  lauv::bridge::add_jitter_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const lauv::bridge::ConfigError& e) {
    fmt::print(stderr, "config error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
  return exit_code;
}
