#include "serial_link.h"

#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/inotify.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cerrno>
#include <cstring>
#include <deque>
#include <functional>
#include <unordered_map>
#include <vector>
#include <filesystem>

#include <fmt/format.h>

#include "control/loopback_address.h"

namespace lauv::bridge {

const char* to_string(SerialLinkEvent e) {
  switch (e) {
    case SerialLinkEvent::kPeerOpened: return "port_opened";
    case SerialLinkEvent::kPeerClosed: return "port_closed";
    case SerialLinkEvent::kFlushed: return "port_flushed";
    case SerialLinkEvent::kBaudChanged: return "baud_changed";
    case SerialLinkEvent::kError: return "link_error";
    case SerialLinkEvent::kListening: return "tcp_listening";
    case SerialLinkEvent::kPeerRefused: return "tcp_client_refused";
  }
  return "?";
}

namespace {
constexpr std::array<std::pair<int, unsigned>, 12> kSpeeds{{{1200, B1200},
                                                            {2400, B2400},
                                                            {4800, B4800},
                                                            {9600, B9600},
                                                            {19200, B19200},
                                                            {38400, B38400},
                                                            {57600, B57600},
                                                            {115200, B115200},
                                                            {230400, B230400},
                                                            {460800, B460800},
                                                            {921600, B921600},
                                                            {0, B0}}};

bool make_raw(int fd, int baud, std::string& error) {
  termios t{};
  if (tcgetattr(fd, &t) < 0) {
    error = std::strerror(errno);
    return false;
  }
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  const unsigned speed = speed_from_baud(baud);
  if (speed != B0) {
    cfsetispeed(&t, speed);
    cfsetospeed(&t, speed);
  }
  if (tcsetattr(fd, TCSANOW, &t) < 0) {
    error = std::strerror(errno);
    return false;
  }
  return true;
}

// One inotify instance for every pty of the process: an instance per pty would hit the
// per-user limit (fs.inotify.max_user_instances, 128 by default) at about 21 serial vehicles,
// and the opens and closes of the rest would go unseen. Watches are cheap (8192 a user).
// The daemon is one thread; so is every test that makes links.
class PtyOpenWatch {
 public:
  using Handler = std::function<void(std::uint32_t mask)>;
  static PtyOpenWatch& instance() {
    static PtyOpenWatch watch;
    return watch;
  }
  // The watch descriptor, or -1 with errno set.
  int add(const std::string& path, Handler handler) {
    if (fd_ < 0) fd_ = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    if (fd_ < 0) return -1;
    const int wd = ::inotify_add_watch(fd_, path.c_str(), IN_OPEN | IN_CLOSE);
    if (wd >= 0) handlers_[wd] = std::move(handler);
    return wd;
  }
  void remove(int wd) {
    if (wd < 0 || fd_ < 0) return;
    ::inotify_rm_watch(fd_, wd);
    handlers_.erase(wd);
  }
  // The events queued now, each to its pty's handler, without waiting for the loop.
  void drain() {
    if (fd_ < 0) return;
    pollfd p{fd_, POLLIN, 0};
    while (::poll(&p, 1, 0) > 0 && (p.revents & POLLIN)) {
      const ssize_t n = ::read(fd_, buffer_.data(), buffer_.size());
      if (n <= 0) return;
      std::size_t at = 0;
      while (at + sizeof(inotify_event) <= static_cast<std::size_t>(n)) {
        inotify_event ev{};
        std::memcpy(&ev, buffer_.data() + at, sizeof ev);
        const auto h = handlers_.find(ev.wd);
        if (h != handlers_.end()) h->second(ev.mask);
        at += sizeof(inotify_event) + ev.len;
      }
    }
  }

 private:
  int fd_ = -1;
  std::unordered_map<int, Handler> handlers_;
  std::array<std::uint8_t, 16384> buffer_{};
};

// Pseudo-terminal: we hold the master and one slave descriptor of our own, so the driver
// can close and reopen the slave at will without the master seeing a hang-up; packet mode
// tells us about flushes, inotify about the driver opening and closing the slave.
class PtyLink : public SerialLink {
 public:
  PtyLink(boost::asio::io_context& io, std::string symlink_path, int baud)
      : symlink_(std::move(symlink_path)), baud_(baud), master_(io) {}
  ~PtyLink() override {
    PtyOpenWatch::instance().remove(watch_);
    // Only our own symlink: one another run made there since stays.
    std::error_code ec;
    if (made_symlink_ && std::filesystem::read_symlink(symlink_, ec) == slave_name_) std::filesystem::remove(symlink_, ec);
    if (slave_fd_ >= 0) ::close(slave_fd_);
  }

  std::optional<std::string> open() override {
    const int m = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (m < 0 || grantpt(m) < 0 || unlockpt(m) < 0) return fmt::format("cannot create a pseudo-terminal: {}", std::strerror(errno));
    const char* name = ptsname(m);
    if (name == nullptr) return "ptsname failed";
    slave_name_ = name;
    slave_fd_ = ::open(slave_name_.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
    std::string error;
    if (slave_fd_ < 0 || !make_raw(slave_fd_, baud_, error))
      return fmt::format("cannot set up {}: {}", slave_name_, error.empty() ? std::strerror(errno) : error);
    int on = 1;
    ::ioctl(m, TIOCPKT, &on);
    master_.assign(m);
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(fs::path(symlink_).parent_path(), ec);
    if (fs::exists(fs::symlink_status(symlink_)) && !fs::is_symlink(symlink_))
      return fmt::format("{} exists and is not a symlink: not replacing it", symlink_);
    fs::remove(symlink_, ec);
    fs::create_symlink(slave_name_, symlink_, ec);
    if (ec) return fmt::format("cannot create the symlink {} -> {}: {}", symlink_, slave_name_, ec.message());
    made_symlink_ = true;
    // Watch the driver's opens and closes of the slave (our own open happened before).
    watch_ = PtyOpenWatch::instance().add(slave_name_, [this](std::uint32_t mask) {
      if (!on_event_) return;
      if (mask & IN_OPEN) on_event_(SerialLinkEvent::kPeerOpened, slave_name_);
      if (mask & IN_CLOSE) on_event_(SerialLinkEvent::kPeerClosed, slave_name_);
    });
    if (watch_ < 0)
      watch_error_ = fmt::format("cannot watch {} for the driver's opens and closes (inotify: {}): no port_opened/port_closed "
                                 "events, and a reopen does not reset the device",
                                 slave_name_, std::strerror(errno));
    last_speed_ = current_speed();
    return std::nullopt;
  }

  void start(BytesHandler on_bytes, EventHandler on_event) override {
    on_bytes_ = std::move(on_bytes);
    on_event_ = std::move(on_event);
    if (!watch_error_.empty() && on_event_) on_event_(SerialLinkEvent::kError, watch_error_);
    read_master();
    // The slave's opens and closes: read when the master has bytes (before them) and at each
    // poll(), never by a read of their own, which the loop could run after the bytes.
  }

  void write(const std::uint8_t* data, std::size_t n) override {
    while (n > 0) {
      const ssize_t w = ::write(master_.native_handle(), data, n);
      if (w < 0) {
        if (errno == EINTR) continue;
        counters_.bytes_dropped += n;  // the slave's buffer is full: a driver that stopped reading
        return;
      }
      counters_.bytes_out += static_cast<std::uint64_t>(w);
      data += w;
      n -= static_cast<std::size_t>(w);
    }
  }

  int line_baud() const override { return baud_from_speed(last_speed_); }

  void poll() override {
    // The driver's termios changes in wall time: looking more often than every 5 ms of wall
    // time (fast mode steps far faster) would only cost an ioctl per step per pty. In real
    // time every 10 ms step still looks.
    const auto now = std::chrono::steady_clock::now();
    if (now - last_poll_ < kPollPeriod) return;
    last_poll_ = now;
    drain_notify_now();
    check_speed_now();
  }

  std::string describe() const override { return fmt::format("pty {} -> {}", symlink_, slave_name_); }

 private:
  static constexpr std::chrono::milliseconds kPollPeriod{5};
  std::chrono::steady_clock::time_point last_poll_{};
  bool made_symlink_ = false;

  unsigned current_speed() const {
    termios t{};
    if (tcgetattr(slave_fd_, &t) < 0) return last_speed_;
    return cfgetospeed(&t);
  }

  void read_master() {
    master_.async_read_some(boost::asio::buffer(buffer_), [this](const boost::system::error_code& ec, std::size_t n) {
      if (ec == boost::asio::error::operation_aborted) return;
      if (ec) {
        if (on_event_) on_event_(SerialLinkEvent::kError, ec.message());
        return;
      }
      if (n > 0) {
        // The driver opened the slave and set its speed before it wrote these bytes: the open
        // (already queued on the inotify descriptor) and the speed are reported first, so
        // neither a reopen nor a baud change discards them.
        drain_notify_now();
        check_speed_now();
        // Packet mode: a status byte first; 0 means data follows.
        const std::uint8_t status = buffer_[0];
        if (status == TIOCPKT_DATA) {
          counters_.bytes_in += n - 1;
          if (on_bytes_ && n > 1) on_bytes_(buffer_.data() + 1, n - 1);
        } else if ((status & TIOCPKT_FLUSHREAD) && on_event_) {
          on_event_(SerialLinkEvent::kFlushed, "input");
        }
      }
      read_master();
    });
  }

  void check_speed_now() {
    const unsigned speed = current_speed();
    if (speed != last_speed_) {
      last_speed_ = speed;
      if (on_event_) on_event_(SerialLinkEvent::kBaudChanged, std::to_string(baud_from_speed(speed)));
    }
  }

  // The open/close events queued now (every pty's: each goes to its own link), without
  // waiting for the loop to get to them.
  void drain_notify_now() { PtyOpenWatch::instance().drain(); }

  std::string symlink_;
  int baud_;
  boost::asio::posix::stream_descriptor master_;
  int watch_ = -1;           // in PtyOpenWatch
  std::string watch_error_;  // reported at start when there is no watch
  int slave_fd_ = -1;
  std::string slave_name_;
  unsigned last_speed_ = 0;
  std::array<std::uint8_t, 4097> buffer_{};
  BytesHandler on_bytes_;
  EventHandler on_event_;
};

// A real UART (bench HIL): the device's baud rate, 8N1, raw, no flow control. An adapter
// unplugged while running (read error, EOF) closes the port; it is reopened every
// reopen_interval_s until it is back, and the run goes on meanwhile.
class SerialPortLink : public SerialLink {
 public:
  SerialPortLink(boost::asio::io_context& io, std::string device, int baud)
      : device_(std::move(device)), baud_(baud), port_(io), reopen_timer_(io) {}

  std::optional<std::string> open() override {
    if (speed_from_baud(baud_) == B0) return fmt::format("{}: unsupported baud rate {}", device_, baud_);
    const int fd = ::open(device_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return fmt::format("cannot open serial port {}: {}", device_, std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) < 0) {
      ::close(fd);
      return fmt::format("serial port {} is busy (another program holds it)", device_);
    }
    std::string error;
    if (!make_raw(fd, baud_, error)) {
      ::close(fd);
      return fmt::format("cannot configure {}: {}", device_, error);
    }
    port_.assign(fd);
    return std::nullopt;
  }

  void start(BytesHandler on_bytes, EventHandler on_event) override {
    on_bytes_ = std::move(on_bytes);
    on_event_ = std::move(on_event);
    read();
  }

  void write(const std::uint8_t* data, std::size_t n) override {
    if (!port_.is_open()) {
      counters_.bytes_dropped += n;
      return;
    }
    const ssize_t w = ::write(port_.native_handle(), data, n);
    if (w > 0) counters_.bytes_out += static_cast<std::uint64_t>(w);
    if (w < static_cast<ssize_t>(n)) counters_.bytes_dropped += n - static_cast<std::size_t>(std::max<ssize_t>(w, 0));
  }

  int line_baud() const override { return baud_; }
  std::string describe() const override { return fmt::format("serial {} at {} baud", device_, baud_); }

  static constexpr double reopen_interval_s = 1.0;

 private:
  void read() {
    port_.async_read_some(boost::asio::buffer(buffer_), [this](const boost::system::error_code& ec, std::size_t n) {
      if (ec == boost::asio::error::operation_aborted) return;
      if (ec) {
        lose(ec == boost::asio::error::eof ? "end of file (adapter gone?)" : ec.message());
        return;
      }
      counters_.bytes_in += n;
      if (on_bytes_) on_bytes_(buffer_.data(), n);
      read();
    });
  }

  void lose(const std::string& why) {
    boost::system::error_code ignored;
    port_.close(ignored);
    if (on_event_) on_event_(SerialLinkEvent::kPeerClosed, fmt::format("{}: {}; retrying", device_, why));
    schedule_reopen();
  }

  void schedule_reopen() {
    reopen_timer_.expires_after(std::chrono::milliseconds(static_cast<int>(reopen_interval_s * 1000)));
    reopen_timer_.async_wait([this](const boost::system::error_code& ec) {
      if (ec) return;
      if (open()) {
        schedule_reopen();
        return;
      }
      if (on_event_) on_event_(SerialLinkEvent::kPeerOpened, device_ + " reopened");
      read();
    });
  }

  std::string device_;
  int baud_;
  boost::asio::posix::stream_descriptor port_;
  boost::asio::steady_timer reopen_timer_;
  std::array<std::uint8_t, 4096> buffer_{};
  BytesHandler on_bytes_;
  EventHandler on_event_;
};

// TCP server: one client at a time, like a device's single port. A second client is refused
// (or takes the line, TcpClientPolicy::kReplace). Whatever a peer does — reset before it is
// served, vanish mid-write — ends that peer only, counted and logged; the run goes on.
class TcpServerLink : public SerialLink {
 public:
  TcpServerLink(boost::asio::io_context& io, TcpServerOptions options)
      : io_(io), options_(std::move(options)), port_(options_.port), acceptor_(io), accept_retry_(io) {}

  std::optional<std::string> open() override {
    boost::system::error_code ec;
    const auto address = boost::asio::ip::make_address(options_.bind_address, ec);
    if (ec) return fmt::format("bad TCP bind address '{}' (an IP address: 127.0.0.1, ::1, ...)", options_.bind_address);
    if (!options_.allow_remote && !is_loopback_address(address))
      return fmt::format("refusing to listen on {}: a serial line over TCP has no authentication, so it listens on "
                         "loopback only (127.0.0.0/8, ::1) unless tcp_allow_remote: true",
                         options_.bind_address);
    const boost::asio::ip::tcp::endpoint endpoint(address, static_cast<unsigned short>(options_.port));
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(boost::asio::ip::tcp::acceptor::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(1, ec);
    if (!ec) port_ = acceptor_.local_endpoint(ec).port();  // the kernel's choice for port 0
    if (ec) return fmt::format("cannot listen on {}:{}: {}", options_.bind_address, options_.port, ec.message());
    return std::nullopt;
  }

  void start(BytesHandler on_bytes, EventHandler on_event) override {
    on_bytes_ = std::move(on_bytes);
    on_event_ = std::move(on_event);
    if (on_event_) on_event_(SerialLinkEvent::kListening, endpoint_text());
    accept();
  }

  // Asynchronous, like ControlSession: a client that stops reading cannot block the loop.
  // What would pass kMaxPendingBytes unsent is dropped and counted (a line nobody reads).
  void write(const std::uint8_t* data, std::size_t n) override {
    if (!client_ || n > kMaxPendingBytes - pending_bytes_) {
      counters_.bytes_dropped += n;
      return;
    }
    if (!writing_) {
      // What the socket takes at once goes now (the socket is non-blocking); the rest waits.
      boost::system::error_code ec;
      const std::size_t w = client_->write_some(boost::asio::buffer(data, n), ec);
      if (ec && ec != boost::asio::error::would_block && ec != boost::asio::error::try_again) {
        counters_.bytes_dropped += n;
        drop_client_after_error(ec.message());
        return;
      }
      counters_.bytes_out += w;
      data += w;
      n -= w;
      if (n == 0) return;
    }
    outbox_.emplace_back(data, data + n);
    pending_bytes_ += n;
    if (!writing_) write_next();
  }

  static constexpr std::size_t kMaxPendingBytes = 64 * 1024;
  // accept() out of descriptors (EMFILE, ENFILE) or memory: wait before the next try, as
  // the pending connection stays queued and an immediate retry would only spin.
  static constexpr auto kAcceptRetryDelay = std::chrono::milliseconds(100);

  int line_baud() const override { return 0; }
  std::string describe() const override { return "tcp " + endpoint_text(); }
  bool counts_clients() const override { return true; }

 private:
  std::string endpoint_text() const {
    return options_.bind_address.find(':') != std::string::npos ? fmt::format("[{}]:{}", options_.bind_address, port_)
                                                                 : fmt::format("{}:{}", options_.bind_address, port_);
  }

  static bool out_of_resources(const boost::system::error_code& ec) {
    return ec == boost::asio::error::no_descriptors || ec.value() == ENFILE || ec == boost::asio::error::no_buffer_space ||
           ec == boost::asio::error::no_memory;
  }

  void accept() {
    auto socket = std::make_shared<boost::asio::ip::tcp::socket>(io_);
    acceptor_.async_accept(*socket, [this, socket](const boost::system::error_code& ec) {
      if (ec == boost::asio::error::operation_aborted) return;
      if (ec) {
        ++counters_.accept_errors;
        if (on_event_) on_event_(SerialLinkEvent::kError, "accept: " + ec.message());
        if (out_of_resources(ec)) {
          accept_retry_.expires_after(kAcceptRetryDelay);
          accept_retry_.async_wait([this](const boost::system::error_code& wait_ec) {
            if (!wait_ec) accept();
          });
          return;
        }
      } else {
        take(socket);
      }
      accept();
    });
  }

  void take(const std::shared_ptr<boost::asio::ip::tcp::socket>& socket) {
    boost::system::error_code ec;
    const auto peer = socket->remote_endpoint(ec);
    if (ec) {  // reset (or gone) before we got to it: nobody to serve
      ++counters_.client_errors;
      if (on_event_) on_event_(SerialLinkEvent::kPeerRefused, "a client gone before it was served: " + ec.message());
      socket->close(ec);
      return;
    }
    const std::string who = fmt::format("{}:{}", peer.address().to_string(), peer.port());
    if (client_ && options_.clients == TcpClientPolicy::kRefuse) {
      ++counters_.clients_refused;
      if (on_event_)
        on_event_(SerialLinkEvent::kPeerRefused,
                  fmt::format("{} refused: {} has the line (one client at a time; tcp_clients: replace lets the newest take it)",
                              who, client_who_));
      socket->close(ec);
      return;
    }
    if (client_) drop_client(fmt::format("replaced by {} (tcp_clients: replace)", who));
    socket->set_option(boost::asio::ip::tcp::no_delay(true), ec);
    socket->non_blocking(true, ec);
    keep_alive(*socket);
    ++counters_.clients_accepted;
    client_ = socket;
    client_who_ = who;
    if (on_event_) on_event_(SerialLinkEvent::kPeerOpened, who);
    read(socket);
  }

  // A client whose host vanished (cable, crash) sends no FIN; with one client at a time it
  // would hold the line for good. Keepalive probes end an idle one within about 20 s; one we
  // stream to (unacknowledged data: no probes) ends after 20 s without an ACK (TCP_USER_TIMEOUT).
  static void keep_alive(boost::asio::ip::tcp::socket& socket) {
    boost::system::error_code ec;
    socket.set_option(boost::asio::socket_base::keep_alive(true), ec);
    const int fd = socket.native_handle();
    const int idle_s = 10, interval_s = 5, probes = 2;
    ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPIDLE, &idle_s, sizeof idle_s);
    ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPINTVL, &interval_s, sizeof interval_s);
    ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPCNT, &probes, sizeof probes);
    const unsigned user_timeout_ms = 20000;
    ::setsockopt(fd, IPPROTO_TCP, TCP_USER_TIMEOUT, &user_timeout_ms, sizeof user_timeout_ms);
  }

  void write_next() {
    if (outbox_.empty() || !client_) {
      writing_ = false;
      return;
    }
    writing_ = true;
    auto bytes = std::make_shared<std::vector<std::uint8_t>>(std::move(outbox_.front()));
    outbox_.pop_front();
    auto socket = client_;
    boost::asio::async_write(*socket, boost::asio::buffer(*bytes),
                             [this, socket, bytes](const boost::system::error_code& ec, std::size_t written) {
                               if (socket != client_) return;  // replaced or dropped meanwhile
                               pending_bytes_ -= bytes->size();
                               counters_.bytes_out += written;
                               if (ec) {
                                 counters_.bytes_dropped += bytes->size() - written;
                                 drop_client_after_error(ec.message());
                                 return;
                               }
                               write_next();
                             });
  }

  void drop_client_after_error(const std::string& why) {
    ++counters_.client_errors;
    drop_client(why);
  }

  void drop_client(const std::string& why) {
    boost::system::error_code ignored;
    if (client_) client_->close(ignored);
    client_.reset();
    counters_.bytes_dropped += pending_bytes_;  // queued or under way: the client never gets them
    outbox_.clear();
    pending_bytes_ = 0;
    writing_ = false;
    if (on_event_) on_event_(SerialLinkEvent::kPeerClosed, fmt::format("{}: {}", client_who_, why));
  }

  void read(const std::shared_ptr<boost::asio::ip::tcp::socket>& socket) {
    socket->async_read_some(boost::asio::buffer(buffer_), [this, socket](const boost::system::error_code& ec, std::size_t n) {
      if (socket != client_) return;  // replaced meanwhile
      if (ec == boost::asio::error::eof) {
        drop_client("client closed");
        return;
      }
      if (ec) {
        drop_client_after_error(ec.message());
        return;
      }
      counters_.bytes_in += n;
      if (on_bytes_) on_bytes_(buffer_.data(), n);
      read(socket);
    });
  }

  boost::asio::io_context& io_;
  TcpServerOptions options_;
  int port_;  // the one listened on (the kernel's choice when options_.port is 0)
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer accept_retry_;
  std::shared_ptr<boost::asio::ip::tcp::socket> client_;
  std::string client_who_;                        // its address:port, for the events
  std::deque<std::vector<std::uint8_t>> outbox_;  // not yet handed to the socket
  std::size_t pending_bytes_ = 0;                 // in the outbox and in the write under way
  bool writing_ = false;
  std::array<std::uint8_t, 4096> buffer_{};
  BytesHandler on_bytes_;
  EventHandler on_event_;
};
}  // namespace

int baud_from_speed(unsigned speed) {
  for (const auto& [baud, s] : kSpeeds)
    if (s == speed) return baud;
  return 0;
}

unsigned speed_from_baud(int baud) {
  for (const auto& [b, s] : kSpeeds)
    if (b == baud) return s;
  return B0;
}

std::unique_ptr<SerialLink> make_pty_link(boost::asio::io_context& io, std::string symlink_path, int baud) {
  return std::make_unique<PtyLink>(io, std::move(symlink_path), baud);
}
std::unique_ptr<SerialLink> make_serial_port_link(boost::asio::io_context& io, std::string device, int baud) {
  return std::make_unique<SerialPortLink>(io, std::move(device), baud);
}
std::unique_ptr<SerialLink> make_tcp_server_link(boost::asio::io_context& io, TcpServerOptions options) {
  return std::make_unique<TcpServerLink>(io, std::move(options));
}
std::unique_ptr<SerialLink> make_tcp_server_link(boost::asio::io_context& io, std::string bind_address, int port) {
  TcpServerOptions options;
  options.bind_address = std::move(bind_address);
  options.port = port;
  return make_tcp_server_link(io, std::move(options));
}

}  // namespace lauv::bridge
