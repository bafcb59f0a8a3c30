// What the daemon does with one request that arrived on the control socket. The server
// (control_server.h) owns the transport, the JSON-lines framing and the generic
// validation; the handler gives each command its meaning. It runs on the daemon's thread,
// so it must be quick and never block.
#pragma once

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace lauv::bridge {
// What the daemon does with one validated request; throws ControlError for a bad request
// (the server turns it into an error reply), returns the reply's payload object.
struct ControlError : std::runtime_error { using std::runtime_error::runtime_error; };
class ControlHandler {
 public:
  virtual ~ControlHandler() = default;
  // `command` is one of control_commands() other than "help"; `arguments` is always an
  // object (empty when the request had no "args").
  virtual nlohmann::ordered_json handle(const std::string& command, const nlohmann::json& arguments) = 0;
};
}  // namespace lauv::bridge
