// LogFile and its writer thread: the bytes exactly as appended, nothing lost at sync/close,
// the byte cap dropping and counting lines, write failures recorded from the writer thread,
// and can.log (RunLogs) in stamp order with candump's direction flag.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <fmt/format.h>

#include "logging/log_file.h"
#include "logging/run_logs.h"
#include "test_files.h"

namespace lauv::bridge {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) { return lauv::test::fresh_test_dir("lauv-log-file-" + name); }

using lauv::test::read_file;

TEST(LogFile, WritesExactlyTheBytesAppendedInOrder) {
  const std::string dir = fresh_dir("exact");
  LogWriter writer;
  LogFile file(dir + "/a.log", writer);
  std::string expected;
  for (int i = 0; i < 20000; ++i) {  // several hand-overs of 32 KiB
    const std::string text = fmt::format("line {} {}\n", i, std::string(static_cast<std::size_t>(i % 50), 'x'));
    if (i % 7 == 0) {
      file.append_now(text);
    } else {
      file.append(text);
    }
    expected += text;
    if (i % 1000 == 0) file.flush();
  }
  file.sync();  // everything handed over is written, the file still open
  EXPECT_EQ(read_file(dir + "/a.log"), expected);
  file.append("after sync\n");
  EXPECT_TRUE(file.close());
  EXPECT_EQ(read_file(dir + "/a.log"), expected + "after sync\n");
  EXPECT_EQ(file.lines_dropped(), 0u);
  EXPECT_EQ(writer.queued_bytes(), 0u);
}

TEST(LogFile, TwoFilesOnOneWriterEachGetTheirOwnLines) {
  const std::string dir = fresh_dir("two");
  LogWriter writer;
  LogFile a(dir + "/a.log", writer), b(dir + "/b.log", writer);
  for (int i = 0; i < 1000; ++i) {
    a.append(fmt::format("a{}\n", i));
    b.append_now(fmt::format("b{}\n", i));
  }
  a.sync();  // the writer is shared: b's lines handed over before are written too
  std::string expected_a, expected_b;
  for (int i = 0; i < 1000; ++i) {
    expected_a += fmt::format("a{}\n", i);
    expected_b += fmt::format("b{}\n", i);
  }
  EXPECT_EQ(read_file(dir + "/a.log"), expected_a);
  EXPECT_EQ(read_file(dir + "/b.log"), expected_b);
}

// The writer stuck on a pipe nobody reads: the queue fills to its cap, the lines beyond it
// are dropped and counted, and every line admitted reaches the reader, in order, once it reads.
TEST(LogFile, BeyondTheQueueCapLinesAreDroppedAndCounted) {
  const std::string dir = fresh_dir("cap");
  const std::string fifo = dir + "/stuck.log";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  constexpr std::size_t kCap = 64 * 1024;
  LogWriter writer(kCap);
  LogFile file(fifo, writer);
  ASSERT_EQ(::fcntl(reader, F_SETFL, 0), 0);  // blocking from here

  std::string admitted;
  std::uint64_t appended = 0;
  for (int i = 0; i < 20000; ++i) {  // ~1 MiB: far beyond the cap and the pipe's buffer
    const std::string text = fmt::format("{:08d} {}\n", i, std::string(40, 'y'));
    const std::uint64_t dropped_before = file.lines_dropped();
    file.append(text);
    ++appended;
    if (file.lines_dropped() == dropped_before) admitted += text;
    EXPECT_LE(writer.queued_bytes(), kCap);
  }
  file.flush();
  const std::uint64_t dropped = file.lines_dropped();
  EXPECT_GT(dropped, 0u);
  EXPECT_EQ(appended, dropped + static_cast<std::uint64_t>(std::count(admitted.begin(), admitted.end(), '\n')));
  bool listed = false;
  for (const auto& d : log_lines_dropped())
    if (d.path == fifo) {
      listed = true;
      EXPECT_EQ(d.lines, dropped);
    }
  EXPECT_TRUE(listed);

  std::string received;
  std::thread drain([&] {
    char buffer[4096];
    for (;;) {
      const ssize_t n = ::read(reader, buffer, sizeof buffer);
      if (n <= 0) break;  // EOF: the writer closed its end
      received.append(buffer, static_cast<std::size_t>(n));
    }
  });
  EXPECT_TRUE(file.close());
  drain.join();
  ::close(reader);
  EXPECT_EQ(received, admitted);
  EXPECT_EQ(writer.queued_bytes(), 0u);
}

TEST(LogFile, AWriteFailureOnTheWriterThreadIsRecordedOnceAndTheBytesCounted) {
  LogWriter writer;
  const std::size_t failures_before = log_write_failures().size();
  LogFile full("/dev/full", writer);
  full.append("one line\n");
  full.sync();
  EXPECT_TRUE(full.failed());
  full.append_now("two more\n");
  EXPECT_FALSE(full.close());
  EXPECT_EQ(full.bytes_lost(), 18u);
  const auto failures = log_write_failures();
  ASSERT_EQ(failures.size(), failures_before + 1);
  EXPECT_EQ(failures.back().path, "/dev/full");
  EXPECT_EQ(failures.back().message, "cannot write /dev/full: No space left on device");
}

TEST(LogFile, AnOrderedFileTakesStampedLinesOnly) {
  const std::string dir = fresh_dir("ordered-only");
  LogFile file(dir + "/can.log", 1000);
  EXPECT_THROW(file.append("x\n"), std::logic_error);
}

can::CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  can::CanFrame f{};
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), f.data.begin());
  return f;
}

TEST(RunLogs, CanLogIsInStampOrderWithTheDirectionFlag) {
  const std::string dir = fresh_dir("can-log");
  {
    RunLogs logs(dir);
    // Sent at 1.010 and 1.042 s; a frame the kernel stamped at 1.000 s is taken after them.
    logs.can_frame(1700000001.010, "vcan0", frame(0x101, {0xDE, 0xAD}), false, 0.0);
    logs.can_frame(1700000001.042, "vcan0", frame(0x102, {}), false, 0.0);
    logs.flush();
    logs.can_frame(1700000001.000, "vcan0", frame(0x010, {0x01, 0x02, 0x03}), true, 0.0);
    can::CanFrame extended = frame(0x1ABCDEF0, {0x00, 0x11});
    extended.extended = true;
    logs.can_frame(1700000001.042, "vcan0", extended, true, 0.0);
    can::CanFrame remote = frame(0x701, {});
    remote.remote = true;
    logs.can_frame(1700000001.9999999, "vcan0", remote, false, 0.0);  // rounds up to the next second
    logs.sync();
    EXPECT_EQ(read_file(dir + "/can.log"),
              "(1700000001.000000) vcan0 010#010203 R\n"
              "(1700000001.010000) vcan0 101#DEAD T\n"
              "(1700000001.042000) vcan0 102# T\n"
              "(1700000001.042000) vcan0 1ABCDEF0#0011 R\n"
              "(1700000002.000000) vcan0 701#R T\n");
    EXPECT_EQ(logs.can_file().lines_out_of_order(), 0u);
  }
}

}  // namespace
}  // namespace lauv::bridge
