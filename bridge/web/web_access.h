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

struct WebRequestHeaders {
  std::string_view target;         // "/path?query"
  std::string_view host;           // Host:
  std::string_view origin;         // Origin: ("" when absent)
  std::string_view authorization;  // Authorization: ("Bearer TOKEN")
};

enum class WebRefusal { kNone, kNoToken, kWrongToken, kOrigin, kHost };

struct WebAccess {
  int status = 200;     // 200, or 401 (no token), 403 (wrong token, foreign origin or host)
  WebRefusal refusal = WebRefusal::kNone;
  std::string reason;   // why not, for the reply's body
  std::string path;     // the target without its query (plain ASCII paths: no decoding)
};

// The token comes in the query (?token=: the page's own URLs carry it, put there by the server)
// or as "Authorization: Bearer" (scripts); never in a cookie, which a browser would send to
// every port of the host. `any_host`: --web-allow-remote; otherwise the Host header must name a
// loopback address or localhost at this port (a page of another site that made its name
// resolve to 127.0.0.1 — DNS rebinding — sends its own name).
WebAccess check_web_access(const WebRequestHeaders& request, std::string_view token, int port, bool any_host = false);

// The value of `name` in a query string ("a=1&token=x").
std::optional<std::string> query_value(std::string_view query, std::string_view name);

}  // namespace lauv::bridge
