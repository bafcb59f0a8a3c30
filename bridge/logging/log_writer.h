// The thread that writes the run's logs, so that the real-time loop never waits on write(2):
// the loop formats lines into a LogFile's buffer and hands the buffer over; this thread writes
// it out (in the order handed over, can.log through its StampOrderWindow). Its own thread and
// not spdlog's async logger: the bytes stay exactly what the loop formatted (no pattern, no
// eol handling), a batch of lines is one queue entry and one write(2), a line's stamp can go
// with it for the reorder window, and the cap counts bytes, not messages.
//
// Bounded: the bytes staged and queued (not yet written) are capped (64 MiB by default);
// a line beyond the cap is dropped on the loop thread and counted (LogFile::lines_dropped,
// log_lines_dropped()). Write failures are recorded by this thread (log_write_failures()).
#pragma once

#include <atomic>
#include <climits>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "stamp_order_window.h"

namespace lauv::bridge {

// Every log write that failed in this process, in order: "cannot write FILE: REASON" (the
// first failure of each file; the runner reports new entries as events, on the status line,
// in summary.json and in its exit status). A copy: the writer thread adds to the list.
struct LogWriteFailure {
  std::string path;
  std::string message;  // "cannot write run/truth.csv: No space left on device"
};
std::vector<LogWriteFailure> log_write_failures();
void record_log_write_failure(const std::string& path, int error_number);

// Every log file that dropped lines because the writer's queue was full, in the order of the
// first drop, with how many lines it dropped so far.
struct LogLinesDropped {
  std::string path;
  std::uint64_t lines = 0;
};
std::vector<LogLinesDropped> log_lines_dropped();
void record_dropped_lines(const std::string& path, std::uint64_t lines);

// One file as the writer thread sees it. Created and owned by its LogFile; the descriptor and
// the window are touched by the writer thread only once the file is open.
// A traffic log's size bound for long soaks: past rotate_bytes, PATH becomes PATH.1 (PATH.1
// PATH.2, ... up to PATH.keep; the oldest goes) and a new PATH starts, between two batches of
// whole lines. 0: no bound.
struct LogRotation {
  std::uint64_t rotate_bytes = 0;
  int keep = 4;
};

struct LogOutput {
  std::string path;
  int fd = -1;
  LogRotation rotation;           // set before the first write
  std::uint64_t bytes_in_file = 0;  // writer thread: of the current PATH
  std::atomic<std::uint64_t> rotations{0};
  std::unique_ptr<StampOrderWindow> order;  // null: written as handed over
  std::atomic<bool> failed{false};
  std::atomic<std::uint64_t> bytes_lost{0};
  std::atomic<std::uint64_t> lines_out_of_order{0};
};

// Lines on their way to the writer. For an ordered file, every line's stamp and end in text.
struct LogBatch {
  // The stamp of a record written as soon as the writer takes it, ahead of the lines the
  // window still holds (a binary file's headers: LogFile::append_ahead).
  static constexpr std::int64_t kAheadOfOrder = INT64_MIN;
  struct StampedLine {
    std::int64_t stamp_us;
    std::size_t end;  // one past its '\n'
  };
  std::string text;
  std::vector<StampedLine> stamped;
};

class LogWriter {
 public:
  static constexpr std::size_t kDefaultQueueCapBytes = std::size_t{64} << 20;

  explicit LogWriter(std::size_t queue_cap_bytes = kDefaultQueueCapBytes);
  ~LogWriter();  // writes everything handed over, then joins the thread
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  // Takes room for n more bytes under the cap; false (nothing taken) if they do not fit.
  bool reserve(std::size_t n);
  // Queues batch (its bytes reserved) for out and leaves an empty buffer in its place.
  void hand_over(LogOutput& out, LogBatch& batch);
  // Queues the release of out's held lines (and, if close, closing its descriptor).
  void finish(LogOutput& out, bool close);
  // Blocks until everything queued before the call is written (or, failing, counted lost).
  void wait_until_written();

  std::size_t queue_cap_bytes() const { return queue_cap_bytes_; }
  std::size_t queued_bytes() const { return queued_bytes_.load(std::memory_order_relaxed); }

 private:
  enum class JobKind { kWrite, kRelease, kClose };
  struct Job {
    LogOutput* out;
    JobKind kind;
    LogBatch batch;
  };
  void enqueue(Job job);
  void run();
  void execute(Job& job);
  void write_out(LogOutput& out, const std::string& bytes);
  bool rotate(LogOutput& out);

  const std::size_t queue_cap_bytes_;
  std::atomic<std::size_t> queued_bytes_{0};
  std::mutex mutex_;
  std::condition_variable work_;
  std::condition_variable written_;
  std::deque<Job> jobs_;
  std::vector<LogBatch> spares_;  // written batches, their capacity kept for the loop
  std::uint64_t jobs_queued_ = 0;
  std::uint64_t jobs_done_ = 0;
  bool stopping_ = false;
  std::string ordered_scratch_;  // writer thread: an ordered batch's due lines
  std::thread thread_;
};

// The process's writer: every run log goes through it (started at the first use; its cap
// from LAUV_HIL_LOG_QUEUE_BYTES when set).
LogWriter& default_log_writer();

}  // namespace lauv::bridge
