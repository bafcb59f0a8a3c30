// A ControlHandler for tests: records every call and answers with what the test says
// (by default it echoes the command and its arguments). Thread-safe: the server calls
// it on the io thread, the test reads it on its own.
#pragma once

#include <functional>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "control/control_handler.h"

namespace lauv::test {

struct HandledCall {
  std::string command;
  nlohmann::json arguments;
  std::string origin;
};

class FakeControlHandler : public bridge::ControlHandler {
 public:
  using Responder = std::function<nlohmann::ordered_json(const std::string&, const nlohmann::json&)>;

  nlohmann::ordered_json handle(const std::string& command, const nlohmann::json& arguments, const std::string& origin) override {
    Responder respond;
    {
      const std::lock_guard lock(mutex_);
      calls_.push_back({command, arguments, origin});
      respond = respond_;
    }
    if (respond) return respond(command, arguments);
    return {{"command", command}, {"arguments", arguments}};
  }

  void respond_with(Responder respond) {
    const std::lock_guard lock(mutex_);
    respond_ = std::move(respond);
  }
  std::vector<HandledCall> calls() const {
    const std::lock_guard lock(mutex_);
    return calls_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<HandledCall> calls_;
  Responder respond_;
};

}  // namespace lauv::test
