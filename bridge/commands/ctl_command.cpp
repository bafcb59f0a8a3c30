#include "ctl_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "control/control_client.h"
#include "control/loopback_address.h"
#include "control/ctl_request.h"
#include "control/yaml_to_json.h"
#include "logging/run_folder.h"

namespace lauv::bridge {
namespace {

// The exit statuses `lauv-hil ctl` promises to scripts.
enum CtlExit : int { kOk = 0, kErrorReply = 1, kUsage = 2, kCannotConnect = 3, kTimeout = 4 };

constexpr const char* kDefaultSocket = "runs/latest/control.sock";

struct CtlOptions {
  std::string socket_path;
  std::string run_dir;
  std::string tcp;
  std::optional<std::string> vehicle;  // a world's vehicle the command is about (given "" is an error)
  bool json = false;
  double timeout_s = 5.0;
  std::vector<std::string> words;  // COMMAND ARGS...
};

// "127.0.0.1:7000", "localhost:7000", "[::1]:7000".
ControlEndpoint tcp_endpoint(const std::string& text) {
  const HostPort parsed = parse_host_port(text, 1);
  if (!parsed.error.empty()) throw CtlUsageError("--tcp: " + parsed.error);
  return {{}, parsed.host, parsed.port};
}

ControlEndpoint endpoint_of(const CtlOptions& options) {
  const int given = int(!options.socket_path.empty()) + int(!options.run_dir.empty()) + int(!options.tcp.empty());
  if (given > 1) throw CtlUsageError("give only one of --socket, --run-dir and --tcp");
  if (!options.tcp.empty()) return tcp_endpoint(options.tcp);
  if (!options.run_dir.empty()) return {options.run_dir + "/control.sock", {}, 0};
  return {options.socket_path.empty() ? kDefaultSocket : options.socket_path, {}, 0};
}

// Parses everything after `ctl` itself. Returns an exit status when parsing ends the
// command (help printed, usage error), nothing to go on.
std::optional<int> parse_ctl_arguments(std::vector<std::string> arguments, CtlOptions& options) {
  CLI::App parser{"Talk to a running `lauv-hil run` through its control socket.\n"
                  "lauv-hil ctl [OPTIONS] COMMAND [ARGS...]",
                  "lauv-hil ctl"};
  parser.prefix_command();  // COMMAND and what follows are ours, options of add-fault included
  parser.add_option("--socket", options.socket_path, fmt::format("the daemon's control socket (default {})", kDefaultSocket));
  parser.add_option("--run-dir", options.run_dir, "the run folder: its control.sock");
  parser.add_option("--tcp", options.tcp, "HOST:PORT of the daemon's loopback control port instead");
  parser.add_option("--vehicle", options.vehicle, "the vehicle of a world (run --world) the command is about");
  parser.add_flag("--json", options.json, "print the reply line as it came (scripts)");
  parser.add_option("--timeout", options.timeout_s, "seconds to wait for the reply")->capture_default_str();
  parser.footer(ctl_commands_usage());
  std::reverse(arguments.begin(), arguments.end());  // CLI11 takes them last first
  try {
    parser.parse(arguments);
  } catch (const CLI::CallForHelp&) {
    fmt::print("{}", parser.help());
    return kOk;
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "lauv-hil ctl: {}\nsee lauv-hil ctl --help\n", e.what());
    return kUsage;
  }
  options.words = parser.remaining();
  if (!(options.timeout_s > 0.0) || !std::isfinite(options.timeout_s) || options.timeout_s > 86400.0) {
    fmt::print(stderr, "lauv-hil ctl: --timeout must be between 0 and 86400 s, got {}\n", options.timeout_s);
    return kUsage;
  }
  return std::nullopt;
}

void print_help_result(const nlohmann::ordered_json& result) {
  std::size_t width = 0;
  for (const auto& c : result["commands"]) width = std::max(width, c.value("name", std::string()).size());
  for (const auto& c : result["commands"])
    fmt::print("  {:<{}}  {}\n", c.value("name", std::string()), width, c.value("description", std::string()));
}

bool is_help_result(const std::vector<std::string>& words, const nlohmann::ordered_json& result) {
  if (words.front() != "help" || !result.is_object() || !result.contains("commands") || !result["commands"].is_array())
    return false;
  const auto& commands = result["commands"];
  return std::all_of(commands.begin(), commands.end(), [](const nlohmann::ordered_json& c) {
    return c.is_object() && c.contains("name") && c["name"].is_string() && c.contains("description") &&
           c["description"].is_string();
  });
}

int report_reply(const CtlOptions& options, const std::string& reply_line) {
  // ordered: the result prints in the daemon's key order
  const nlohmann::ordered_json reply = nlohmann::ordered_json::parse(reply_line, nullptr, /*allow_exceptions=*/false);
  const bool well_formed = reply.is_object() && reply.contains("ok") && reply["ok"].is_boolean();
  if (options.json) fmt::print("{}\n", reply_line);
  if (!well_formed) {
    fmt::print(stderr, "error: the daemon's reply is not a control reply: {}\n", reply_line);
    return kErrorReply;
  }
  if (!reply["ok"].get<bool>()) {
    if (!options.json) {
      const auto error = reply.find("error");
      fmt::print(stderr, "error: {}\n", error != reply.end() && error->is_string() ? error->get<std::string>()
                                                                                    : reply_line);
    }
    return kErrorReply;
  }
  if (!options.json) {
    const nlohmann::ordered_json result = reply.value("result", nlohmann::ordered_json::object());
    if (is_help_result(options.words, result)) {
      print_help_result(result);
    } else {
      fmt::print("{}\n", result.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace));
    }
  }
  return kOk;
}

int run_ctl(std::vector<std::string> arguments) {
  CtlOptions options;
  if (const auto done = parse_ctl_arguments(std::move(arguments), options)) return *done;
  ControlEndpoint endpoint;
  std::string request;
  try {
    endpoint = endpoint_of(options);
    request = ctl_request_line(options.words);
    if (options.vehicle) request = with_vehicle(request, *options.vehicle);
  } catch (const CtlUsageError& e) {
    fmt::print(stderr, "lauv-hil ctl: {}\n", e.what());
    return kUsage;
  } catch (const YamlConversionError& e) {
    fmt::print(stderr, "lauv-hil ctl: {}\n", e.what());
    return kUsage;
  }
  const auto timeout = std::chrono::milliseconds(static_cast<long long>(std::ceil(options.timeout_s * 1000.0)));
  const ExchangeResult exchange = exchange_request(endpoint, request, timeout);
  switch (exchange.status) {
    case ExchangeStatus::kReplied: return report_reply(options, exchange.reply_line);
    case ExchangeStatus::kCannotConnect:
      // The socket's run folder tells a crashed run (its run.lock left) from an ended one.
      if (const std::string folder = std::filesystem::path(endpoint.unix_path).parent_path().string();
          endpoint.tcp_host.empty() && !folder.empty())
        if (const auto state = run_folder_state(folder);
            state && state->kind != RunFolderState::Kind::kRunning) {
          fmt::print(stderr, "lauv-hil ctl: cannot connect to {}: {}; its run folder holds {}\n", endpoint.describe(),
                     exchange.error, state->text);
          return kCannotConnect;
        }
      fmt::print(stderr,
                 "lauv-hil ctl: cannot connect to {}: {}\n"
                 "Is `lauv-hil run` running? It creates control.sock in its run folder (runs/latest/ is the newest); "
                 "point at it with --socket PATH, --run-dir DIR or --tcp HOST:PORT.\n",
                 endpoint.describe(), exchange.error);
      return kCannotConnect;
    case ExchangeStatus::kTimedOut:
      fmt::print(stderr, "lauv-hil ctl: {}\n", exchange.error);
      return kTimeout;
    case ExchangeStatus::kConnectionLost:
      fmt::print(stderr, "lauv-hil ctl: {}: {}\n", endpoint.describe(), exchange.error);
      return kErrorReply;
  }
  return kErrorReply;
}

}  // namespace

void add_ctl_command(CLI::App& app, int& exit_code) {
  CLI::App* cmd = app.add_subcommand("ctl", "Talk to a running `lauv-hil run`: status, faults, pause (ctl --help)");
  // Our own parser reads the rest, so that every usage error exits 2 and add-fault's
  // --json is not taken for ctl's.
  cmd->set_help_flag();
  cmd->prefix_command();
  cmd->callback([cmd, &exit_code] { exit_code = run_ctl(cmd->remaining()); });
}

}  // namespace lauv::bridge
