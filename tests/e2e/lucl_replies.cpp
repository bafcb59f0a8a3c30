#include "lucl_replies.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "pty_driver.h"

namespace lauv::test {

std::string as_string(const std::vector<std::uint8_t>& b) { return std::string(b.begin(), b.end()); }

std::vector<LuclFrame> lucl_frames(const StampedStream& s, std::string& problem) {
  std::vector<LuclFrame> out;
  std::size_t i = 0;
  const auto u = [&](std::size_t k) { return static_cast<std::uint8_t>(s.bytes[k]); };
  while (i < s.bytes.size()) {
    if (u(i) != 0x2A) {
      problem = fmt::format("byte {} is {:02x}, not a sync", i, u(i));
      return out;
    }
    if (i + 2 > s.bytes.size()) break;
    const std::size_t size = u(i + 1);
    if (size == 0 || size > 127) {
      problem = fmt::format("SIZE {} at byte {}", size, i);
      return out;
    }
    const std::size_t n = size + 3;
    if (i + n > s.bytes.size()) {
      // The capture ends where the test stopped reading: a frame still on the wire then is
      // cut by the test, not by the device (every earlier frame is whole, or this would have
      // failed at the next sync). Only a cut frame followed by more bytes is the device's.
      break;
    }
    std::uint8_t x = 0;
    for (std::size_t k = i; k + 1 < i + n; ++k) x = static_cast<std::uint8_t>(x ^ u(k));
    if (u(i + n - 1) != (x | 0x80)) {
      problem = fmt::format("bad checksum at byte {}", i);
      return out;
    }
    out.push_back({u(i + 2), s.bytes.substr(i + 3, size - 1), n, s.t[i], s.t[i + n - 1]});
    i += n;
  }
  return out;
}

LuclFrame lucl_exchange(int fd, const std::vector<std::uint8_t>& request, std::size_t reply_bytes, TimingStats& stats,
                        const std::string& what, double timeout_s) {
  const double t_request = write_all(fd, request);
  const auto chunks = read_exactly_timed(fd, reply_bytes, timeout_s);
  StampedStream s;
  s.add(chunks);
  std::string problem;
  const auto frames = lucl_frames(s, problem);
  EXPECT_TRUE(problem.empty()) << what << ": " << problem << " in " << hex(s.bytes);
  EXPECT_EQ(frames.size(), 1u) << what << ": " << hex(s.bytes);
  if (frames.size() != 1) return {};
  const ReplyTiming t = timing_of(t_request, chunks);
  stats.check_latency(t, what);
  stats.check_pacing(t, what);
  return frames.front();
}

}  // namespace lauv::test
