#include "web_http_session.h"

#include <chrono>

#include <boost/beast/websocket.hpp>
#include <fmt/format.h>

#include "web_access.h"
#include "web_socket_session.h"

namespace lauv::bridge {
namespace {

namespace http = boost::beast::http;
// The whole of one request (headers and body) must arrive within this; an idle keep-alive
// connection is closed after it too.
constexpr auto kRequestTimeout = std::chrono::seconds(10);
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
                    authorization = field(request, http::field::authorization);
  const WebAccess access =
      check_web_access({target, host, origin, authorization}, context_->options.token, context_->port, context_->options.allow_remote);
  const bool head = request.method() == http::verb::head;
  // A refused client gets its answer and the connection closes: it cannot hold a slot.
  if (access.status != 200) {
    switch (access.refusal) {
      case WebRefusal::kNoToken: ++context_->counters.refused_no_token; break;
      case WebRefusal::kWrongToken: ++context_->counters.refused_wrong_token; break;
      case WebRefusal::kOrigin:
      case WebRefusal::kHost: ++context_->counters.refused_origin; break;
      case WebRefusal::kNone: break;
    }
    return reply(static_cast<unsigned>(access.status), "text/plain; charset=utf-8", access.reason + "\n", false, head);
  }
  const bool keep_alive = request.keep_alive();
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
  if (request.method() != http::verb::get && !head)
    return reply(405, "text/plain; charset=utf-8", "only GET here; actions go through the page's WebSocket\n", false);
  if (access.path == "/api/snapshot") return reply(200, "application/json", context_->backend.snapshot_message(), keep_alive, head);
  if (const WebFile* file = context_->files.find(access.path)) {
    // The page carries the token in its own URLs (app.js?token=...), the server writes it in.
    std::string body = file->body;
    if (access.path == "/" || access.path == "/index.html")
      for (std::size_t at = body.find("{{TOKEN}}"); at != std::string::npos; at = body.find("{{TOKEN}}", at))
        body.replace(at, 9, context_->options.token);
    return reply(200, file->content_type, std::move(body), keep_alive, head);
  }
  ++context_->counters.not_found;
  reply(404, "text/plain; charset=utf-8", fmt::format("no {} here (the page is /)\n", access.path), keep_alive, head);
}

void WebHttpSession::reply(unsigned status, const std::string& content_type, std::string body, bool keep_alive, bool head) {
  auto response = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(status), 11);
  response->set(http::field::server, "lauv-hil");
  response->set(http::field::content_type, content_type);
  // Every answer holds the token or run data: never cached, never a Referer to elsewhere.
  response->set(http::field::cache_control, "no-store");
  response->set("Referrer-Policy", "no-referrer");
  // The page loads nothing from elsewhere, and no other site may frame it.
  response->set("Content-Security-Policy", "default-src 'self'; connect-src 'self'; img-src 'self' data:; frame-ancestors 'none'");
  response->set("X-Content-Type-Options", "nosniff");
  response->keep_alive(keep_alive);
  response->body() = std::move(body);
  response->prepare_payload();
  if (head) response->body().clear();  // the length of what GET would send, no body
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
