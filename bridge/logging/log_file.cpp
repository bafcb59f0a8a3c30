#include "log_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace lauv::bridge {
namespace {

constexpr std::size_t kHandOverBytes = std::size_t{1} << 15;

// A FIFO (--pcap into a live tshark/Wireshark) blocks the open until a reader comes: say so
// rather than hang silently. A stop signal interrupts the wait (Asio's handler has no SA_RESTART).
int open_fifo_for_writing(const std::string& path) {
  int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0 && errno == ENXIO) {
    std::fprintf(stderr, "lauv-hil: waiting for a reader of the FIFO %s (e.g. tshark -i %s; SIGINT to give up)\n",
                 path.c_str(), path.c_str());
    fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0 && errno == EINTR) throw std::runtime_error("stopped while waiting for a reader of the FIFO " + path);
  }
  if (fd < 0) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  // The writer thread writes blocking; a reader that quits is EPIPE, a write error like any other.
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  return fd;
}

int open_log(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode)) return open_fifo_for_writing(path);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  return fd;
}

}  // namespace

LogFile::LogFile(const std::string& path, LogWriter& writer) : writer_(writer), out_(std::make_unique<LogOutput>()) {
  out_->path = path;
  out_->fd = open_log(path);
  staged_.text.reserve(std::size_t{1} << 16);
}

LogFile::LogFile(const std::string& path, std::int64_t reorder_window_us, LogWriter& writer) : LogFile(path, writer) {
  out_->order = std::make_unique<StampOrderWindow>(reorder_window_us);
}

LogFile::~LogFile() { close(); }

namespace {
LogRotation g_traffic_log_rotation;  // set once by the command, before any run log opens
}  // namespace

void set_traffic_log_rotation(const LogRotation& rotation) { g_traffic_log_rotation = rotation; }
const LogRotation& traffic_log_rotation() { return g_traffic_log_rotation; }

bool LogFile::admit(std::string_view text, std::uint64_t lines) {
  if (writer_.reserve(text.size())) return true;
  lines_dropped_ += lines;
  record_dropped_lines(out_->path, lines);
  return false;
}

void LogFile::append(std::string_view text) {
  if (out_->order != nullptr) throw std::logic_error(out_->path + " is written in stamp order: append_stamped only");
  if (closed_) out_->bytes_lost.fetch_add(text.size());
  if (closed_ || text.empty() ||
      !admit(text, static_cast<std::uint64_t>(std::max<std::ptrdiff_t>(1, std::count(text.begin(), text.end(), '\n')))))
    return;
  staged_.text.append(text);
  if (staged_.text.size() > kHandOverBytes) flush();
}

void LogFile::append_now(std::string_view text) {
  append(text);
  flush();
}

void LogFile::append_stamped(std::int64_t stamp_us, std::string_view line) {
  if (closed_) out_->bytes_lost.fetch_add(line.size());
  if (closed_ || line.empty() || !admit(line, 1)) return;
  staged_.text.append(line);
  staged_.stamped.push_back({stamp_us, staged_.text.size()});
  if (staged_.text.size() > kHandOverBytes) flush();
}

bool LogFile::append_ahead(std::string_view record) {
  if (out_->order == nullptr) throw std::logic_error(out_->path + " is not written in stamp order: append");
  if (closed_) out_->bytes_lost.fetch_add(record.size());
  if (closed_ || !admit(record, 1)) return false;
  staged_.text.append(record);
  staged_.stamped.push_back({LogBatch::kAheadOfOrder, staged_.text.size()});
  return true;
}

void LogFile::flush() {
  if (staged_.text.empty()) return;
  writer_.hand_over(*out_, staged_);
}

void LogFile::sync() {
  flush();
  if (out_->order != nullptr) writer_.finish(*out_, false);
  writer_.wait_until_written();
}

bool LogFile::close() {
  if (closed_) return !failed();
  flush();
  writer_.finish(*out_, true);
  writer_.wait_until_written();
  closed_ = true;
  return !failed();
}

void write_whole_file(const std::string& path, std::string_view text) {
  const int fd = open_log(path);
  int error_number = 0;
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0 && error_number == 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error_number = n < 0 ? errno : ENOSPC;
      break;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0 && errno != EINTR && error_number == 0) error_number = errno;  // NFS and the like report late
  if (error_number != 0) {
    record_log_write_failure(path, error_number);
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(error_number));
  }
}

}  // namespace lauv::bridge
