// The daemon's live control socket: a Unix socket (owner-only, in the run folder) and
// optionally a loopback TCP port, speaking the JSON-lines protocol of control_protocol.h.
// Everything runs on the daemon's io_context: accepting, reading, answering through the
// ControlHandler and writing are asynchronous, so a client can never block the physics.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control_handler.h"
#include "control_session.h"
#include "unix_socket_file.h"

namespace lauv::bridge {

class ControlServer {
 public:
  ControlServer(boost::asio::io_context& io, ControlHandler& handler);
  ~ControlServer();  // close()
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  // Creates the socket file with mode 0600. A leftover file of a dead daemon is replaced;
  // a live daemon answering there is an error. Returns the error message, if any.
  std::optional<std::string> listen_unix(const std::string& path);
  // Loopback addresses only (127.0.0.0/8, ::1); port 0 picks a free port (tcp_port()).
  std::optional<std::string> listen_tcp(const std::string& address, int port);
  int tcp_port() const { return tcp_port_; }
  const std::string& unix_path() const { return unix_path_; }

  // Stops listening, drops every client, removes the socket file. Idempotent.
  void close();
  const ControlCounters& counters() const { return context_->counters; }
  std::size_t pending_reply_bytes() const { return context_->pending_reply_bytes; }  // all sessions' unsent replies

 private:
  void accept_unix();
  void accept_tcp();
  void start_session(ControlSession::Socket socket, std::string origin);
  void drop_oldest_unread_sessions();
  // After an accept error other than cancellation (EMFILE...): try again a bit later.
  void retry_later(boost::asio::steady_timer& timer, void (ControlServer::*accept)());

  std::shared_ptr<ControlSessionContext> context_;
  boost::asio::local::stream_protocol::acceptor unix_acceptor_;
  boost::asio::ip::tcp::acceptor tcp_acceptor_;
  boost::asio::steady_timer unix_retry_timer_;
  boost::asio::steady_timer tcp_retry_timer_;
  std::string unix_path_;
  std::optional<FileIdentity> unix_file_;
  int tcp_port_ = 0;
  std::vector<std::weak_ptr<ControlSession>> sessions_;
  // Handlers capture a weak copy: once the server is gone they return untouched.
  std::shared_ptr<int> lifetime_ = std::make_shared<int>(0);
};

}  // namespace lauv::bridge
