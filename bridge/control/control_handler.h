// What the daemon does with one request that arrived on the control socket. The server
// (control_server.h) owns the transport, the JSON-lines framing and the generic
// validation; the handler gives each command its meaning. It runs on the daemon's thread,
// so it must be quick and never block.
#pragma once

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "logging/log_text.h"

namespace lauv::bridge {
// What the daemon does with one validated request; throws ControlError for a bad request
// (the server turns it into an error reply), returns the reply's payload object.
// The message is escaped (log_text): it quotes what the client sent, and a NUL or a byte
// that is not UTF-8 must neither cut what() short nor reach the reply raw.
struct ControlError : std::runtime_error {
  explicit ControlError(const std::string& message) : std::runtime_error(log_text(message)) {}
};
class ControlHandler {
 public:
  virtual ~ControlHandler() = default;
  // `command` is one of control_commands() other than "help"; `arguments` is always an
  // object (empty when the request had no "args"). `origin` says who asked ("control socket",
  // "control socket (tcp 127.0.0.1:PORT)", "web view (127.0.0.1:PORT)"): an action's event names it.
  virtual nlohmann::ordered_json handle(const std::string& command, const nlohmann::json& arguments,
                                        const std::string& origin) = 0;
};
}  // namespace lauv::bridge
