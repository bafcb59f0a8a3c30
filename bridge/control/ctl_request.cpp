#include "ctl_request.h"

#include <algorithm>
#include <array>
#include <string_view>

#include <fmt/format.h>

#include "log_text.h"
#include "yaml_to_json.h"

namespace lauv::bridge {
namespace {

constexpr std::array<std::string_view, 8> kCommandsWithoutArguments{"status", "devices", "links",  "faults",
                                                                     "timing", "pause",   "resume", "help"};

std::string request_line(const std::string& command, const nlohmann::json& arguments) {
  nlohmann::ordered_json request;
  request["cmd"] = command;
  if (!arguments.empty()) request["args"] = arguments;
  try {
    return request.dump();
  } catch (const nlohmann::json::type_error&) {  // a word that is not UTF-8 (JSON strings are)
    throw CtlUsageError(fmt::format("{}: an argument is not UTF-8 text: {}", command, log_text(arguments.dump(
        -1, ' ', false, nlohmann::json::error_handler_t::replace))));
  }
}

void expect_arguments(const std::vector<std::string>& words, std::size_t count, const char* usage) {
  if (words.size() != count + 1) throw CtlUsageError(fmt::format("usage: lauv-hil ctl {}", usage));
}

// "--file PATH" or "--file=PATH": the value, or nothing when `word` is another option.
std::optional<std::string> option_value(const std::vector<std::string>& words, std::size_t& i, std::string_view name) {
  const std::string& word = words[i];
  if (word == name) {
    if (i + 1 >= words.size()) throw CtlUsageError(fmt::format("{} needs a value", name));
    return words[++i];
  }
  if (word.size() > name.size() && word.compare(0, name.size(), name) == 0 && word[name.size()] == '=')
    return word.substr(name.size() + 1);
  return std::nullopt;
}

nlohmann::json add_fault_request_arguments(const std::vector<std::string>& words) {
  constexpr const char* usage = "add-fault --file FRAGMENT.yaml | --json '{...}'";
  if (words.size() < 2) throw CtlUsageError(fmt::format("usage: lauv-hil ctl {}", usage));
  std::optional<std::string> file, json_text;
  for (std::size_t i = 1; i < words.size(); ++i) {
    if (auto v = option_value(words, i, "--file")) {
      file = std::move(v);
    } else if (auto j = option_value(words, i, "--json")) {
      json_text = std::move(j);
    } else {
      throw CtlUsageError(fmt::format("add-fault: unexpected \"{}\" (usage: lauv-hil ctl {})", words[i], usage));
    }
  }
  if (file && json_text) throw CtlUsageError("add-fault takes --file or --json, not both");
  if (file) return add_fault_arguments(yaml_file_to_json(*file), *file);
  nlohmann::json fragment;
  try {
    fragment = nlohmann::json::parse(*json_text);
  } catch (const nlohmann::json::parse_error& e) {
    throw CtlUsageError(fmt::format("add-fault --json: not valid JSON (at byte {})", e.byte));
  }
  return add_fault_arguments(fragment, "--json");
}

nlohmann::json clear_fault_arguments(const std::vector<std::string>& words) {
  expect_arguments(words, 1, "clear-fault ID | --all");
  const std::string& id = words[1];
  if (id == "--all") return {{"all", true}};
  if (id.empty() || id.front() == '-') throw CtlUsageError("usage: lauv-hil ctl clear-fault ID | --all");
  // Fault ids are numbers when they look like one, names otherwise.
  if (std::all_of(id.begin(), id.end(), [](char c) { return c >= '0' && c <= '9'; }) && id.size() < 19)
    return {{"id", std::stoll(id)}};
  return {{"id", id}};
}

nlohmann::json set_arguments(const std::vector<std::string>& words) {
  expect_arguments(words, 2, "set KEY VALUE");
  if (words[1].empty()) throw CtlUsageError("set: the KEY is empty");
  nlohmann::json value = nlohmann::json::parse(words[2], nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) value = words[2];  // depth=3.5 is a number, mode=fast a string
  return {{"key", words[1]}, {"value", std::move(value)}};
}

}  // namespace

nlohmann::json add_fault_arguments(const nlohmann::json& fragment, const std::string& source) {
  const auto check_faults = [&](const nlohmann::json& faults) {
    if (!faults.is_array()) throw CtlUsageError(fmt::format("{}: \"faults\" must be a list of faults", source));
    if (faults.empty()) throw CtlUsageError(fmt::format("{}: the list of faults is empty", source));
    for (std::size_t i = 0; i < faults.size(); ++i) {
      if (!faults[i].is_object())
        throw CtlUsageError(fmt::format("{}: fault {} of the list is not a map of fields", source, i + 1));
    }
    return nlohmann::json{{"faults", faults}};
  };
  if (fragment.is_array()) return check_faults(fragment);
  if (!fragment.is_object() || fragment.empty())
    throw CtlUsageError(fmt::format("{}: expected one fault (a map), a list of faults, or faults: [...]", source));
  if (const auto faults = fragment.find("faults"); faults != fragment.end()) {
    if (fragment.size() != 1)
      throw CtlUsageError(fmt::format("{}: next to \"faults\" nothing else may be given (found {} keys)", source,
                                      fragment.size()));
    return check_faults(*faults);
  }
  return {{"fault", fragment}};
}

std::string ctl_request_line(const std::vector<std::string>& words) {
  if (words.empty()) throw CtlUsageError("no command given (try: lauv-hil ctl help)");
  const std::string& command = words.front();
  if (std::find(kCommandsWithoutArguments.begin(), kCommandsWithoutArguments.end(), command) !=
      kCommandsWithoutArguments.end()) {
    if (words.size() > 1)
      throw CtlUsageError(fmt::format("{} takes no arguments (options such as --json go before the command)", command));
    return request_line(command, nlohmann::json::object());
  }
  if (command == "add-fault") return request_line(command, add_fault_request_arguments(words));
  if (command == "clear-fault") return request_line(command, clear_fault_arguments(words));
  if (command == "set") return request_line(command, set_arguments(words));
  if (command == "raw") {
    expect_arguments(words, 1, "raw '<json line>'");
    if (words[1].find('\n') != std::string::npos) throw CtlUsageError("raw sends one line: remove the newline");
    return words[1];
  }
  throw CtlUsageError(fmt::format("unknown command \"{}\" (see lauv-hil ctl --help)", command));
}

std::string with_vehicle(const std::string& request, const std::string& vehicle) {
  if (vehicle.empty()) throw CtlUsageError("--vehicle needs the name of one of the world's vehicles, got \"\"");
  if (log_text(vehicle) != vehicle)  // not UTF-8, or control characters: no vehicle is named so
    throw CtlUsageError(fmt::format("--vehicle \"{}\": a vehicle's name is UTF-8 text without control characters",
                                    log_text(vehicle)));
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(request, nullptr, false);
  if (!j.is_object()) throw CtlUsageError("--vehicle needs a request object (not with raw)");
  if (!j.contains("args")) j["args"] = nlohmann::ordered_json::object();
  if (!j["args"].is_object()) throw CtlUsageError("--vehicle needs an object of arguments");
  j["args"]["vehicle"] = vehicle;
  return j.dump();
}

const char* ctl_commands_usage() {
  return "Commands:\n"
         "  status | devices | links | faults | timing   what the run is doing\n"
         "  pause | resume                              stop / restart virtual time\n"
         "  help                                        the daemon's command list\n"
         "  add-fault --file FRAGMENT.yaml              one fault (a map), a list, or faults: [...]\n"
         "  add-fault --json '{...}'                    the same in JSON\n"
         "  clear-fault ID | --all                      end one fault or all of them\n"
         "  set KEY VALUE                               VALUE as JSON if it parses, else a string\n"
         "  raw '<json line>'                           send one request line as it is\n"
         "Exit status: 0 ok, 1 error reply, 2 usage error, 3 cannot connect, 4 timeout.\n";
}

}  // namespace lauv::bridge
