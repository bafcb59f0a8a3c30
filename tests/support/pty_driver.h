// The on-board driver's side of a serial link, for end-to-end tests: open a pty (or any tty)
// the way DUNE's drivers do (raw, 8N1, the given speed), write requests and read replies
// with CLOCK_REALTIME receive stamps (the clock of truth.csv's t_wall column), so reply
// latency, byte pacing and physical values can be checked against the bridge's logs.
#pragma once

#include <termios.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace lauv::test {

// CLOCK_REALTIME in seconds (truth.csv t_wall, serial logs' t_wall).
double wall_now_s();

// Opens path raw (cfmakeraw) at speed, retrying for up to timeout_s while the bridge has not
// created the pty symlink yet. -1 if it never appears.
int open_like_a_driver(const std::string& path, speed_t speed, double timeout_s = 5.0);

// What one read() returned and when (CLOCK_REALTIME just after the read).
struct TimedBytes {
  double t_wall_s = 0.0;
  std::string bytes;
};

// Everything that arrives during the next `seconds`, chunk by chunk as read() returns it.
std::vector<TimedBytes> read_chunks_for(int fd, double seconds);
// Reads until n bytes are in or timeout_s has passed; returns what arrived (maybe fewer).
std::string read_exactly(int fd, std::size_t n, double timeout_s);
// The same with the chunks' receive stamps (for latency and pacing of one reply).
std::vector<TimedBytes> read_exactly_timed(int fd, std::size_t n, double timeout_s);
// Reads until the accumulated text ends in `terminator` (e.g. "\r\n") or timeout_s passes.
std::vector<TimedBytes> read_until_timed(int fd, const std::string& terminator, double timeout_s);

// Writes all bytes (EAGAIN-safe); returns CLOCK_REALTIME after the last byte was handed to
// the kernel, or a negative value on error.
double write_all(int fd, const void* data, std::size_t n);
double write_all(int fd, const std::vector<std::uint8_t>& bytes);
double write_all(int fd, const std::string& text);
// Drops whatever is waiting on the fd's input (tcflush TCIFLUSH, as drivers flush).
void flush_input(int fd);

// Helpers on timed chunks.
std::string joined(const std::vector<TimedBytes>& chunks);
std::size_t total_bytes(const std::vector<TimedBytes>& chunks);
// Seconds per byte on an 8N1 line (10 bit times).
inline double byte_time_s(int baud) { return 10.0 / static_cast<double>(baud); }

// The bytes as "2a 03 02 ..." (assertion messages).
std::string hex(const std::string& bytes);

}  // namespace lauv::test
