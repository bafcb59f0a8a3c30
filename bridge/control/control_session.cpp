#include "control_session.h"

#include <algorithm>

#include "control_protocol.h"

namespace lauv::bridge {
namespace {

bool is_blank(std::string_view line) {
  return std::all_of(line.begin(), line.end(), [](char c) { return c == ' ' || c == '\t' || c == '\r'; });
}

}  // namespace

ControlSession::ControlSession(Socket socket, std::shared_ptr<ControlSessionContext> context, std::string origin)
    : socket_(std::move(socket)), context_(std::move(context)), origin_(std::move(origin)), framer_(kMaxRequestLineBytes) {}

void ControlSession::start() { read_more(); }

void ControlSession::stop() {
  if (stopped_) return;
  stopped_ = true;
  boost::system::error_code ignored;
  socket_.shutdown(Socket::shutdown_both, ignored);
  socket_.close(ignored);  // the outbox stays: a cancelled write may still name its buffer
  context_->pending_reply_bytes -= outbox_bytes_;  // never sent now
  outbox_bytes_ = 0;
  waiting_since_ = 0;
}

void ControlSession::read_more() {
  socket_.async_read_some(boost::asio::buffer(read_buffer_),
                          [self = shared_from_this()](const boost::system::error_code& error, std::size_t bytes) {
                            self->on_read(error, bytes);
                          });
}

void ControlSession::on_read(const boost::system::error_code& error, std::size_t bytes) {
  if (stopped_) return;
  if (error) {
    // EOF or a reset: an unfinished line is dropped; replies already queued still go out
    // to a client that only closed its sending side.
    peer_finished_sending_ = true;
    if (!writing_) stop();
    return;
  }
  for (FramedLine& line : framer_.feed(std::string_view(read_buffer_.data(), bytes))) lines_.push_back(std::move(line));
  answer_some();
}

void ControlSession::answer_some() {
  for (std::size_t n = 0; n < kRequestsPerTurn && !lines_.empty(); ++n) {
    if (stopped_) return;
    const FramedLine line = std::move(lines_.front());
    lines_.pop_front();
    if (line.overlong) {
      const ControlReply reply = overlong_line_reply();
      ++context_->counters.requests;
      ++context_->counters.bad_requests;
      queue_reply(reply.line);
    } else if (!is_blank(line.text)) {
      answer(line.text);
    }
  }
  if (stopped_) return;
  if (!lines_.empty()) {
    // The rest on the next turn: other handlers (the step timer) run in between.
    boost::asio::post(socket_.get_executor(), [self = shared_from_this()] { self->answer_some(); });
    return;
  }
  read_more();
}

void ControlSession::answer(std::string_view line) {
  const ControlReply reply = answer_request_line(line, context_->handler, origin_);
  ++context_->counters.requests;
  if (reply.outcome == RequestOutcome::kBadRequest) ++context_->counters.bad_requests;
  if (reply.outcome == RequestOutcome::kInternalError) ++context_->counters.internal_errors;
  queue_reply(reply.line);
}

void ControlSession::queue_reply(std::string line) {
  line.push_back('\n');
  // One reply bigger than the limit still goes out; a backlog of them does not.
  if (outbox_bytes_ > 0 && outbox_bytes_ + line.size() > kMaxPendingReplyBytes) {
    ++context_->counters.slow_clients_disconnected;
    stop();
    return;
  }
  if (outbox_bytes_ == 0) waiting_since_ = ++context_->reply_sequence;
  outbox_bytes_ += line.size();
  context_->pending_reply_bytes += line.size();
  outbox_.push_back(std::move(line));
  if (context_->pending_reply_bytes > kMaxTotalPendingReplyBytes && context_->over_total_budget) {
    context_->over_total_budget();  // may stop this session too
    if (stopped_) return;
  }
  if (!writing_) write_next();
}

void ControlSession::write_next() {
  if (outbox_.empty()) {
    writing_ = false;
    if (peer_finished_sending_) stop();
    return;
  }
  writing_ = true;
  boost::asio::async_write(socket_, boost::asio::buffer(outbox_.front()),
                           [self = shared_from_this()](const boost::system::error_code& error, std::size_t) {
                             if (self->stopped_) return;
                             if (error) {
                               self->stop();
                               return;
                             }
                             self->outbox_bytes_ -= self->outbox_.front().size();
                             self->context_->pending_reply_bytes -= self->outbox_.front().size();
                             self->outbox_.pop_front();
                             // The next reply has waited since the one just sent was queued at the latest.
                             if (self->outbox_.empty()) self->waiting_since_ = 0;
                             self->write_next();
                           });
}

}  // namespace lauv::bridge
