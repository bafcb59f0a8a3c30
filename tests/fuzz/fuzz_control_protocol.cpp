// libFuzzer: bytes on the control socket, as the server handles them: cut into lines by the
// LineFramer (64 KiB bound), each line answered by the protocol. Every reply must be one line
// of valid JSON (nlohmann's strict parser reads it back).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include <nlohmann/json.hpp>

#include "control/control_protocol.h"
#include "control/line_framer.h"

namespace {

// Echoes what reached it (the real handler's commands are the runner's; what matters here is
// the validation in front of it and the reply that goes back).
class EchoHandler : public lauv::bridge::ControlHandler {
 public:
  nlohmann::ordered_json handle(const std::string& command, const nlohmann::json& arguments, const std::string&) override {
    if (command == "clear-fault" && arguments.contains("id")) throw lauv::bridge::ControlError("no fault " + arguments["id"].dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    return {{"command", command}, {"arguments", arguments}};
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  EchoHandler handler;
  lauv::bridge::LineFramer framer(lauv::bridge::kMaxRequestLineBytes);
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  // Two pieces, as TCP may cut them.
  const std::size_t cut = size > 0 ? data[0] % (size + 1) : 0;
  for (const std::string_view piece : {bytes.substr(0, cut), bytes.substr(cut)}) {
    for (const auto& line : framer.feed(piece)) {
      const lauv::bridge::ControlReply reply =
          line.overlong ? lauv::bridge::overlong_line_reply() : lauv::bridge::answer_request_line(line.text, handler);
      if (reply.line.find('\n') != std::string::npos) std::abort();
      const nlohmann::json parsed = nlohmann::json::parse(reply.line);  // throws (and the fuzzer stops) if not JSON
      if (!parsed.is_object() || !parsed.contains("ok")) std::abort();
    }
  }
  return 0;
}
