// StampOrderWindow: can.log's lines in stamp order within the window, late ones kept and counted.
#include <gtest/gtest.h>

#include <string>

#include "logging/stamp_order_window.h"

namespace lauv::bridge {
namespace {

std::string line(const std::string& name, std::int64_t stamp_us) { return name + "@" + std::to_string(stamp_us) + "\n"; }

TEST(StampOrderWindow, HoldsEachLineUntilTheNewestStampIsAWindowPastIt) {
  StampOrderWindow w(1000);
  std::string out;
  w.add(5000, line("tx", 5000), out);
  w.add(5400, line("tx", 5400), out);
  EXPECT_EQ(out, "");  // both within 1000 us of the newest
  EXPECT_EQ(w.held_lines(), 2u);
  w.add(6000, line("tx", 6000), out);  // watermark 5000: the first is due
  EXPECT_EQ(out, "tx@5000\n");
  w.add(7000, line("tx", 7000), out);
  EXPECT_EQ(out, "tx@5000\ntx@5400\ntx@6000\n");
  EXPECT_EQ(w.held_lines(), 1u);
  EXPECT_EQ(w.out_of_order(), 0u);
}

TEST(StampOrderWindow, AReceivedFrameLoggedAfterLaterSentOnesGoesInItsPlace) {
  // The 42-ms case of a demo run: a frame the kernel stamped at 100 ms reaches the log after
  // frames sent at 110-142 ms.
  StampOrderWindow w(1'000'000);
  std::string out;
  w.add(110'000, line("T", 110'000), out);
  w.add(142'000, line("T", 142'000), out);
  w.add(100'000, line("R", 100'000), out);
  w.add(142'000, line("R", 142'000), out);  // equal stamps: in the order they came
  w.release_all(out);
  EXPECT_EQ(out, "R@100000\nT@110000\nT@142000\nR@142000\n");
  EXPECT_EQ(w.held_lines(), 0u);
  EXPECT_EQ(w.out_of_order(), 0u);
}

TEST(StampOrderWindow, ALineLaterThanTheWindowIsWrittenAtOnceAndCounted) {
  StampOrderWindow w(1000);
  std::string out;
  w.add(10'000, line("a", 10'000), out);
  w.add(12'000, line("b", 12'000), out);  // a written (watermark 11000)
  ASSERT_EQ(out, "a@10000\n");
  w.add(10'500, line("c", 10'500), out);  // behind the watermark, not behind a@10000: written, in order
  EXPECT_EQ(out, "a@10000\nc@10500\n");
  EXPECT_EQ(w.out_of_order(), 0u);
  w.add(9'000, line("late", 9'000), out);  // before a line already written: cannot be put in its place
  EXPECT_EQ(out, "a@10000\nc@10500\nlate@9000\n");
  EXPECT_EQ(w.out_of_order(), 1u);
  w.release_all(out);
  EXPECT_EQ(out, "a@10000\nc@10500\nlate@9000\nb@12000\n");
}

TEST(StampOrderWindow, ShuffledLinesWithinTheWindowComeOutSorted) {
  // Every line at most the window behind the newest before it: the output never decreases.
  StampOrderWindow w(50);
  std::string out;
  std::int64_t newest = 0;
  std::uint32_t seed = 12345;
  int lines = 0;
  for (int i = 0; i < 2000; ++i) {
    seed = seed * 1664525u + 1013904223u;
    const std::int64_t stamp = std::max<std::int64_t>(0, newest + static_cast<std::int64_t>(seed % 71) - 50);  // -50..+20
    newest = std::max(newest, stamp);
    w.add(stamp, std::to_string(stamp) + "\n", out);
    ++lines;
  }
  w.release_all(out);
  EXPECT_EQ(w.out_of_order(), 0u);
  std::int64_t last = -1;
  int read = 0;
  for (std::size_t begin = 0; begin < out.size();) {
    const std::size_t end = out.find('\n', begin);
    const std::int64_t stamp = std::stoll(out.substr(begin, end - begin));
    EXPECT_GE(stamp, last) << "line " << read;
    last = stamp;
    ++read;
    begin = end + 1;
  }
  EXPECT_EQ(read, lines);
}

TEST(StampOrderWindow, AZeroWindowWritesAtOnce) {
  StampOrderWindow w(0);
  std::string out;
  w.add(3, "x\n", out);
  EXPECT_EQ(out, "x\n");
  EXPECT_EQ(w.held_lines(), 0u);
}

}  // namespace
}  // namespace lauv::bridge
