// An append-only run log. The loop thread formats lines into its buffer; flush() hands the
// buffer to the writer thread (LogWriter), which writes it with plain write(2), so the loop
// never waits on the disk. sync() (and close()) waits until everything handed over is
// written: at the end of a run, before summary.json, nothing received is lost. Created 0644
// (less what the umask takes), like every run log.
//
// A line that does not fit under the writer's cap of queued bytes is dropped and counted
// (lines_dropped(), log_lines_dropped()); never silently.
//
// A write that fails (disk full, I/O error) is never silent: the first failure of each file
// is recorded in log_write_failures() with the file and the reason, the file writes nothing
// more (no gaps in the middle of a log), and the bytes it could not write are counted.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "log_writer.h"

namespace lauv::bridge {

class LogFile {
 public:
  explicit LogFile(const std::string& path, LogWriter& writer = default_log_writer());  // throws with the path
  // A file written in stamp order through a StampOrderWindow of reorder_window_us; its lines
  // go in with append_stamped() only.
  LogFile(const std::string& path, std::int64_t reorder_window_us, LogWriter& writer = default_log_writer());
  ~LogFile();
  LogFile(const LogFile&) = delete;
  LogFile& operator=(const LogFile&) = delete;

  // Staged; handed over by flush() or when the buffer is large.
  void append(std::string_view text);
  // Appends and hands over at once.
  void append_now(std::string_view text);
  // One line (with its '\n') of an ordered file, with its stamp; a binary file's record
  // (its bytes need no '\n': a drop counts it as one line).
  void append_stamped(std::int64_t stamp_us, std::string_view line);
  // A record of an ordered file written as soon as the writer takes it, before the lines the
  // window still holds (a binary file's header). False (counted as a dropped line) when it
  // does not fit under the writer's cap.
  bool append_ahead(std::string_view record);
  // Hands what is staged to the writer thread (no system call but waking it).
  void flush();
  // Hands over, releases the reorder window and waits until all that is written.
  void sync();
  // Writes what is left and closes; false (and a recorded failure) if anything was lost.
  bool close();

  // Rotates the file past a size (log_writer.h): call before the first line.
  void rotate_at(const LogRotation& rotation) { out_->rotation = rotation; }
  std::uint64_t rotations() const { return out_->rotations.load(); }
  const std::string& path() const { return out_->path; }
  bool failed() const { return out_->failed.load(); }
  std::uint64_t bytes_lost() const { return out_->bytes_lost.load(); }
  std::uint64_t lines_dropped() const { return lines_dropped_; }
  // Ordered files: lines that came too late for the window (written, out of order).
  std::uint64_t lines_out_of_order() const { return out_->lines_out_of_order.load(); }

 private:
  bool admit(std::string_view text, std::uint64_t lines);

  LogWriter& writer_;
  std::unique_ptr<LogOutput> out_;  // a stable address for the writer thread
  LogBatch staged_;
  std::uint64_t lines_dropped_ = 0;
  bool closed_ = false;
};

// The bound of the traffic logs (can.log, serial-*.log, serial-*.decoded.log: what grows with
// the run's length), from `run --log-max-mb/--log-keep`; none by default.
void set_traffic_log_rotation(const LogRotation& rotation);
const LogRotation& traffic_log_rotation();

// A whole file at once (summary, timing reports), written by the calling thread: 0644 like
// the logs; throws std::runtime_error naming the file when it cannot be written completely
// (and records the failure in log_write_failures()).
void write_whole_file(const std::string& path, std::string_view text);

}  // namespace lauv::bridge
