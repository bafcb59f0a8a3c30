#include "commands/daemon_options.h"

#include "commands/cli_checks.h"
#include "control/loopback_address.h"

namespace lauv::bridge {

void add_daemon_options(CLI::App& cmd, DaemonArgs& args, const std::string& duration_note, const std::string& scenario_note) {
  cmd.add_option("--log-dir", args.log_dir, "run folder for the logs (default runs/run-<UTC time>)");
  cmd.add_option("--pcap", args.pcap,
                 "also write every CAN frame of can.log to FILE as pcapng (Wireshark/tshark: LINKTYPE_CAN_SOCKETCAN, "
                 "direction, wall-clock stamps, the virtual time in each packet's comment)")
      ->check(file_to_write());
  cmd.add_option("--duration", args.duration_s,
                 "stop after this much virtual time [s] (default: until SIGINT/SIGTERM/SIGHUP" + duration_note + ")")
      ->check(finite_above(0.0, 1e9, "s"));
  cmd.add_flag("--quiet", args.quiet, "no live status line (for services)");
  cmd.add_option("--scenario", args.scenarios, "fault scenario YAML (repeatable; " + scenario_note + ")")->check(CLI::ExistingFile);
  cmd.add_option("--control", args.control_socket,
                 "control socket path (default <run folder>/control.sock, owner-only; 'none': no socket)");
  cmd.add_option("--control-tcp", args.control_tcp, "also listen for control on loopback TCP, HOST:PORT (port 0: any)")
      ->check(CLI::Validator([](std::string& text) { return parse_host_port(text).error; }, "HOST:PORT"));
}

void apply_daemon_options(const DaemonArgs& args, RunOptions& run) {
  run.duration_s = args.duration_s;
  run.quiet = args.quiet;
  run.log_dir = args.log_dir;
  run.pcap_path = args.pcap;
  run.scenario_files = args.scenarios;
  run.control_socket = args.control_socket;
  run.control_tcp = args.control_tcp;
}

}  // namespace lauv::bridge
