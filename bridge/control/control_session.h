// One client of the control socket (Unix or TCP): reads request lines, answers each in
// order, writes the replies asynchronously. A client that stops reading is dropped once
// its unsent replies pass kMaxPendingReplyBytes, so it can never stall or bloat the daemon.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "control_handler.h"
#include "line_framer.h"

namespace lauv::bridge {

inline constexpr std::size_t kMaxPendingReplyBytes = 1024 * 1024;
// Unsent replies of all sessions together: many clients that never read cannot add up to
// more than this; past it the session whose replies have waited longest is dropped.
inline constexpr std::size_t kMaxTotalPendingReplyBytes = 16 * 1024 * 1024;
// Requests answered per turn of the loop: a read of 4 KiB can hold ~240 short requests; the
// rest wait for the next turn, so the physics steps in between (bounded work per wake).
inline constexpr std::size_t kRequestsPerTurn = 16;

struct ControlCounters {
  std::uint64_t connections = 0;                // accepted, over the server's life
  std::uint64_t requests = 0;                   // request lines answered, good or bad
  std::uint64_t bad_requests = 0;               // refused: malformed, unknown, too long, or by the handler
  std::uint64_t internal_errors = 0;            // the handler failed (not a ControlError)
  std::uint64_t slow_clients_disconnected = 0;  // dropped for not reading their replies
  std::uint64_t dropped_over_total_budget = 0;  // dropped to keep all sessions' unsent replies under the total cap
};

// What the sessions share with their server. Held by shared_ptr so that a session whose
// last handler runs after the server is gone still finds its counters.
struct ControlSessionContext {
  explicit ControlSessionContext(ControlHandler& h) : handler(h) {}
  ControlHandler& handler;
  ControlCounters counters;
  std::size_t pending_reply_bytes = 0;  // every session's unsent replies
  std::uint64_t reply_sequence = 0;     // orders the sessions by how long their replies wait
  // Called when pending_reply_bytes passes kMaxTotalPendingReplyBytes (the server drops
  // sessions, oldest unread first, until it is under again).
  std::function<void()> over_total_budget;
};

class ControlSession : public std::enable_shared_from_this<ControlSession> {
 public:
  using Socket = boost::asio::generic::stream_protocol::socket;

  // origin: who this client is, for the events of its actions ("control socket", "control socket (tcp HOST:PORT)").
  ControlSession(Socket socket, std::shared_ptr<ControlSessionContext> context, std::string origin);
  void start();
  // Closes the connection; handlers still queued end without touching the handler.
  void stop();
  bool stopped() const { return stopped_; }
  std::size_t pending_reply_bytes() const { return outbox_bytes_; }
  // When its oldest unsent reply was queued (the context's reply_sequence; 0: none waits).
  std::uint64_t waiting_since() const { return waiting_since_; }

 private:
  void read_more();
  void on_read(const boost::system::error_code& error, std::size_t bytes);
  void answer(std::string_view line);
  void answer_some();  // up to kRequestsPerTurn of lines_, then reads on or yields
  void queue_reply(std::string line);
  void write_next();

  Socket socket_;
  std::shared_ptr<ControlSessionContext> context_;
  std::string origin_;
  LineFramer framer_;
  std::array<char, 4096> read_buffer_{};
  std::deque<FramedLine> lines_;    // framed, not yet answered
  std::deque<std::string> outbox_;  // front is being written when writing_
  std::size_t outbox_bytes_ = 0;
  std::uint64_t waiting_since_ = 0;
  bool writing_ = false;
  bool peer_finished_sending_ = false;  // EOF: close once the replies are out
  bool stopped_ = false;
};

}  // namespace lauv::bridge
