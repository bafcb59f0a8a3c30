#include "web_http_session.h"

#include <chrono>

#include <boost/beast/websocket.hpp>
#include <fmt/format.h>

#include "web_access.h"
#include "web_socket_session.h"

namespace lauv::bridge {
namespace {

namespace http = boost::beast::http;
constexpr auto kRequestTimeout = std::chrono::seconds(30);
constexpr std::uint32_t kMaxHeaderBytes = 16 * 1024;
constexpr std::uint64_t kMaxBodyBytes = 64 * 1024;

std::string field(const http::request<http::string_body>& request, http::field name) {
  const auto it = request.find(name);
  return it == request.end() ? std::string() : std::string(it->value());
}

}  // namespace

WebHttpSession::WebHttpSession(boost::asio::ip::tcp::socket socket, std::shared_ptr<WebContext> context)
    : stream_(std::move(socket)), context_(std::move(context)) {
  ++context_->http_connections;
  boost::system::error_code error;
  const auto peer = stream_.socket().remote_endpoint(error);
  if (!error)
    peer_ = peer.address().is_v6() ? fmt::format("[{}]:{}", peer.address().to_string(), peer.port())
                                   : fmt::format("{}:{}", peer.address().to_string(), peer.port());
}

WebHttpSession::~WebHttpSession() { --context_->http_connections; }

void WebHttpSession::start() { read_next(); }

void WebHttpSession::read_next() {
  if (context_->closed) return close();
  parser_.emplace();
  parser_->header_limit(kMaxHeaderBytes);
  parser_->body_limit(kMaxBodyBytes);
  stream_.expires_after(kRequestTimeout);
  http::async_read(stream_, buffer_, *parser_,
                   [self = shared_from_this()](const boost::system::error_code& error, std::size_t) { self->on_read(error); });
}

void WebHttpSession::on_read(const boost::system::error_code& error) {
  if (error == http::error::end_of_stream || error == boost::beast::error::timeout || context_->closed) return close();
  if (error) {
    if (error != boost::asio::error::operation_aborted && error != boost::asio::error::connection_reset) {
      ++context_->counters.bad_http;
      return reply(400, "text/plain; charset=utf-8", fmt::format("bad request: {}\n", error.message()), false);
    }
    return close();
  }
  http::request<http::string_body> request = parser_->release();
  answer(request);
}

void WebHttpSession::answer(http::request<http::string_body>& request) {
  ++context_->counters.http_requests;
  const std::string target(request.target());
  const std::string host = field(request, http::field::host), origin = field(request, http::field::origin),
                    cookie = field(request, http::field::cookie), authorization = field(request, http::field::authorization);
  const WebAccess access = check_web_access({target, host, origin, cookie, authorization}, context_->options.token, context_->port);
  const bool keep_alive = request.keep_alive();
  if (access.status != 200) {
    (access.status == 401                       ? context_->counters.refused_no_token
     : access.reason.rfind("origin", 0) == 0    ? context_->counters.refused_origin
                                                : context_->counters.refused_wrong_token)++;
    return reply(static_cast<unsigned>(access.status), "text/plain; charset=utf-8", access.reason + "\n", keep_alive);
  }
  if (access.path == "/ws" && boost::beast::websocket::is_upgrade(request)) {
    if (context_->open_pages() >= context_->options.max_clients) {
      ++context_->counters.refused_too_many;
      return reply(503, "text/plain; charset=utf-8",
                   fmt::format("{} pages are connected already (the most this run serves)\n", context_->options.max_clients), false);
    }
    handed_over_ = true;
    auto page = std::make_shared<WebSocketSession>(std::move(stream_), context_, fmt::format("web view ({})", peer_));
    std::erase_if(context_->pages, [](const std::weak_ptr<WebSocketSession>& p) { return p.expired(); });
    context_->pages.push_back(page);
    page->start(std::move(request));
    return;
  }
  if (request.method() != http::verb::get && request.method() != http::verb::head)
    return reply(405, "text/plain; charset=utf-8", "only GET here; actions go through the page's WebSocket\n", keep_alive);
  std::string set_cookie;
  if (access.token_in_query)
    set_cookie = fmt::format("{}={}; Path=/; HttpOnly; SameSite=Strict", web_token_cookie_name(context_->port), context_->options.token);
  if (access.path == "/api/snapshot")
    return reply(200, "application/json", context_->backend.snapshot_message(), keep_alive, set_cookie);
  if (const WebFile* file = context_->files.find(access.path))
    return reply(200, file->content_type, file->body, keep_alive, set_cookie, false);
  ++context_->counters.not_found;
  reply(404, "text/plain; charset=utf-8", fmt::format("no {} here (the page is /)\n", access.path), keep_alive);
}

void WebHttpSession::reply(unsigned status, const std::string& content_type, std::string body, bool keep_alive,
                           const std::string& set_cookie, bool no_store) {
  auto response = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(status), 11);
  response->set(http::field::server, "lauv-hil");
  response->set(http::field::content_type, content_type);
  response->set(http::field::cache_control, no_store ? "no-store" : "no-cache");
  // The page loads nothing from elsewhere, and no other site may frame it.
  response->set("Content-Security-Policy",
                "default-src 'self'; connect-src 'self'; img-src 'self' data:; frame-ancestors 'none'");
  response->set("X-Content-Type-Options", "nosniff");
  if (!set_cookie.empty()) response->set(http::field::set_cookie, set_cookie);
  response->keep_alive(keep_alive);
  response->body() = std::move(body);
  response->prepare_payload();
  http::async_write(stream_, *response,
                    [self = shared_from_this(), response, keep_alive](const boost::system::error_code& error, std::size_t) {
                      if (error || !keep_alive) return self->close();
                      self->read_next();
                    });
}

void WebHttpSession::close() {
  if (handed_over_) return;
  boost::system::error_code ignored;
  stream_.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_send, ignored);
  stream_.socket().close(ignored);
}

}  // namespace lauv::bridge
