// `lauv-hil ctl COMMAND [ARGS...]` as a control-socket request line. Pure: no socket, so
// the mapping is tested word by word.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lauv::bridge {

struct CtlUsageError : std::runtime_error { using std::runtime_error::runtime_error; };

// words: COMMAND and its arguments. Throws CtlUsageError (exit 2) or YamlConversionError.
//   status devices links faults timing pause resume help     (no arguments)
//   add-fault --file FRAGMENT.yaml | --json '{...}'          -> {"fault": {...}} or {"faults": [...]}
//   clear-fault ID | --all                                   -> {"id": ID} or {"all": true}
//   set KEY VALUE                                            -> {"key": KEY, "value": VALUE as JSON, else a string}
//   raw '<json line>'                                        -> the line itself
std::string ctl_request_line(const std::vector<std::string>& words);

// The request aimed at one vehicle of a world (ctl --vehicle NAME): args.vehicle = NAME.
std::string with_vehicle(const std::string& request_line, const std::string& vehicle);

// One fault (a map), a list of faults, or {faults: [...]} -> the add-fault arguments.
nlohmann::json add_fault_arguments(const nlohmann::json& fragment, const std::string& source);

// For `lauv-hil ctl --help`.
const char* ctl_commands_usage();

}  // namespace lauv::bridge
