#include "log_writer.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "log_text.h"

namespace lauv::bridge {
namespace {

constexpr std::size_t kMaxSpareBatches = 64;
constexpr int kWriterNice = 10;
constexpr std::size_t kFreshBatchBytes = std::size_t{1} << 16;

struct Registry {
  std::mutex mutex;
  std::vector<LogWriteFailure> failures;
  std::vector<LogLinesDropped> dropped;
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

std::vector<LogWriteFailure> log_write_failures() {
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  return r.failures;
}

void record_log_write_failure(const std::string& path, int error_number) {
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  r.failures.push_back({path, "cannot write " + path + ": " + std::strerror(error_number)});
}

std::vector<LogLinesDropped> log_lines_dropped() {
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  return r.dropped;
}

void record_dropped_lines(const std::string& path, std::uint64_t lines) {
  Registry& r = registry();
  const std::lock_guard lock(r.mutex);
  for (auto& d : r.dropped) {
    if (d.path == path) {
      d.lines += lines;
      return;
    }
  }
  r.dropped.push_back({path, lines});
}

LogWriter::LogWriter(std::size_t queue_cap_bytes) : queue_cap_bytes_(queue_cap_bytes), thread_([this] { run(); }) {}

LogWriter::~LogWriter() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  work_.notify_one();
  thread_.join();
}

bool LogWriter::reserve(std::size_t n) {
  std::size_t queued = queued_bytes_.load(std::memory_order_relaxed);
  do {
    if (n > queue_cap_bytes_ || queued > queue_cap_bytes_ - n) return false;
  } while (!queued_bytes_.compare_exchange_weak(queued, queued + n, std::memory_order_relaxed));
  return true;
}

void LogWriter::enqueue(Job job) {
  bool was_idle = false;
  {
    const std::lock_guard lock(mutex_);
    was_idle = jobs_.empty();
    jobs_.push_back(std::move(job));
    ++jobs_queued_;
  }
  if (was_idle) work_.notify_one();  // else the writer is busy and takes it next
}

void LogWriter::hand_over(LogOutput& out, LogBatch& batch) {
  LogBatch next;
  bool was_idle = false;
  {
    const std::lock_guard lock(mutex_);
    was_idle = jobs_.empty();
    jobs_.push_back({&out, JobKind::kWrite, std::move(batch)});
    ++jobs_queued_;
    if (!spares_.empty()) {
      next = std::move(spares_.back());
      spares_.pop_back();
    }
  }
  if (was_idle) work_.notify_one();
  if (next.text.capacity() == 0) next.text.reserve(kFreshBatchBytes);
  batch = std::move(next);
}

void LogWriter::finish(LogOutput& out, bool close) { enqueue({&out, close ? JobKind::kClose : JobKind::kRelease, {}}); }

void LogWriter::wait_until_written() {
  std::unique_lock lock(mutex_);
  const std::uint64_t target = jobs_queued_;
  written_.wait(lock, [&] { return jobs_done_ >= target; });
}

void LogWriter::run() {
  // Below the loop: on a busy CPU the scheduler favours the real-time loop, the writer takes
  // what is left (its queue absorbs the wait). Best effort: a refusal changes nothing else.
  (void)::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), kWriterNice);
  std::unique_lock lock(mutex_);
  for (;;) {
    work_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
    if (jobs_.empty()) return;  // stopping, and everything written
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    lock.unlock();
    execute(job);
    const std::size_t bytes = job.batch.text.size();
    job.batch.text.clear();
    job.batch.stamped.clear();
    queued_bytes_.fetch_sub(bytes, std::memory_order_relaxed);
    lock.lock();
    if (job.kind == JobKind::kWrite && spares_.size() < kMaxSpareBatches) spares_.push_back(std::move(job.batch));
    ++jobs_done_;
    written_.notify_all();
  }
}

void LogWriter::execute(Job& job) {
  LogOutput& out = *job.out;
  switch (job.kind) {
    case JobKind::kWrite:
      if (out.order == nullptr || job.batch.stamped.empty()) {
        write_out(out, job.batch.text);
        return;
      }
      {
        ordered_scratch_.clear();
        const std::string_view text = job.batch.text;
        std::size_t begin = 0;
        for (const auto& line : job.batch.stamped) {
          const std::string_view record = text.substr(begin, line.end - begin);
          if (line.stamp_us == LogBatch::kAheadOfOrder) {
            ordered_scratch_.append(record);
          } else {
            out.order->add(line.stamp_us, record, ordered_scratch_);
          }
          begin = line.end;
        }
        out.lines_out_of_order.store(out.order->out_of_order(), std::memory_order_relaxed);
        write_out(out, ordered_scratch_);
      }
      return;
    case JobKind::kRelease:
    case JobKind::kClose:
      if (out.order != nullptr) {
        ordered_scratch_.clear();
        out.order->release_all(ordered_scratch_);
        write_out(out, ordered_scratch_);
      }
      if (job.kind == JobKind::kClose && out.fd >= 0) {
        // NFS and the like report a failed write only at close.
        if (::close(out.fd) != 0 && errno != EINTR && !out.failed.exchange(true)) record_log_write_failure(out.path, errno);
        out.fd = -1;
      }
      return;
  }
}

// Plain write(2) until all is out; the first failure of a file is recorded and the file
// writes nothing more (no gaps in the middle of a log), its bytes counted as lost.
void LogWriter::write_out(LogOutput& out, const std::string& bytes) {
  if (out.failed.load(std::memory_order_relaxed) || out.fd < 0) {
    out.bytes_lost.fetch_add(bytes.size(), std::memory_order_relaxed);
    return;
  }
  if (out.rotation.rotate_bytes > 0 && out.bytes_in_file > 0 && out.bytes_in_file + bytes.size() > out.rotation.rotate_bytes &&
      !rotate(out)) {
    out.bytes_lost.fetch_add(bytes.size(), std::memory_order_relaxed);
    return;
  }
  out.bytes_in_file += bytes.size();
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(out.fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error_number = n < 0 ? errno : ENOSPC;
      out.failed.store(true);
      record_log_write_failure(out.path, error_number);
      out.bytes_lost.fetch_add(left, std::memory_order_relaxed);
      return;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

// PATH -> PATH.1 -> ... -> PATH.keep (the oldest replaced), then a new PATH. A failure is the
// file's first write failure: recorded, and the file writes nothing more.
bool LogWriter::rotate(LogOutput& out) {
  const auto fail = [&out](int error_number) {
    out.fd = -1;
    out.failed.store(true);
    record_log_write_failure(out.path, error_number);
    return false;
  };
  if (::close(out.fd) != 0 && errno != EINTR) return fail(errno);
  out.fd = -1;
  for (int k = out.rotation.keep - 1; k >= 1; --k) {
    const std::string from = out.path + "." + std::to_string(k);
    if (::rename(from.c_str(), (out.path + "." + std::to_string(k + 1)).c_str()) != 0 && errno != ENOENT) return fail(errno);
  }
  if (::rename(out.path.c_str(), (out.path + ".1").c_str()) != 0) return fail(errno);
  out.fd = ::open(out.path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (out.fd < 0) return fail(errno);
  out.bytes_in_file = 0;
  out.rotations.fetch_add(1, std::memory_order_relaxed);
  return true;
}

// LAUV_HIL_LOG_QUEUE_BYTES: another cap (tests of the drop path, a bench with little memory).
std::size_t default_queue_cap_bytes() {
  const char* text = std::getenv("LAUV_HIL_LOG_QUEUE_BYTES");
  if (text == nullptr) return LogWriter::kDefaultQueueCapBytes;
  std::size_t bytes = 0;
  const std::string_view s(text);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), bytes);
  if (ec != std::errc() || end != s.data() + s.size() || bytes == 0) {
    std::fprintf(stderr, "lauv-hil: warning: LAUV_HIL_LOG_QUEUE_BYTES=%s is not a byte count >= 1: using %zu\n", log_text(s).c_str(),
                 LogWriter::kDefaultQueueCapBytes);
    return LogWriter::kDefaultQueueCapBytes;
  }
  return bytes;
}

LogWriter& default_log_writer() {
  // Never destroyed: a log file in another static object (a fuzz harness's, a test's) may
  // still close after the static destructors ran, and closing hands it to this writer. Every
  // close waits until its lines are written, so nothing is left in it at exit.
  static LogWriter* const writer = new LogWriter(default_queue_cap_bytes());
  return *writer;
}

}  // namespace lauv::bridge
