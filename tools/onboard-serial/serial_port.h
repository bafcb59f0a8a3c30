// One serial line as an on-board driver opens it: the device node (a pty symlink from
// lauv-hil, or a real UART) in raw 8N1 at a given baud rate, non-blocking, read with poll().
// The clocks every client uses live here too: monotonic for timeouts, realtime for logs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace lauv::onboard_serial {

// A device that is missing, silent or answering nonsense: the message names the device.
class DeviceError : public std::runtime_error {
 public:
  DeviceError(const std::string& device, const std::string& what) : std::runtime_error(device + ": " + what) {}
};

double monotonic_now_s();
double wall_now_s();  // CLOCK_REALTIME, the clock of lauv-hil's truth.csv t_wall_s column
// Sleeps until monotonic_now_s() reaches t_s (an absolute deadline: no drift over many periods).
void sleep_until_monotonic_s(double t_s);

class SerialPort {
 public:
  SerialPort(std::string device_name, std::string path, int baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // Waits up to wait_s for the node to appear (the bridge may still be creating it).
  void open(double wait_s);
  void close();
  void reopen_at(int baud);  // close and open again, as DUNE does on its baud probe and resets
  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  const std::string& device_name() const { return device_name_; }
  const std::string& path() const { return path_; }

  void write_all(const std::vector<std::uint8_t>& bytes);
  void write_all(const std::string& text);
  // Whatever is there now, without waiting.
  std::vector<std::uint8_t> read_available();
  // Waits up to timeout_s for bytes, then returns what is there (maybe nothing).
  std::vector<std::uint8_t> read_some(double timeout_s);
  void flush_input();  // tcflush(TCIFLUSH): DUNE's "flush" before a request
  std::uint64_t bytes_in() const { return bytes_in_; }
  std::uint64_t bytes_out() const { return bytes_out_; }

 private:
  void configure();

  std::string device_name_;
  std::string path_;
  int baud_;
  int fd_ = -1;
  std::uint64_t bytes_in_ = 0;
  std::uint64_t bytes_out_ = 0;
};

void sleep_s(double seconds);

}  // namespace lauv::onboard_serial
