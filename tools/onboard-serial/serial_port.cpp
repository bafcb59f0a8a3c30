#include "serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <thread>

#include <fmt/format.h>

namespace lauv::onboard_serial {

namespace {
double clock_s(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

speed_t termios_speed(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    default: throw std::invalid_argument(fmt::format("unsupported baud rate {}", baud));
  }
}
}  // namespace

double monotonic_now_s() { return clock_s(CLOCK_MONOTONIC); }
double wall_now_s() { return clock_s(CLOCK_REALTIME); }

void sleep_until_monotonic_s(double t_s) {
  if (t_s <= monotonic_now_s()) return;
  timespec ts{};
  const double whole = static_cast<double>(static_cast<long>(t_s));
  ts.tv_sec = static_cast<time_t>(whole);
  ts.tv_nsec = static_cast<long>((t_s - whole) * 1e9);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void sleep_s(double seconds) {
  if (seconds > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

SerialPort::SerialPort(std::string device_name, std::string path, int baud)
    : device_name_(std::move(device_name)), path_(std::move(path)), baud_(baud) {
  termios_speed(baud_);  // reject a bad rate before any I/O
}

SerialPort::~SerialPort() { close(); }

void SerialPort::open(double wait_s) {
  close();
  const double deadline_s = monotonic_now_s() + wait_s;
  for (;;) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd_ >= 0) break;
    const int error = errno;
    if (monotonic_now_s() >= deadline_s) {
      const bool missing = !std::filesystem::exists(path_);
      throw DeviceError(device_name_, fmt::format("cannot open {}: {}{}", path_, std::strerror(error),
                                                  missing ? " (no such device: is `lauv-hil run --set devices_on=serial` "
                                                            "running with this serial.tty_dir?)"
                                                          : ""));
    }
    sleep_s(0.05);
  }
  configure();
}

void SerialPort::configure() {
  termios t{};
  if (tcgetattr(fd_, &t) != 0)
    throw DeviceError(device_name_, fmt::format("{} is not a serial line: {}", path_, std::strerror(errno)));
  cfmakeraw(&t);  // 8 data bits, no parity, no echo, no line discipline
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS | PARENB);
  t.c_cflag |= CLOCAL | CREAD | CS8;
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  cfsetispeed(&t, termios_speed(baud_));
  cfsetospeed(&t, termios_speed(baud_));
  if (tcsetattr(fd_, TCSANOW, &t) != 0)
    throw DeviceError(device_name_, fmt::format("cannot configure {}: {}", path_, std::strerror(errno)));
}

void SerialPort::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void SerialPort::reopen_at(int baud) {
  termios_speed(baud);
  baud_ = baud;
  open(2.0);
}

void SerialPort::write_all(const std::vector<std::uint8_t>& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR)
      throw DeviceError(device_name_, fmt::format("write to {} failed: {}", path_, std::strerror(errno)));
    pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, 10);
  }
  bytes_out_ += bytes.size();
}

void SerialPort::write_all(const std::string& text) { write_all(std::vector<std::uint8_t>(text.begin(), text.end())); }

std::vector<std::uint8_t> SerialPort::read_available() {
  std::vector<std::uint8_t> out;
  std::uint8_t buffer[512];
  for (;;) {
    const ssize_t n = ::read(fd_, buffer, sizeof buffer);
    if (n > 0) {
      out.insert(out.end(), buffer, buffer + n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EIO)
      throw DeviceError(device_name_, fmt::format("read from {} failed: {}", path_, std::strerror(errno)));
    break;  // nothing more now (EIO: the other side of the pty is not open yet)
  }
  bytes_in_ += out.size();
  return out;
}

std::vector<std::uint8_t> SerialPort::read_some(double timeout_s) {
  pollfd p{fd_, POLLIN, 0};
  ::poll(&p, 1, static_cast<int>(std::max(0.0, timeout_s) * 1000.0 + 0.5));
  return read_available();
}

void SerialPort::flush_input() { tcflush(fd_, TCIFLUSH); }

}  // namespace lauv::onboard_serial
