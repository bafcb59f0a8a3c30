#include "control_protocol.h"

#include <algorithm>
#include <exception>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace lauv::bridge {
namespace {

// Thrown from the parser callback: nesting too deep to echo back safely.
struct NestingTooDeep {};
// Thrown from the parser callback: nlohmann keeps the last of two equal keys, so
// {"cmd":"status","cmd":"pause"} would pause; such a request is refused.
struct DuplicateKey {
  std::string key;
};

struct ParsedRequest {
  nlohmann::json id;  // null when absent
  std::string command;
  nlohmann::json arguments = nlohmann::json::object();
};

// Handler and exception texts may carry any bytes; a reply must stay valid UTF-8.
std::string dump_line(const nlohmann::ordered_json& reply) {
  return reply.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

// "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error while parsing
// value - invalid literal; last read: '{x'; expected end of input" -> "syntax error while parsing
// value - invalid literal; expected end of input": the byte position is reported on its own, and
// the lexer's "last read" buffer is noise that may hold half a UTF-8 sequence.
std::string parse_error_reason(const nlohmann::json::parse_error& e) {
  std::string reason = e.what();
  const auto column = reason.find("column ");
  const auto colon = reason.find(": ", column == std::string::npos ? 0 : column);
  if (colon != std::string::npos) reason.erase(0, colon + 2);
  constexpr std::string_view kLastRead = "; last read: '";
  if (const auto last_read = reason.find(kLastRead); last_read != std::string::npos) {
    const auto expected = reason.find("'; expected ", last_read + kLastRead.size());
    reason.erase(last_read, expected == std::string::npos ? std::string::npos : expected + 1 - last_read);
  }
  return reason;
}

nlohmann::json parse_json_line(std::string_view line) {
  std::vector<std::vector<std::string>> keys_of_open_objects;  // a handful of keys each: a vector beats a set
  const nlohmann::json::parser_callback_t check = [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    if (depth > kMaxRequestNestingDepth) throw NestingTooDeep{};
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) {
      keys_of_open_objects.emplace_back();
    } else if (event == Event::object_end) {
      if (!keys_of_open_objects.empty()) keys_of_open_objects.pop_back();
    } else if (event == Event::key && !keys_of_open_objects.empty()) {
      auto& keys = keys_of_open_objects.back();
      std::string key = parsed.get<std::string>();
      if (std::find(keys.begin(), keys.end(), key) != keys.end()) throw DuplicateKey{std::move(key)};
      keys.push_back(std::move(key));
    }
    return true;
  };
  return nlohmann::json::parse(line.begin(), line.end(), check);
}

// Throws ControlError with the message for the error reply; `id` is set as soon as known.
ParsedRequest parse_request(std::string_view line, nlohmann::json& id) {
  nlohmann::json request;
  try {
    request = parse_json_line(line);
  } catch (const nlohmann::json::parse_error& e) {
    throw ControlError(fmt::format("invalid JSON at byte {}: {}", e.byte, parse_error_reason(e)));
  } catch (const NestingTooDeep&) {
    throw ControlError(fmt::format("invalid request: JSON nested deeper than {} levels", kMaxRequestNestingDepth));
  } catch (const DuplicateKey& d) {
    throw ControlError(fmt::format("invalid request: key \"{}\" given twice in one object", d.key));
  } catch (const nlohmann::json::out_of_range&) {  // 406: a number beyond double, like 1e999
    throw ControlError("invalid JSON: a number is out of range (beyond a double's +-1.8e308)");
  }
  if (!request.is_object())
    throw ControlError(fmt::format("invalid request: expected a JSON object like {{\"cmd\": \"status\"}}, got {}",
                                   request.type_name()));
  if (const auto it = request.find("id"); it != request.end()) id = *it;
  for (const auto& [key, value] : request.items()) {
    if (key != "cmd" && key != "args" && key != "id")
      throw ControlError(fmt::format("invalid request: unknown key \"{}\" (a request has \"cmd\", \"args\" and \"id\")", key));
  }
  ParsedRequest parsed;
  parsed.id = id;
  const auto cmd = request.find("cmd");
  if (cmd == request.end()) throw ControlError("invalid request: missing \"cmd\" (try {\"cmd\": \"help\"})");
  if (!cmd->is_string())
    throw ControlError(fmt::format("invalid request: \"cmd\" must be a string, got {}", cmd->type_name()));
  parsed.command = cmd->get<std::string>();
  if (const auto args = request.find("args"); args != request.end()) {
    if (!args->is_object())
      throw ControlError(fmt::format("invalid request: \"args\" must be an object, got {}", args->type_name()));
    parsed.arguments = *args;
  }
  const auto& commands = control_commands();
  const auto info = std::find_if(commands.begin(), commands.end(), [&](const ControlCommandInfo& c) { return c.name == parsed.command; });
  if (info == commands.end())
    throw ControlError(fmt::format("unknown command \"{}\" (send {{\"cmd\": \"help\"}} for the list)", parsed.command));
  // An argument the command does not read is a typo the client should hear about.
  if (parsed.command != "help") {
    // In a world (run --world) the commands about one vehicle name it; pause, resume and set
    // act on the whole world.
    static const std::vector<std::string> about_one_vehicle{"status", "devices", "links", "faults", "add-fault", "clear-fault", "timing"};
    const bool takes_vehicle = std::find(about_one_vehicle.begin(), about_one_vehicle.end(), parsed.command) != about_one_vehicle.end();
    for (const auto& [key, value] : parsed.arguments.items()) {
      if (std::find(info->arguments.begin(), info->arguments.end(), key) != info->arguments.end()) continue;
      if (key == "vehicle" && takes_vehicle) continue;
      if (key == "vehicle")
        throw ControlError(fmt::format("invalid request: \"{}\" acts on the whole world, not on one vehicle", parsed.command));
      if (info->arguments.empty())
        throw ControlError(fmt::format("invalid request: \"{}\" takes no arguments, got \"{}\"", parsed.command, key));
      throw ControlError(fmt::format("invalid request: \"{}\" has no argument \"{}\" (it takes {})", parsed.command, key,
                                     fmt::join(info->arguments, ", ")));
    }
  }
  return parsed;
}

nlohmann::ordered_json help_result() {
  nlohmann::ordered_json commands = nlohmann::ordered_json::array();
  for (const auto& c : control_commands())
    commands.push_back({{"name", std::string(c.name)}, {"description", std::string(c.description)}});
  return {{"commands", std::move(commands)}};
}

}  // namespace

const std::vector<ControlCommandInfo>& control_commands() {
  static const std::vector<ControlCommandInfo> commands{
      {"help", "list the commands with a one-line description each"},
      {"status", "the run: virtual time, real-time factor, vehicle state, counters"},
      {"devices", "the device twins with their state and counters"},
      {"links", "the CAN and serial links with their counters"},
      {"faults", "the faults: scheduled, active and finished"},
      {"add-fault", "inject faults now or later: args {\"fault\": {...}} or {\"faults\": [...]}", {"fault", "faults"}},
      {"clear-fault", "end a fault: args {\"id\": ID} or {\"all\": true}", {"id", "all"}},
      {"pause", "stop virtual time (the physics and the twins' schedules hold)"},
      {"resume", "let virtual time run again after pause"},
      {"set", "change a run-time setting: args {\"key\": KEY, \"value\": VALUE}", {"key", "value"}},
      {"timing", "step timing: lateness, compute time and command latency statistics"},
  };
  return commands;
}

bool is_control_command(std::string_view name) {
  const auto& commands = control_commands();
  return std::any_of(commands.begin(), commands.end(), [&](const ControlCommandInfo& c) { return c.name == name; });
}

std::string ok_reply_line(const nlohmann::json& id, const nlohmann::ordered_json& result) {
  nlohmann::ordered_json reply;
  reply["ok"] = true;
  reply["id"] = id;
  reply["result"] = result.is_null() ? nlohmann::ordered_json::object() : result;
  return dump_line(reply);
}

std::string error_reply_line(const nlohmann::json& id, std::string_view message) {
  nlohmann::ordered_json reply;
  reply["ok"] = false;
  reply["id"] = id;
  reply["error"] = std::string(message);
  return dump_line(reply);
}

ControlReply answer_request_line(std::string_view line, ControlHandler& handler, const std::string& origin) {
  nlohmann::json id;
  ParsedRequest request;
  try {
    request = parse_request(line, id);
  } catch (const ControlError& e) {
    return {error_reply_line(id, e.what()), RequestOutcome::kBadRequest};
  } catch (const std::exception& e) {  // allocation failure and the like
    return {error_reply_line(id, fmt::format("internal error: {}", e.what())), RequestOutcome::kInternalError};
  }
  try {
    if (request.command == "help") {
      if (!request.arguments.empty())
        return {error_reply_line(id, "\"help\" takes no arguments"), RequestOutcome::kBadRequest};
      return {ok_reply_line(id, help_result()), RequestOutcome::kAnswered};
    }
    return {ok_reply_line(id, handler.handle(request.command, request.arguments, origin)), RequestOutcome::kAnswered};
  } catch (const ControlError& e) {
    return {error_reply_line(id, e.what()), RequestOutcome::kBadRequest};
  } catch (const std::exception& e) {
    return {error_reply_line(id, fmt::format("internal error: {}", e.what())), RequestOutcome::kInternalError};
  } catch (...) {
    return {error_reply_line(id, "internal error: unknown exception"), RequestOutcome::kInternalError};
  }
}

ControlReply overlong_line_reply() {
  return {error_reply_line(nullptr, fmt::format("request line longer than {} bytes; it was discarded", kMaxRequestLineBytes)),
          RequestOutcome::kBadRequest};
}

}  // namespace lauv::bridge
