// One HTTP connection to the live view: requests in turn (keep-alive), each checked for the
// token and origin, answered from the page's files or /api/snapshot, or handed over to a
// WebSocketSession when it is the upgrade to /ws. Header and body sizes and the time a request
// may take are bounded, so a slow or hostile client holds one connection slot at most 10 s,
// and a refused one not beyond its answer.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <memory>
#include <optional>
#include <string>

#include "web_server.h"

namespace lauv::bridge {

class WebHttpSession : public std::enable_shared_from_this<WebHttpSession> {
 public:
  WebHttpSession(boost::asio::ip::tcp::socket socket, std::shared_ptr<WebContext> context);
  ~WebHttpSession();
  void start();

 private:
  void read_next();
  void on_read(const boost::system::error_code& error);
  void answer(boost::beast::http::request<boost::beast::http::string_body>& request);
  void reply(unsigned status, const std::string& content_type, std::string body, bool keep_alive, bool head = false);
  void close();

  boost::beast::tcp_stream stream_;
  std::shared_ptr<WebContext> context_;
  boost::beast::flat_buffer buffer_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
  std::string peer_;  // "127.0.0.1:PORT"
  bool handed_over_ = false;
};

}  // namespace lauv::bridge
