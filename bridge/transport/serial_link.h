// A byte stream to the on-board side, whatever carries it: a pseudo-terminal with a stable
// symlink (one machine), a real serial port (bench HIL through USB-serial adapters), or a
// TCP server (software that reaches its devices over the network). All on Boost.Asio.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace lauv::bridge {

enum class SerialLinkEvent {
  kPeerOpened,   // the driver opened the port / a TCP client connected
  kPeerClosed,   // closed / disconnected
  kFlushed,      // the driver flushed its input (tcflush)
  kBaudChanged,  // the driver set another speed (the new baud in the detail)
  kError,
  kListening,     // a TCP link listens (the address and the port the kernel chose in the detail)
  kPeerRefused,   // a TCP client was turned away (one at a time) or reset before it was served
};

const char* to_string(SerialLinkEvent e);

struct SerialLinkCounters {
  std::uint64_t bytes_in = 0;
  std::uint64_t bytes_out = 0;
  std::uint64_t bytes_dropped = 0;  // nobody listening (no TCP client) or the line refused them
  // TCP links only: clients served, turned away (a second one while one is connected),
  // lost to a peer error (a reset, a failed write), and accept() failures (EMFILE ...).
  std::uint64_t clients_accepted = 0;
  std::uint64_t clients_refused = 0;
  std::uint64_t client_errors = 0;
  std::uint64_t accept_errors = 0;
};

// What a TCP serial link does with a second client while one is connected: refuse it (as
// serial-over-TCP servers do by default: the reader that has the line keeps it) or let the
// newcomer take the line.
enum class TcpClientPolicy { kRefuse, kReplace };

struct TcpServerOptions {
  std::string bind_address = "127.0.0.1";
  int port = 0;  // 0: the kernel picks one (describe() and the kListening event name it)
  TcpClientPolicy clients = TcpClientPolicy::kRefuse;
  // The line has no authentication: anything but loopback only when asked for.
  bool allow_remote = false;
};

class SerialLink {
 public:
  using BytesHandler = std::function<void(const std::uint8_t* data, std::size_t n)>;
  using EventHandler = std::function<void(SerialLinkEvent event, const std::string& detail)>;
  virtual ~SerialLink() = default;

  virtual std::optional<std::string> open() = 0;  // error message naming the path/port
  virtual void start(BytesHandler on_bytes, EventHandler on_event) = 0;
  virtual void write(const std::uint8_t* data, std::size_t n) = 0;
  // Speed the on-board side configured (pty: its termios; real port: ours).
  virtual int line_baud() const = 0;
  // Poll for changes only visible by looking (pty termios): called every step.
  virtual void poll() {}
  virtual std::string describe() const = 0;
  // TCP links count clients too (ctl links and summary.json show those counters).
  virtual bool counts_clients() const { return false; }
  const SerialLinkCounters& counters() const { return counters_; }

 protected:
  SerialLinkCounters counters_;
};

std::unique_ptr<SerialLink> make_pty_link(boost::asio::io_context& io, std::string symlink_path, int baud);
std::unique_ptr<SerialLink> make_serial_port_link(boost::asio::io_context& io, std::string device, int baud);
std::unique_ptr<SerialLink> make_tcp_server_link(boost::asio::io_context& io, TcpServerOptions options);
// Loopback, one client at a time (the tests' shorthand).
std::unique_ptr<SerialLink> make_tcp_server_link(boost::asio::io_context& io, std::string bind_address, int port);

// termios speed constant <-> baud (0 for unsupported).
int baud_from_speed(unsigned speed);
unsigned speed_from_baud(int baud);

}  // namespace lauv::bridge
