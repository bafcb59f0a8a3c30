// The client side of the control socket: connect, send one request line, wait for its
// reply line, all within one deadline. Used by `lauv-hil ctl`.
#pragma once

#include <chrono>
#include <string>

namespace lauv::bridge {

struct ControlEndpoint {
  std::string unix_path;  // used when tcp_host is empty
  std::string tcp_host;
  int tcp_port = 0;
  std::string describe() const;  // "the control socket PATH" / "HOST:PORT"
};

enum class ExchangeStatus {
  kReplied,         // reply_line holds the reply
  kCannotConnect,   // nobody listening, no such file, permission denied
  kTimedOut,        // no reply within the deadline
  kConnectionLost,  // closed or failed before a whole reply line arrived
};

struct ExchangeResult {
  ExchangeStatus status = ExchangeStatus::kConnectionLost;
  std::string reply_line;  // without the '\n'
  std::string error;       // what went wrong, for a person
};

inline constexpr std::size_t kMaxReplyLineBytes = 16 * 1024 * 1024;

ExchangeResult exchange_request(const ControlEndpoint& endpoint, const std::string& request_line,
                                std::chrono::milliseconds timeout);

}  // namespace lauv::bridge
