#include "web_access.h"

#include <sys/random.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace lauv::bridge {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::optional<std::string> value_in(std::string_view list, char separator, std::string_view name) {
  while (!list.empty()) {
    const std::size_t end = list.find(separator);
    const std::string_view item = trim(list.substr(0, end));
    const std::size_t eq = item.find('=');
    if (eq != std::string_view::npos && item.substr(0, eq) == name) return std::string(item.substr(eq + 1));
    if (end == std::string_view::npos) break;
    list.remove_prefix(end + 1);
  }
  return std::nullopt;
}

}  // namespace

std::string random_web_token() {
  std::array<unsigned char, 32> bytes{};
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::getrandom(bytes.data() + got, bytes.size() - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(fmt::format("no random token for the web view: getrandom: {}", std::strerror(errno)));
    }
    got += static_cast<std::size_t>(n);
  }
  std::string token;
  for (unsigned char b : bytes) token += fmt::format("{:02x}", b);
  return token;
}

bool same_token(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char difference = 0;
  for (std::size_t i = 0; i < a.size(); ++i) difference |= static_cast<unsigned char>(a[i] ^ b[i]);
  return difference == 0;
}

std::string web_token_cookie_name(int port) { return fmt::format("lauv_hil_token_{}", port); }

std::optional<std::string> query_value(std::string_view query, std::string_view name) { return value_in(query, '&', name); }

std::optional<std::string> cookie_value(std::string_view cookie_header, std::string_view name) {
  return value_in(cookie_header, ';', name);
}

WebAccess check_web_access(const WebRequestHeaders& request, std::string_view token, int port) {
  WebAccess access;
  const std::size_t question = request.target.find('?');
  access.path = std::string(request.target.substr(0, question));
  const std::string_view query = question == std::string_view::npos ? std::string_view() : request.target.substr(question + 1);

  // A page of another site must not drive this one (a WebSocket is not bound by the
  // same-origin policy): the origin, when the browser sends one, is this server.
  if (!request.origin.empty() && request.origin != fmt::format("http://{}", request.host)) {
    access.status = 403;
    access.reason = fmt::format("origin '{}' is not this server's (http://{})", request.origin, request.host);
    return access;
  }
  std::optional<std::string> given = query_value(query, "token");
  if (given) {
    access.token_in_query = true;
  } else if (auto from_cookie = cookie_value(request.cookie, web_token_cookie_name(port))) {
    given = std::move(from_cookie);
  } else if (request.authorization.substr(0, 7) == "Bearer ") {
    given = std::string(trim(request.authorization.substr(7)));
  }
  if (!given) {
    access.status = 401;
    access.reason = "this view needs the run's access token: open the URL lauv-hil printed at start (.../?token=...)";
    access.token_in_query = false;
    return access;
  }
  if (!same_token(*given, token)) {
    access.status = 403;
    access.reason = "wrong access token (each run has its own: see the URL lauv-hil printed at start)";
    access.token_in_query = false;
    return access;
  }
  return access;
}

}  // namespace lauv::bridge
