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

std::optional<std::string> query_value(std::string_view query, std::string_view name) { return value_in(query, '&', name); }

WebAccess check_web_access(const WebRequestHeaders& request, std::string_view token, int port, bool any_host) {
  WebAccess access;
  const std::size_t question = request.target.find('?');
  access.path = std::string(request.target.substr(0, question));
  const std::string_view query = question == std::string_view::npos ? std::string_view() : request.target.substr(question + 1);
  const auto refuse = [&](int status, WebRefusal why, std::string reason) {
    access.status = status;
    access.refusal = why;
    access.reason = std::move(reason);
    return access;
  };
  if (!any_host) {
    const std::string p = fmt::format(":{}", port);
    const bool loopback_name = request.host == "127.0.0.1" + p || request.host == "localhost" + p || request.host == "[::1]" + p;
    if (!loopback_name) return refuse(403, WebRefusal::kHost, "this view answers to 127.0.0.1, localhost or [::1] at its port only");
  }
  // A page of another site must not drive this one (a WebSocket is not bound by the
  // same-origin policy): the origin, when the browser sends one, is this server.
  if (!request.origin.empty() && request.origin != fmt::format("http://{}", request.host))
    return refuse(403, WebRefusal::kOrigin, "a page of another origin may not use this view");
  std::optional<std::string> given = query_value(query, "token");
  if (!given && request.authorization.substr(0, 7) == "Bearer ") given = std::string(trim(request.authorization.substr(7)));
  if (!given)
    return refuse(401, WebRefusal::kNoToken, "this view needs the run's access token: open the URL lauv-hil printed at start (.../?token=...)");
  if (!same_token(*given, token))
    return refuse(403, WebRefusal::kWrongToken, "wrong access token (each run has its own: see the URL lauv-hil printed at start)");
  return access;
}

}  // namespace lauv::bridge
