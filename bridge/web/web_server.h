// The live view's server (`lauv-hil run --web`): HTTP for the page's files and a WebSocket per
// page, on the daemon's own io_context (Boost.Beast). Loopback unless allowed otherwise; every
// request needs the run's token (web_access.h). Bounded so that a browser can never delay the
// loop: at most max_clients pages, each with a capped send queue (updates that do not fit are
// dropped and counted; a page whose replies pile up is closed), requests answered one per read.
// The page's requests go through the control protocol's own path (answer_request_line), so the
// page can do exactly what `lauv-hil ctl` can. Protocol: bridge/web/page/PROTOCOL.md.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/control_handler.h"
#include "web_static_files.h"

namespace lauv::bridge {

class WebSocketSession;
class WebHttpSession;

struct WebServerOptions {
  std::string host = "127.0.0.1";
  int port = 0;                  // 0: the kernel picks one (port())
  bool allow_remote = false;     // --web-allow-remote: any address may be listened on
  std::size_t max_clients = 8;   // pages connected at once (WebSockets)
  std::size_t max_http_connections = 32;
  std::string page_dir;          // index.html, app.js, style.css
  std::string chart_js;          // Chart.js
  std::string token;             // empty: a random one
};

struct WebCounters {
  std::uint64_t http_requests = 0;
  std::uint64_t refused_no_token = 0;     // 401
  std::uint64_t refused_wrong_token = 0;  // 403
  std::uint64_t refused_origin = 0;       // 403
  std::uint64_t refused_too_many = 0;     // 503: max_clients pages (or HTTP connections) already
  std::uint64_t not_found = 0;
  std::uint64_t bad_http = 0;              // unparsable or too big requests
  std::uint64_t pages_connected = 0;       // WebSockets accepted, over the run
  std::uint64_t updates_sent = 0;
  std::uint64_t updates_dropped = 0;       // a page's queue was full
  std::uint64_t slow_pages_closed = 0;     // replies piled up past the cap
  std::uint64_t requests = 0;              // control requests from pages
  std::uint64_t bad_requests = 0;
};

// What the server asks its owner for (on the loop's thread).
class WebBackend {
 public:
  virtual ~WebBackend() = default;
  virtual std::string hello_message() = 0;     // for a page that connects
  virtual std::string snapshot_message() = 0;  // /api/snapshot: the state now, as an update
};

// What the sessions share with the server (held by shared_ptr: a session may outlive it).
struct WebContext {
  WebContext(ControlHandler& h, WebBackend& b) : handler(h), backend(b) {}
  ControlHandler& handler;
  WebBackend& backend;
  WebServerOptions options;
  WebStaticFiles files;
  WebCounters counters;
  int port = 0;
  std::size_t http_connections = 0;
  std::vector<std::weak_ptr<WebSocketSession>> pages;
  bool closed = false;
  std::size_t open_pages() const;
};

class WebServer {
 public:
  WebServer(boost::asio::io_context& io, ControlHandler& handler, WebBackend& backend);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  // Loads the page's files and listens. Returns what went wrong, if anything.
  std::optional<std::string> listen(WebServerOptions options);
  int port() const { return context_->port; }
  const std::string& token() const { return context_->options.token; }
  // http://HOST:PORT/?token=... (an IPv6 host in brackets).
  std::string url() const;
  std::size_t pages() const { return context_->open_pages(); }
  const WebCounters& counters() const { return context_->counters; }
  // One update to every page (dropped for a page whose queue is full).
  void broadcast(const std::string& message);
  void close();

 private:
  void accept();
  boost::asio::io_context& io_;
  std::shared_ptr<WebContext> context_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer retry_timer_;
  std::shared_ptr<int> lifetime_ = std::make_shared<int>(0);
};

}  // namespace lauv::bridge
