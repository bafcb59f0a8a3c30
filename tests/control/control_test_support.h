// What the control-socket tests need around a real server: an io_context on its own
// thread, a blocking line client (Unix or TCP), temporary folders.
#pragma once

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <thread>

namespace lauv::test {

// Runs an io_context on a thread; call() runs a function there and returns its result,
// so the server is only ever touched from its own thread, as in the daemon.
class IoThread {
 public:
  IoThread();
  ~IoThread();
  IoThread(const IoThread&) = delete;
  IoThread& operator=(const IoThread&) = delete;

  boost::asio::io_context& io() { return io_; }

  template <typename Function>
  auto call(Function function) -> decltype(function()) {
    using Result = decltype(function());
    auto task = std::make_shared<std::packaged_task<Result()>>(std::move(function));
    auto done = task->get_future();
    boost::asio::post(io_, [task] { (*task)(); });
    return done.get();
  }

 private:
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_;
  std::thread thread_;
};

// A blocking client speaking lines, with a deadline on every read.
class LineClient {
 public:
  static LineClient unix_socket(const std::string& path);
  static LineClient tcp(const std::string& address, int port);
  LineClient(LineClient&& other) noexcept;
  ~LineClient();

  bool connected() const { return fd_ >= 0; }
  // Sends everything (false when the peer is gone; never raises SIGPIPE).
  bool send(const std::string& bytes);
  // The next line without its '\n'; nothing on EOF, error or timeout.
  std::optional<std::string> read_line(double timeout_s = 5.0);
  // True once the server has closed the connection (reads what is still buffered).
  bool closed_by_peer(double timeout_s = 5.0);
  // Closes the sending half only, as `echo ... | socat` does after its line.
  void shutdown_sending();
  void close();

 private:
  explicit LineClient(int fd) : fd_(fd) {}
  int fd_ = -1;
  std::string buffer_;
};

// A fresh folder under /tmp (short: Unix socket paths hold 107 bytes), removed with its files.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// A Unix socket file that nobody answers on, as a killed daemon leaves it.
void make_stale_unix_socket(const std::string& path);
// A socket that accepts connections into its backlog but never reads or answers.
int listen_without_answering(const std::string& path);

}  // namespace lauv::test
