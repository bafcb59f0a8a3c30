#include "log_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace lauv::bridge {

LogFile::LogFile(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  buffer_.reserve(1 << 16);
}

LogFile::~LogFile() {
  flush();
  if (fd_ >= 0) ::close(fd_);
}

void LogFile::append(std::string_view text) {
  buffer_.append(text);
  if (buffer_.size() > (1 << 15)) flush();
}

void LogFile::append_now(std::string_view text) {
  buffer_.append(text);
  flush();
}

void LogFile::flush() {
  const char* p = buffer_.data();
  size_t left = buffer_.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      break;  // disk full or similar: nothing sensible to do in a logger but keep running
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  buffer_.clear();
}

}  // namespace lauv::bridge
