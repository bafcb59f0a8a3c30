#include "pty_driver.h"

#include <fcntl.h>
#include <poll.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <thread>

namespace lauv::test {

double wall_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

int open_like_a_driver(const std::string& path, speed_t speed, double timeout_s) {
  const double give_up_s = wall_now_s() + timeout_s;
  do {
    const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd >= 0) {
      termios t{};
      tcgetattr(fd, &t);
      cfmakeraw(&t);
      cfsetspeed(&t, speed);
      t.c_cc[VMIN] = 1;
      t.c_cc[VTIME] = 0;
      tcsetattr(fd, TCSANOW, &t);
      return fd;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } while (wall_now_s() < give_up_s);
  return -1;
}

namespace {
// One poll+read with a deadline; appends a stamped chunk. False when the deadline passed.
bool read_one_chunk(int fd, double deadline_s, std::vector<TimedBytes>& out) {
  const double left_s = deadline_s - wall_now_s();
  if (left_s <= 0.0) return false;
  pollfd p{fd, POLLIN, 0};
  const int wait_ms = static_cast<int>(left_s * 1000.0) + 1;
  if (::poll(&p, 1, wait_ms) <= 0) return wall_now_s() < deadline_s;
  char buf[4096];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  const double t = wall_now_s();
  if (n > 0) out.push_back({t, std::string(buf, static_cast<std::size_t>(n))});
  if (n < 0 && errno != EAGAIN && errno != EINTR) {
    // EIO: the bridge closed its side; wait out the deadline without spinning.
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}
}  // namespace

std::vector<TimedBytes> read_chunks_for(int fd, double seconds) {
  std::vector<TimedBytes> out;
  const double deadline_s = wall_now_s() + seconds;
  while (read_one_chunk(fd, deadline_s, out)) {
  }
  return out;
}

std::vector<TimedBytes> read_exactly_timed(int fd, std::size_t n, double timeout_s) {
  std::vector<TimedBytes> out;
  const double deadline_s = wall_now_s() + timeout_s;
  std::size_t have = 0;
  while (have < n) {
    // Never read past n: the next reply's bytes stay in the fd for the next call.
    const double left_s = deadline_s - wall_now_s();
    if (left_s <= 0.0) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left_s * 1000.0) + 1) <= 0) continue;
    char buf[4096];
    const std::size_t want = std::min(sizeof buf, n - have);
    const ssize_t got = ::read(fd, buf, want);
    const double t = wall_now_s();
    if (got > 0) {
      out.push_back({t, std::string(buf, static_cast<std::size_t>(got))});
      have += static_cast<std::size_t>(got);
    } else if (got < 0 && errno != EAGAIN && errno != EINTR) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  return out;
}

std::string read_exactly(int fd, std::size_t n, double timeout_s) { return joined(read_exactly_timed(fd, n, timeout_s)); }

std::vector<TimedBytes> read_until_timed(int fd, const std::string& terminator, double timeout_s) {
  std::vector<TimedBytes> out;
  std::string text;
  const double deadline_s = wall_now_s() + timeout_s;
  while (text.size() < terminator.size() || text.compare(text.size() - terminator.size(), terminator.size(), terminator) != 0) {
    const double left_s = deadline_s - wall_now_s();
    if (left_s <= 0.0) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left_s * 1000.0) + 1) <= 0) continue;
    char c = 0;  // byte by byte: stop exactly at the terminator
    const ssize_t got = ::read(fd, &c, 1);
    const double t = wall_now_s();
    if (got == 1) {
      text.push_back(c);
      if (!out.empty() && t - out.back().t_wall_s < 20e-6)
        out.back().bytes.push_back(c);  // same instant: one chunk
      else
        out.push_back({t, std::string(1, c)});
    } else if (got < 0 && errno != EAGAIN && errno != EINTR) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  return out;
}

double write_all(int fd, const void* data, std::size_t n) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd, p + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
    } else if (w < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd pf{fd, POLLOUT, 0};
      ::poll(&pf, 1, 10);
    } else {
      return -1.0;
    }
  }
  return wall_now_s();
}

double write_all(int fd, const std::vector<std::uint8_t>& bytes) { return write_all(fd, bytes.data(), bytes.size()); }
double write_all(int fd, const std::string& text) { return write_all(fd, text.data(), text.size()); }

void flush_input(int fd) { tcflush(fd, TCIFLUSH); }

std::string joined(const std::vector<TimedBytes>& chunks) {
  std::string s;
  for (const auto& c : chunks) s += c.bytes;
  return s;
}

std::size_t total_bytes(const std::vector<TimedBytes>& chunks) {
  std::size_t n = 0;
  for (const auto& c : chunks) n += c.bytes.size();
  return n;
}

std::string hex(const std::string& bytes) {
  std::string s;
  char buf[4];
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%02x", static_cast<unsigned>(static_cast<unsigned char>(bytes[i])));
    if (i > 0) s += ' ';
    s += buf;
  }
  return s;
}

}  // namespace lauv::test
