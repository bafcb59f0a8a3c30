// The control socket's protocol: JSON lines, one request and one reply per line.
//
//   request: {"cmd": "<name>", "args": {...}, "id": <any JSON value>}   ("args", "id" optional)
//   reply:   {"ok": true,  "id": <the request's id or null>, "result": {...}}
//            {"ok": false, "id": <the request's id or null>, "error": "<what was wrong>"}
//
// Lines end with '\n' (a '\r' before it is dropped); blank lines are ignored. A line may
// hold at most kMaxRequestLineBytes; a longer one gets an error reply at once and the rest
// of it is discarded, the connection stays. Replies come in the order of the requests.
// "help" is answered here; every other known command goes to the ControlHandler.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "control_handler.h"

namespace lauv::bridge {

inline constexpr std::size_t kMaxRequestLineBytes = 64 * 1024;
// Deeper JSON is refused before anything walks it recursively (the id is echoed back).
inline constexpr int kMaxRequestNestingDepth = 64;

struct ControlCommandInfo {
  std::string_view name;
  std::string_view description;  // one line, for "help"
  std::vector<std::string_view> arguments = {};  // the keys its "args" may have (others are refused)
};

// Every command the daemon answers, in the order "help" lists them.
const std::vector<ControlCommandInfo>& control_commands();
bool is_control_command(std::string_view name);

enum class RequestOutcome {
  kAnswered,       // ok reply
  kBadRequest,     // the request was malformed, unknown, or the handler refused it
  kInternalError,  // the handler failed with something other than ControlError
};

struct ControlReply {
  std::string line;  // the reply, without the '\n'
  RequestOutcome outcome = RequestOutcome::kAnswered;
};

// Validates one request line and answers it (help here, the rest through the handler).
// Never throws.
// `origin`: who sent it (ControlHandler::handle).
ControlReply answer_request_line(std::string_view line, ControlHandler& handler, const std::string& origin = "control socket");
// The reply to a line that passed kMaxRequestLineBytes (its id is unknown).
ControlReply overlong_line_reply();

// Reply lines, also used by tests to spell what they expect.
std::string ok_reply_line(const nlohmann::json& id, const nlohmann::ordered_json& result);
std::string error_reply_line(const nlohmann::json& id, std::string_view message);

}  // namespace lauv::bridge
