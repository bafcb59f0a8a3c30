#include "commands/daemon_options.h"

#include <sched.h>

#include <fmt/format.h>

#include "commands/cli_checks.h"
#include "config/data_paths.h"
#include "control/loopback_address.h"
#include "devices/device_registry.h"
#include "logging/log_file.h"

namespace lauv::bridge {

void add_daemon_options(CLI::App& cmd, DaemonArgs& args, const std::string& duration_note, const std::string& scenario_note) {
  auto* log_dir = cmd.add_option("--log-dir", args.log_dir,
                 "run folder for the logs (default runs/run-<UTC time>[-N]); one holding a run's logs is refused");
  cmd.add_flag("--overwrite", args.overwrite, "replace the logs of the ended or crashed run in --log-dir")->needs(log_dir);
  cmd.add_option("--pcap", args.pcap,
                 "also write every CAN frame of can.log to FILE as pcapng (Wireshark/tshark: LINKTYPE_CAN_SOCKETCAN, "
                 "direction, wall-clock stamps, the virtual time in each packet's comment)")
      ->check(file_to_write());
  cmd.add_option("--duration", args.duration_s,
                 "stop after this much virtual time [s] (default: until SIGINT/SIGTERM/SIGHUP" + duration_note + ")")
      ->check(finite_above(0.0, 1e9, "s"));
  cmd.add_flag("--quiet", args.quiet, "nothing on stderr but errors: no status line, no start lines (for services)");
  cmd.add_option("--scenario", args.scenarios,
                 "fault scenario YAML (repeatable): FILE, or NAME for config/scenarios/NAME.yaml (" + scenario_note + ")")
      ->transform(CLI::Validator(
          [](std::string& text) {
            try {
              text = resolve_scenario_argument(text);
              return std::string();
            } catch (const DataFileError& e) {
              return std::string(e.what());
            }
          },
          "FILE|NAME"));
  auto* max_mb = cmd.add_option("--log-max-mb", args.log_max_mb,
                                 "rotate can.log and serial-*.log (and .decoded.log) past this size [MiB], for long soaks: "
                                 "FILE becomes FILE.1 (FILE.1 FILE.2, ...), a new FILE starts (default: no bound)")
                       ->check(finite_above(0.0, 1e6, "MiB"));
  cmd.add_option("--log-keep", args.log_keep, "rotated files kept per log with --log-max-mb (the oldest goes)")
      ->check(CLI::Range(1, 1000))
      ->needs(max_mb)
      ->capture_default_str();
  cmd.add_option("--control", args.control_socket,
                 "control socket path (default <run folder>/control.sock, owner-only; 'none': no socket)");
  cmd.add_option("--control-tcp", args.control_tcp, "also listen for control on loopback TCP, HOST:PORT (port 0: any)")
      ->check(CLI::Validator([](std::string& text) { return parse_host_port(text).error; }, "HOST:PORT"));
  auto* web = cmd.add_option("--web", args.web,
                             "serve the live view in a browser on [HOST:]PORT (loopback; port 0: any): the URL with its "
                             "access token is printed at start and written to <run folder>/web-url")
                  ->transform(CLI::Validator(
                      [](std::string& text) {
                        // A bare port is on loopback.
                        if (!text.empty() && text.find_first_not_of("0123456789") == std::string::npos) text = "127.0.0.1:" + text;
                        return parse_host_port(text).error;
                      },
                      "[HOST:]PORT"));
  cmd.add_flag("--web-allow-remote", args.web_allow_remote,
               "let --web listen on an address other than loopback (whoever has the token can pause the vehicle and inject faults)")
      ->needs(web);
}

void apply_daemon_options(const DaemonArgs& args, RunOptions& run) {
  run.duration_s = args.duration_s;
  run.quiet = args.quiet;
  run.log_dir = args.log_dir;
  run.overwrite = args.overwrite;
  run.pcap_path = args.pcap;
  run.scenario_files = args.scenarios;
  run.control_socket = args.control_socket;
  run.control_tcp = args.control_tcp;
  run.web = args.web;
  run.web_allow_remote = args.web_allow_remote;
  // Before the runner opens its logs (log_file.h).
  set_traffic_log_rotation(LogRotation{static_cast<std::uint64_t>(args.log_max_mb * 1024.0 * 1024.0), args.log_keep});
}

CLI::Option* add_pacing_options(CLI::App& cmd, PacingArgs& args) {
  CLI::Option* speedup =
      cmd.add_option("--speedup", args.speedup,
                     "real time at F x the vehicle's pace, 0.1..100 (virtual time, twins' periods and byte pacing scale; "
                     "the on-board software must run at the same factor)")
          ->check(finite_in(0.1, 100.0, ""));
  // The OS side of real time (bridge/time/realtime_setup.h).
  auto* rt_flag = cmd.add_flag("--rt", args.rt,
                               "real-time scheduling for bench HIL: SCHED_FIFO (--rt-priority) and mlockall; "
                               "a clear warning and the run goes on where the OS refuses");
  cmd.add_option("--rt-priority", args.rt_priority, "SCHED_FIFO priority with --rt (1..99)")
      ->check(CLI::Range(1, 99))
      ->needs(rt_flag)
      ->capture_default_str();
  cmd.add_option("--cpu", args.cpu, "pin the bridge to this CPU (sched_setaffinity; e.g. one kept free with isolcpus=)")
      ->check(CLI::Range(0, CPU_SETSIZE - 1));  // what a cpu_set_t holds
  return speedup;
}

void apply_pacing_options(const PacingArgs& args, const WorldConfig& world, RunOptions& run) {
  // A real UART carries its baud rate in wall time: F times the device's bytes do not fit.
  if (args.speedup > 1.0)
    for (const auto& v : world.vehicles)
      for (const DeviceEntry* e : wired_devices(v.config))
        if (e->bus == DeviceBus::kSerial && e->serial_wiring(v.config).link == SerialLinkKind::kSerial)
          throw CLI::ValidationError("--speedup",
                                     fmt::format("{} needs every serial line to run {} x faster, but {} is a real UART "
                                                 "(serial.devices.{}.link: serial, {}) at its baud rate; use a pty or tcp link, or "
                                                 "--speedup <= 1",
                                                 args.speedup, args.speedup, e->id, e->key, e->serial_wiring(v.config).path));
  run.speedup = args.speedup;
  run.rt.fifo_and_lock = args.rt;
  run.rt.priority = args.rt_priority;
  run.rt.cpu = args.cpu;
}

}  // namespace lauv::bridge
