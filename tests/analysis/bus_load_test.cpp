// Worst-case frame bits as canbusload counts them, and the load over the capture and in 1-s windows.
#include "analysis/bus_load.h"

#include <gtest/gtest.h>

#include <fmt/format.h>

namespace lauv::bridge::analysis {
namespace {

TEST(FrameBits, CanbusloadWorstCase) {
  EXPECT_EQ(worst_case_frame_bits(false, 0), 55u);
  EXPECT_EQ(worst_case_frame_bits(false, 1), 65u);
  EXPECT_EQ(worst_case_frame_bits(false, 8), 135u);
  EXPECT_EQ(worst_case_frame_bits(true, 0), 80u);
  EXPECT_EQ(worst_case_frame_bits(true, 8), 160u);
  for (std::uint8_t n = 0; n <= 8; ++n) {
    EXPECT_EQ(worst_case_frame_bits(false, n), 55u + 10u * n);
    EXPECT_EQ(worst_case_frame_bits(true, n), 80u + 10u * n);
  }
}

TEST(BusLoad, AverageAndBusiestSecond) {
  // vcan0: 8-byte standard frames at 100 Hz for 3 s (t = 0 .. 2.99 s), plus ten 8-byte
  // extended frames in the second window; vcan1: one empty standard frame.
  std::string text;
  for (int i = 0; i < 300; ++i) text += fmt::format("({}.{:06d}) vcan0 020#0011223344556677\n", i / 100, (i % 100) * 10000);
  for (int i = 0; i < 10; ++i) text += fmt::format("(1.{:06d}) vcan0 18FF0001#0011223344556677\n", 500000 + i * 1000);
  text += "(2.000000) vcan1 123#\n";
  Capture capture = parse_capture(text, "load.log");
  std::stable_sort(capture.frames.begin(), capture.frames.end(),
                   [](const CaptureFrame& a, const CaptureFrame& b) { return a.time_ns < b.time_ns; });
  const auto loads = compute_bus_load(capture, capture.frames, 500000);
  ASSERT_EQ(loads.size(), 2u);
  EXPECT_EQ(loads[0].interface, "vcan0");
  EXPECT_EQ(loads[0].frames, 310u);
  EXPECT_EQ(loads[0].bits, 300u * 135u + 10u * 160u);  // 42100
  EXPECT_DOUBLE_EQ(loads[0].duration_s, 2.99);
  EXPECT_DOUBLE_EQ(loads[0].average_load, 42100.0 / (500000.0 * 2.99));
  EXPECT_DOUBLE_EQ(loads[0].max_window_load, (100.0 * 135 + 10.0 * 160) / 500000.0);  // 3.02 %
  EXPECT_DOUBLE_EQ(loads[0].max_window_start_s, 1.0);
  EXPECT_EQ(loads[1].interface, "vcan1");
  EXPECT_EQ(loads[1].bits, 55u);
  EXPECT_DOUBLE_EQ(loads[1].max_window_load, 55.0 / 500000.0);
  EXPECT_DOUBLE_EQ(loads[1].max_window_start_s, 2.0);
}

TEST(BusLoad, ZeroBitrateIsRejected) {
  const Capture capture = parse_capture("(1.0) vcan0 020#00\n", "x.log");
  EXPECT_THROW(compute_bus_load(capture, capture.frames, 0), std::invalid_argument);
}

}  // namespace
}  // namespace lauv::bridge::analysis
