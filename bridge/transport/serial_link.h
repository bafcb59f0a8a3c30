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
};

const char* to_string(SerialLinkEvent e);

struct SerialLinkCounters {
  std::uint64_t bytes_in = 0;
  std::uint64_t bytes_out = 0;
  std::uint64_t bytes_dropped = 0;  // nobody listening (no TCP client) or the line refused them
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
  const SerialLinkCounters& counters() const { return counters_; }

 protected:
  SerialLinkCounters counters_;
};

std::unique_ptr<SerialLink> make_pty_link(boost::asio::io_context& io, std::string symlink_path, int baud);
std::unique_ptr<SerialLink> make_serial_port_link(boost::asio::io_context& io, std::string device, int baud);
std::unique_ptr<SerialLink> make_tcp_server_link(boost::asio::io_context& io, std::string bind_address, int port);

// termios speed constant <-> baud (0 for unsupported).
int baud_from_speed(unsigned speed);
unsigned speed_from_baud(int baud);

}  // namespace lauv::bridge
