// One page's WebSocket: a hello at once, then updates as the server broadcasts them, and a
// reply to each control request the page sends. One write at a time; what waits is bounded:
// updates beyond kMaxQueuedUpdates are dropped (counted, and told to the page in the next
// update's "dropped"); a page whose unsent replies pass kMaxQueuedReplyBytes, or whose one
// write has not moved for kMaxWriteStall, is closed (its slot freed for another page).
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include "web_server.h"

namespace lauv::bridge {

inline constexpr std::size_t kMaxQueuedUpdates = 4;
inline constexpr std::size_t kMaxQueuedReplyBytes = 4 * 1024 * 1024;
inline constexpr auto kMaxWriteStall = std::chrono::seconds(10);
inline constexpr std::size_t kMaxPageMessageBytes = 64 * 1024;

class WebSocketSession : public std::enable_shared_from_this<WebSocketSession> {
 public:
  using Stream = boost::beast::websocket::stream<boost::beast::tcp_stream>;
  WebSocketSession(boost::beast::tcp_stream stream, std::shared_ptr<WebContext> context, std::string origin);
  // Completes the handshake of the upgrade request, then sends the hello.
  void start(boost::beast::http::request<boost::beast::http::string_body> request);
  // An update: queued unless kMaxQueuedUpdates wait already (then dropped and counted).
  void send_update(std::shared_ptr<const std::string> message);
  void stop();
  bool stopped() const { return stopped_; }
  std::uint64_t dropped() const { return dropped_; }

 private:
  struct Outgoing {
    std::shared_ptr<const std::string> text;
    bool update;
  };
  void read_next();
  void on_read(const boost::system::error_code& error);
  void queue(std::shared_ptr<const std::string> text, bool update);
  void write_next();

  Stream ws_;
  std::shared_ptr<WebContext> context_;
  std::string origin_;  // "web view (127.0.0.1:PORT)": the events of this page's actions name it
  boost::beast::flat_buffer read_buffer_;
  std::deque<Outgoing> outbox_;
  std::size_t queued_reply_bytes_ = 0;
  std::chrono::steady_clock::time_point write_started_{};
  std::size_t queued_updates_ = 0;
  std::uint64_t dropped_ = 0;
  bool open_ = false;  // handshake done
  bool writing_ = false;
  bool stopped_ = false;
};

}  // namespace lauv::bridge
