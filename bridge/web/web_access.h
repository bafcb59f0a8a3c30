// Who may see the live view: whoever holds the run's random token (printed at start in the
// URL, as Jupyter does), from the page's own origin. Any local user can reach a loopback
// port, and the page can pause the vehicle and inject faults. Pure functions of the request's
// target and headers, so the rules are tested without sockets.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace lauv::bridge {

// 32 bytes from the kernel's random source as 64 hex digits (throws std::runtime_error when
// getrandom fails).
std::string random_web_token();
// Equal without an early exit: the time does not tell how much of a guess was right.
bool same_token(std::string_view a, std::string_view b);

// The cookie that carries the token after the first page load; one per port, so two runs
// on one host do not overwrite each other's.
std::string web_token_cookie_name(int port);

struct WebRequestHeaders {
  std::string_view target;         // "/path?query"
  std::string_view host;           // Host:
  std::string_view origin;         // Origin: ("" when absent)
  std::string_view cookie;         // Cookie:
  std::string_view authorization;  // Authorization: ("Bearer TOKEN")
};

struct WebAccess {
  int status = 200;         // 200, or 401 (no token), 403 (wrong token, foreign origin)
  std::string reason;       // why not, for the reply's body and the counters
  bool token_in_query = false;  // ?token= was right: the reply sets the cookie
  std::string path;         // the target without its query, percent-decoding not needed (plain ASCII paths)
};

WebAccess check_web_access(const WebRequestHeaders& request, std::string_view token, int port);

// The value of `name` in a query string ("a=1&token=x") or a Cookie header ("a=1; b=2").
std::optional<std::string> query_value(std::string_view query, std::string_view name);
std::optional<std::string> cookie_value(std::string_view cookie_header, std::string_view name);

}  // namespace lauv::bridge
