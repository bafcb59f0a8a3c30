#include "control_server.h"

#include <fcntl.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>

#include <fmt/format.h>

#include "loopback_address.h"

namespace lauv::bridge {
namespace {

constexpr auto kAcceptRetryDelay = std::chrono::milliseconds(200);

// The daemon starts no children today; if it ever does, they must not inherit clients.
void set_close_on_exec(int fd) {
  const int flags = ::fcntl(fd, F_GETFD);
  if (flags >= 0) ::fcntl(fd, F_SETFD, flags | FD_CLOEXEC);
}

// The socket file is created with the process umask; this one leaves rw for the owner.
class OwnerOnlyUmask {
 public:
  OwnerOnlyUmask() : previous_(::umask(0177)) {}
  ~OwnerOnlyUmask() { ::umask(previous_); }
  OwnerOnlyUmask(const OwnerOnlyUmask&) = delete;
  OwnerOnlyUmask& operator=(const OwnerOnlyUmask&) = delete;

 private:
  mode_t previous_;
};

}  // namespace

ControlServer::ControlServer(boost::asio::io_context& io, ControlHandler& handler)
    : context_(std::make_shared<ControlSessionContext>(handler)),
      unix_acceptor_(io),
      tcp_acceptor_(io),
      unix_retry_timer_(io),
      tcp_retry_timer_(io) {
  context_->over_total_budget = [this] { drop_oldest_unread_sessions(); };
}

// Many clients that never read: the one whose replies have waited longest goes first, until
// all unsent replies fit the total cap again (each drop counted).
void ControlServer::drop_oldest_unread_sessions() {
  while (context_->pending_reply_bytes > kMaxTotalPendingReplyBytes) {
    std::shared_ptr<ControlSession> oldest;
    for (const auto& weak : sessions_) {
      const auto s = weak.lock();
      if (!s || s->stopped() || s->pending_reply_bytes() == 0) continue;
      if (!oldest || s->waiting_since() < oldest->waiting_since()) oldest = s;
    }
    if (!oldest) return;
    ++context_->counters.dropped_over_total_budget;
    oldest->stop();
  }
}

ControlServer::~ControlServer() {
  close();
  context_->over_total_budget = nullptr;  // sessions may outlive the server
}

std::optional<std::string> ControlServer::listen_unix(const std::string& path) {
  if (unix_acceptor_.is_open()) return fmt::format("the control socket already listens on {}", unix_path_);
  if (path.empty()) return std::string("the control socket path is empty");
  if (path.size() > max_unix_socket_path_bytes())
    return fmt::format("the control socket path is too long for a Unix socket ({} bytes, at most {}): {}", path.size(),
                       max_unix_socket_path_bytes(), path);
  if (auto error = clear_stale_unix_socket(path)) return error;

  boost::system::error_code error;
  const boost::asio::local::stream_protocol::endpoint endpoint(path);
  unix_acceptor_.open(endpoint.protocol(), error);
  if (!error) {
    set_close_on_exec(unix_acceptor_.native_handle());
    const OwnerOnlyUmask owner_only;
    unix_acceptor_.bind(endpoint, error);
  }
  if (!error) {
    unix_file_ = identity_of(path);
    ::chmod(path.c_str(), 0600);  // in case the file system ignored the umask
    unix_acceptor_.listen(boost::asio::socket_base::max_listen_connections, error);
  }
  if (error) {
    boost::system::error_code ignored;
    unix_acceptor_.close(ignored);
    if (unix_file_) remove_if_same_file(path, *unix_file_);
    unix_file_.reset();
    return fmt::format("cannot create the control socket {}: {}", path, error.message());
  }
  unix_path_ = path;
  accept_unix();
  return std::nullopt;
}

std::optional<std::string> ControlServer::listen_tcp(const std::string& address, int port) {
  if (tcp_acceptor_.is_open()) return fmt::format("the control socket already listens on TCP port {}", tcp_port_);
  if (port < 0 || port > 65535) return fmt::format("control TCP port {} is out of range (0-65535; 0 picks one)", port);
  const LoopbackAddress loopback = parse_loopback_address(address);
  if (!loopback.address) return loopback.error;

  boost::system::error_code error;
  const boost::asio::ip::tcp::endpoint endpoint(*loopback.address, static_cast<unsigned short>(port));
  tcp_acceptor_.open(endpoint.protocol(), error);
  if (!error) {
    set_close_on_exec(tcp_acceptor_.native_handle());
    tcp_acceptor_.set_option(boost::asio::socket_base::reuse_address(true), error);
  }
  if (!error) tcp_acceptor_.bind(endpoint, error);
  if (!error) tcp_acceptor_.listen(boost::asio::socket_base::max_listen_connections, error);
  if (!error) tcp_port_ = tcp_acceptor_.local_endpoint(error).port();
  if (error) {
    boost::system::error_code ignored;
    tcp_acceptor_.close(ignored);
    tcp_port_ = 0;
    return fmt::format("cannot listen for control connections on {} port {}: {}", address, port, error.message());
  }
  accept_tcp();
  return std::nullopt;
}

void ControlServer::close() {
  boost::system::error_code ignored;
  unix_retry_timer_.cancel();
  tcp_retry_timer_.cancel();
  if (unix_acceptor_.is_open()) unix_acceptor_.close(ignored);
  if (tcp_acceptor_.is_open()) tcp_acceptor_.close(ignored);
  if (unix_file_) remove_if_same_file(unix_path_, *unix_file_);
  unix_file_.reset();
  tcp_port_ = 0;
  for (const auto& weak : sessions_) {
    if (const auto session = weak.lock()) session->stop();
  }
  sessions_.clear();
}

void ControlServer::accept_unix() {
  unix_acceptor_.async_accept(
      [this, alive = std::weak_ptr<int>(lifetime_)](const boost::system::error_code& error,
                                                    boost::asio::local::stream_protocol::socket socket) {
        if (alive.expired() || error == boost::asio::error::operation_aborted || !unix_acceptor_.is_open()) return;
        if (error) return retry_later(unix_retry_timer_, &ControlServer::accept_unix);
        start_session(ControlSession::Socket(std::move(socket)), "control socket");
        accept_unix();
      });
}

void ControlServer::accept_tcp() {
  tcp_acceptor_.async_accept([this, alive = std::weak_ptr<int>(lifetime_)](const boost::system::error_code& error,
                                                                            boost::asio::ip::tcp::socket socket) {
    if (alive.expired() || error == boost::asio::error::operation_aborted || !tcp_acceptor_.is_open()) return;
    if (error) return retry_later(tcp_retry_timer_, &ControlServer::accept_tcp);
    boost::system::error_code ignored;
    socket.set_option(boost::asio::ip::tcp::no_delay(true), ignored);  // replies are small and awaited
    const auto peer = socket.remote_endpoint(ignored);
    std::string origin = "control socket";
    if (!ignored) origin += peer.address().is_v6() ? fmt::format(" (tcp [{}]:{})", peer.address().to_string(), peer.port())
                                                   : fmt::format(" (tcp {}:{})", peer.address().to_string(), peer.port());
    start_session(ControlSession::Socket(std::move(socket)), std::move(origin));
    accept_tcp();
  });
}

void ControlServer::retry_later(boost::asio::steady_timer& timer, void (ControlServer::*accept)()) {
  timer.expires_after(kAcceptRetryDelay);
  timer.async_wait([this, accept, alive = std::weak_ptr<int>(lifetime_)](const boost::system::error_code& error) {
    if (alive.expired() || error) return;
    (this->*accept)();
  });
}

void ControlServer::start_session(ControlSession::Socket socket, std::string origin) {
  set_close_on_exec(socket.native_handle());
  ++context_->counters.connections;
  std::erase_if(sessions_, [](const std::weak_ptr<ControlSession>& s) { return s.expired(); });
  auto session = std::make_shared<ControlSession>(std::move(socket), context_, std::move(origin));
  sessions_.push_back(session);
  session->start();
}

}  // namespace lauv::bridge
