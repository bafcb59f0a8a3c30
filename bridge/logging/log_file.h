// An append-only log file written with plain write(2): every complete line reaches the
// kernel when it is written (or at flush()), so SIGTERM or a crash of anything else loses
// nothing already logged.
#pragma once

#include <string>
#include <string_view>

namespace lauv::bridge {

class LogFile {
 public:
  explicit LogFile(const std::string& path);  // throws with the path
  ~LogFile();
  LogFile(const LogFile&) = delete;
  LogFile& operator=(const LogFile&) = delete;

  // Buffered; written out by flush() or when the buffer is large.
  void append(std::string_view text);
  // Appends and writes at once.
  void append_now(std::string_view text);
  void flush();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::string buffer_;
};

}  // namespace lauv::bridge
