#include "web_socket_session.h"

#include <fmt/format.h>

#include "control/control_protocol.h"

namespace lauv::bridge {
namespace {

namespace websocket = boost::beast::websocket;

// Every update begins so (the runner builds them); the page's own drop count goes in after it.
constexpr std::string_view kUpdatePrefix = R"({"type":"update",)";

}  // namespace

WebSocketSession::WebSocketSession(boost::beast::tcp_stream stream, std::shared_ptr<WebContext> context, std::string origin)
    : ws_(std::move(stream)), context_(std::move(context)), origin_(std::move(origin)) {}

void WebSocketSession::start(boost::beast::http::request<boost::beast::http::string_body> request) {
  // The HTTP side's timeout is over; the WebSocket's own (a ping when idle, a bound on the
  // handshake and on closing) keeps a dead peer from holding a slot.
  boost::beast::get_lowest_layer(ws_).expires_never();
  ws_.set_option(websocket::stream_base::timeout::suggested(boost::beast::role_type::server));
  ws_.read_message_max(kMaxPageMessageBytes);
  ws_.async_accept(request, [self = shared_from_this()](const boost::system::error_code& error) {
    if (error || self->stopped_ || self->context_->closed) return self->stop();
    self->open_ = true;
    ++self->context_->counters.pages_connected;
    self->queue(std::make_shared<const std::string>(self->context_->backend.hello_message()), false);
    self->read_next();
  });
}

void WebSocketSession::send_update(std::shared_ptr<const std::string> message) {
  if (stopped_ || !open_) return;
  if (queued_updates_ >= kMaxQueuedUpdates) {
    ++dropped_;
    ++context_->counters.updates_dropped;
    // A page that has not taken one write in this long is gone in all but name: free its slot.
    if (writing_ && std::chrono::steady_clock::now() - write_started_ > kMaxWriteStall) {
      ++context_->counters.slow_pages_closed;
      stop();
    }
    return;
  }
  if (dropped_ > 0 && message->compare(0, kUpdatePrefix.size(), kUpdatePrefix) == 0) {
    // This page's own count of what it missed (the runner's updates begin with kUpdatePrefix).
    auto own = std::make_shared<std::string>(fmt::format(R"({}"dropped":{},)", kUpdatePrefix, dropped_));
    own->append(*message, kUpdatePrefix.size());
    message = std::move(own);
  }
  queue(std::move(message), true);
}

void WebSocketSession::queue(std::shared_ptr<const std::string> text, bool update) {
  // Updates are bounded by count (send_update); replies by bytes: one bigger than the cap still
  // goes out, a backlog of them does not.
  if (!update) {
    if (queued_reply_bytes_ > 0 && queued_reply_bytes_ + text->size() > kMaxQueuedReplyBytes) {
      ++context_->counters.slow_pages_closed;
      stop();
      return;
    }
    queued_reply_bytes_ += text->size();
  }
  if (update) ++queued_updates_;
  outbox_.push_back({std::move(text), update});
  if (!writing_) write_next();
}

void WebSocketSession::write_next() {
  if (stopped_ || outbox_.empty()) return;
  writing_ = true;
  write_started_ = std::chrono::steady_clock::now();
  ws_.text(true);
  // The handler holds the text: a stop() that empties the outbox mid-write leaves it alive.
  std::shared_ptr<const std::string> text = outbox_.front().text;
  ws_.async_write(boost::asio::buffer(*text),
                  [self = shared_from_this(), text](const boost::system::error_code& error, std::size_t) {
                    self->writing_ = false;
                    if (error || self->stopped_) return self->stop();
                    const Outgoing& done = self->outbox_.front();
                    if (!done.update) self->queued_reply_bytes_ -= done.text->size();
                    if (done.update) {
                      --self->queued_updates_;
                      ++self->context_->counters.updates_sent;
                    }
                    self->outbox_.pop_front();
                    self->write_next();
                  });
}

void WebSocketSession::read_next() {
  if (stopped_) return;
  read_buffer_.clear();
  ws_.async_read(read_buffer_, [self = shared_from_this()](const boost::system::error_code& error, std::size_t) {
    self->on_read(error);
  });
}

void WebSocketSession::on_read(const boost::system::error_code& error) {
  if (error || stopped_ || context_->closed) return stop();  // closed, reset, or a message over the limit
  const std::string line = boost::beast::buffers_to_string(read_buffer_.data());
  // The control protocol's own path: the same validation, commands and replies as ctl.
  const ControlReply reply = answer_request_line(line, context_->handler, origin_);
  ++context_->counters.requests;
  if (reply.outcome != RequestOutcome::kAnswered) ++context_->counters.bad_requests;
  queue(std::make_shared<const std::string>(fmt::format(R"({{"type":"reply","reply":{}}})", reply.line)), false);
  read_next();  // one request per read: a page cannot flood the loop with work
}

void WebSocketSession::stop() {
  if (stopped_) return;
  stopped_ = true;
  outbox_.clear();
  queued_reply_bytes_ = 0;
  queued_updates_ = 0;
  // No close handshake: a page being dropped may not read it either.
  boost::system::error_code ignored;
  boost::beast::get_lowest_layer(ws_).socket().shutdown(boost::asio::ip::tcp::socket::shutdown_both, ignored);
  boost::beast::get_lowest_layer(ws_).socket().close(ignored);
}

}  // namespace lauv::bridge
