#include "web_server.h"

#include <fcntl.h>

#include <chrono>

#include <fmt/format.h>

#include "control/loopback_address.h"
#include "web_access.h"
#include "web_http_session.h"
#include "web_socket_session.h"

namespace lauv::bridge {
namespace {

constexpr auto kAcceptRetryDelay = std::chrono::milliseconds(200);
// A page that stops reading fills this, then its queue (web_socket_session.h), then loses
// updates: the kernel holds little of what it missed.
constexpr int kSendBufferBytes = 64 * 1024;

void set_close_on_exec(int fd) {
  const int flags = ::fcntl(fd, F_GETFD);
  if (flags >= 0) ::fcntl(fd, F_SETFD, flags | FD_CLOEXEC);
}

}  // namespace

std::size_t WebContext::open_pages() const {
  std::size_t n = 0;
  for (const auto& weak : pages)
    if (const auto page = weak.lock(); page && !page->stopped()) ++n;
  return n;
}

WebServer::WebServer(boost::asio::io_context& io, ControlHandler& handler, WebBackend& backend)
    : io_(io), context_(std::make_shared<WebContext>(handler, backend)), acceptor_(io), retry_timer_(io) {}

WebServer::~WebServer() { close(); }

std::optional<std::string> WebServer::listen(WebServerOptions options) {
  if (acceptor_.is_open()) return fmt::format("the web view already listens on port {}", context_->port);
  if (options.port < 0 || options.port > 65535) return fmt::format("web port {} is out of range (0-65535; 0 picks one)", options.port);
  boost::system::error_code error;
  std::optional<boost::asio::ip::address> address;
  if (options.allow_remote) {
    const std::string host = options.host == "localhost" ? "127.0.0.1" : options.host;
    address = boost::asio::ip::make_address(host, error);
    if (error) return fmt::format("web address '{}' is not an IP address", options.host);
  } else {
    const LoopbackAddress loopback = parse_loopback_address(options.host);
    if (!loopback.address)
      return loopback.error + " (the web view can pause the vehicle and inject faults: add --web-allow-remote to serve it "
                              "beyond this machine, the token still required)";
    address = loopback.address;
  }
  if (auto load_error = context_->files.load(options.page_dir, options.chart_js)) return "web view: " + *load_error;
  if (options.token.empty()) options.token = random_web_token();
  context_->options = std::move(options);

  const boost::asio::ip::tcp::endpoint endpoint(*address, static_cast<unsigned short>(context_->options.port));
  acceptor_.open(endpoint.protocol(), error);
  if (!error) {
    set_close_on_exec(acceptor_.native_handle());
    acceptor_.set_option(boost::asio::socket_base::reuse_address(true), error);
  }
  if (!error) acceptor_.bind(endpoint, error);
  if (!error) acceptor_.listen(boost::asio::socket_base::max_listen_connections, error);
  if (!error) context_->port = acceptor_.local_endpoint(error).port();
  if (error) {
    boost::system::error_code ignored;
    acceptor_.close(ignored);
    return fmt::format("cannot listen for the web view on {} port {}: {}", context_->options.host, context_->options.port,
                       error.message());
  }
  accept();
  return std::nullopt;
}

std::string WebServer::url() const {
  const std::string& host = context_->options.host;
  const std::string shown = host.find(':') != std::string::npos ? "[" + host + "]" : host;
  return fmt::format("http://{}:{}/?token={}", shown, context_->port, context_->options.token);
}

void WebServer::accept() {
  acceptor_.async_accept([this, alive = std::weak_ptr<int>(lifetime_)](const boost::system::error_code& error,
                                                                        boost::asio::ip::tcp::socket socket) {
    if (alive.expired() || error == boost::asio::error::operation_aborted || !acceptor_.is_open()) return;
    if (error) {  // EMFILE and the like: try again a bit later
      retry_timer_.expires_after(kAcceptRetryDelay);
      retry_timer_.async_wait([this, alive = std::weak_ptr<int>(lifetime_)](const boost::system::error_code& e) {
        if (!alive.expired() && !e) accept();
      });
      return;
    }
    set_close_on_exec(socket.native_handle());
    boost::system::error_code ignored;
    socket.set_option(boost::asio::ip::tcp::no_delay(true), ignored);
    socket.set_option(boost::asio::socket_base::send_buffer_size(kSendBufferBytes), ignored);
    if (context_->http_connections >= context_->options.max_http_connections) {
      ++context_->counters.refused_too_many;
      socket.close(ignored);  // a flood of connections: the oldest keep their slots
    } else {
      std::make_shared<WebHttpSession>(std::move(socket), context_)->start();
    }
    accept();
  });
}

void WebServer::broadcast(const std::string& message) {
  if (context_->pages.empty()) return;
  const auto shared = std::make_shared<const std::string>(message);
  std::erase_if(context_->pages, [](const std::weak_ptr<WebSocketSession>& p) { return p.expired(); });
  for (const auto& weak : context_->pages)
    if (const auto page = weak.lock()) page->send_update(shared);
}

void WebServer::close() {
  context_->closed = true;
  boost::system::error_code ignored;
  retry_timer_.cancel();
  if (acceptor_.is_open()) acceptor_.close(ignored);
  for (const auto& weak : context_->pages)
    if (const auto page = weak.lock()) page->stop();
  context_->pages.clear();
}

}  // namespace lauv::bridge
