#include "control_client.h"

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <memory>

#include <fmt/format.h>

namespace lauv::bridge {
namespace {

namespace asio = boost::asio;
using GenericSocket = asio::generic::stream_protocol::socket;

// One request, one reply line, on an io_context run for at most the deadline.
class Exchange {
 public:
  Exchange(asio::io_context& io, const ControlEndpoint& endpoint, std::string request)
      : io_(io), endpoint_(endpoint), request_(std::move(request) + "\n") {}

  void start() {
    if (endpoint_.tcp_host.empty()) {
      connect_unix();
    } else {
      connect_tcp();
    }
  }
  ExchangeResult& result() { return result_; }
  bool finished() const { return finished_; }

 private:
  void connect_unix() {
    auto socket = std::make_shared<asio::local::stream_protocol::socket>(io_);
    socket->async_connect(asio::local::stream_protocol::endpoint(endpoint_.unix_path),
                          [this, socket](const boost::system::error_code& error) {
                            if (error) return fail(ExchangeStatus::kCannotConnect, error.message());
                            send(GenericSocket(std::move(*socket)));
                          });
  }

  void connect_tcp() {
    asio::ip::tcp::resolver resolver(io_);
    boost::system::error_code error;
    const auto endpoints = resolver.resolve(endpoint_.tcp_host, std::to_string(endpoint_.tcp_port), error);
    if (error) return fail(ExchangeStatus::kCannotConnect, error.message());
    auto socket = std::make_shared<asio::ip::tcp::socket>(io_);
    asio::async_connect(*socket, endpoints,
                        [this, socket](const boost::system::error_code& connect_error, const asio::ip::tcp::endpoint&) {
                          if (connect_error) return fail(ExchangeStatus::kCannotConnect, connect_error.message());
                          send(GenericSocket(std::move(*socket)));
                        });
  }

  void send(GenericSocket socket) {
    socket_ = std::make_unique<GenericSocket>(std::move(socket));
    asio::async_write(*socket_, asio::buffer(request_), [this](const boost::system::error_code& error, std::size_t) {
      if (error) return fail(ExchangeStatus::kConnectionLost, fmt::format("sending the request failed: {}", error.message()));
      receive();
    });
  }

  void receive() {
    asio::async_read_until(*socket_, asio::dynamic_buffer(reply_, kMaxReplyLineBytes), '\n',
                           [this](const boost::system::error_code& error, std::size_t line_bytes) {
                             if (error == asio::error::eof)
                               return fail(ExchangeStatus::kConnectionLost, "the daemon closed the connection before replying");
                             if (error == asio::error::not_found)
                               return fail(ExchangeStatus::kConnectionLost,
                                           fmt::format("the reply is longer than {} bytes", kMaxReplyLineBytes));
                             if (error) return fail(ExchangeStatus::kConnectionLost, error.message());
                             result_.status = ExchangeStatus::kReplied;
                             result_.reply_line = reply_.substr(0, line_bytes - 1);
                             finished_ = true;
                           });
  }

  void fail(ExchangeStatus status, std::string error) {
    result_.status = status;
    result_.error = std::move(error);
    finished_ = true;
  }

  asio::io_context& io_;
  const ControlEndpoint& endpoint_;
  std::string request_;
  std::unique_ptr<GenericSocket> socket_;
  std::string reply_;
  ExchangeResult result_;
  bool finished_ = false;
};

}  // namespace

std::string ControlEndpoint::describe() const {
  if (!tcp_host.empty()) return fmt::format("the control port {}:{}", tcp_host, tcp_port);
  return fmt::format("the control socket {}", unix_path);
}

ExchangeResult exchange_request(const ControlEndpoint& endpoint, const std::string& request_line,
                                std::chrono::milliseconds timeout) {
  asio::io_context io;
  Exchange exchange(io, endpoint, request_line);
  try {
    exchange.start();
    io.run_for(timeout);
  } catch (const std::exception& e) {  // e.g. a path too long for a Unix socket address
    return {ExchangeStatus::kCannotConnect, {}, e.what()};
  }
  if (!exchange.finished()) {
    return {ExchangeStatus::kTimedOut, {},
            fmt::format("no reply from {} within {:g} s", endpoint.describe(),
                        std::chrono::duration<double>(timeout).count())};
  }
  return std::move(exchange.result());
}

}  // namespace lauv::bridge
