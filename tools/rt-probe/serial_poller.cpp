#include "serial_poller.h"

#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "gx3_client.h"
#include "sample_stats.h"
#include "serial_port.h"

namespace lauv::rt_probe {
namespace {

using onboard_serial::monotonic_now_s;

// One reply as it arrived.
struct Reply {
  std::vector<std::uint8_t> bytes;
  double first_byte_s = 0.0;  // monotonic, when poll() said the first bytes were there
  double last_byte_s = 0.0;
};

// Reads until n bytes are in or the deadline passes; each chunk stamped as it becomes readable.
Reply read_reply(int fd, std::size_t n, double deadline_s) {
  Reply r;
  while (r.bytes.size() < n) {
    const double left_s = deadline_s - monotonic_now_s();
    if (left_s <= 0) break;
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(left_s * 1000.0) + 1);
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    const double t = monotonic_now_s();
    std::uint8_t buf[256];
    const ssize_t got = ::read(fd, buf, std::min(sizeof buf, n - r.bytes.size()));
    if (got <= 0) {
      if (got < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      if (got < 0) throw std::runtime_error(fmt::format("read: {}", std::strerror(errno)));
      continue;  // pty hang-up between bridge writes: try again until the deadline
    }
    if (r.bytes.empty()) r.first_byte_s = t;
    r.last_byte_s = t;
    r.bytes.insert(r.bytes.end(), buf, buf + got);
  }
  return r;
}

bool whole_cc_reply(const Reply& r) {
  return r.bytes.size() == onboard_serial::kGx3CcReplyBytes && r.bytes.front() == 0xCC &&
         onboard_serial::gx3_checksum_ok(r.bytes);
}

}  // namespace

nlohmann::ordered_json run_serial_poller(const SerialPollSettings& s) {
  onboard_serial::SerialPort port("ahrs", s.tty, s.baud);
  port.open(s.boot_timeout_s);
  const int fd = port.fd();
  const std::vector<std::uint8_t> poll_cc{0xCC};
  constexpr std::size_t kReplyBytes = onboard_serial::kGx3CcReplyBytes;

  // The fact that the twin is up: a whole CC reply (it ignores requests while it boots).
  const double boot_deadline_s = monotonic_now_s() + s.boot_timeout_s;
  bool answered = false;
  while (!answered && monotonic_now_s() < boot_deadline_s) {
    port.flush_input();
    port.write_all(poll_cc);
    answered = whole_cc_reply(read_reply(fd, kReplyBytes, monotonic_now_s() + 0.1));
  }
  if (!answered) throw std::runtime_error(fmt::format("{}: no whole CC reply within {} s", s.tty, s.boot_timeout_s));
  onboard_serial::sleep_until_monotonic_s(monotonic_now_s() + 0.05);  // let a late tail of that reply arrive, then drop it
  port.flush_input();

  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> phase(0.0, s.phase_spread_s);
  const double period_s = 1.0 / s.rate_hz;
  const double wire_s = static_cast<double>(kReplyBytes) * 10.0 / s.baud;
  SampleStats first_byte_minus_device, whole_reply, spread;
  int sent = 0, answered_polls = 0, timeouts = 0, bad = 0, skipped = 0;
  double busy_until_s = 0.0;  // when the last reply finished (a poll never overlaps it)
  const double t0 = monotonic_now_s() + 0.02;
  const auto periods = static_cast<long>(s.duration_s * s.rate_hz);
  for (long k = 0; k < periods; ++k) {
    const double t_poll = t0 + static_cast<double>(k) * period_s + phase(rng);
    if (busy_until_s > t_poll) {
      ++skipped;
      continue;
    }
    onboard_serial::sleep_until_monotonic_s(t_poll);
    port.write_all(poll_cc);
    const double t_written = monotonic_now_s();
    ++sent;
    const Reply r = read_reply(fd, kReplyBytes, t_written + s.reply_timeout_s);
    busy_until_s = monotonic_now_s();
    if (r.bytes.size() < kReplyBytes) {
      ++timeouts;
      port.flush_input();
      continue;
    }
    if (!whole_cc_reply(r)) {
      ++bad;
      continue;
    }
    ++answered_polls;
    first_byte_minus_device.add_s(r.first_byte_s - t_written - s.device_latency_s);
    whole_reply.add_s(r.last_byte_s - t_written);
    spread.add_s((r.last_byte_s - r.first_byte_s) - wire_s);
  }
  const double wall_s = monotonic_now_s() - t0;

  nlohmann::ordered_json j;
  j["tty"] = s.tty;
  j["baud"] = s.baud;
  j["rate_hz_asked"] = s.rate_hz;
  j["phase_spread_s"] = s.phase_spread_s;
  j["device_latency_s"] = s.device_latency_s;
  j["seed"] = s.seed;
  j["wall_s"] = wall_s;
  j["periods"] = periods;
  j["polls_sent"] = sent;
  j["polls_answered"] = answered_polls;
  j["polls_skipped_reply_pending"] = skipped;
  j["polls_timed_out"] = timeouts;
  j["replies_bad"] = bad;
  j["answered_rate_hz"] = wall_s > 0 ? answered_polls / wall_s : 0.0;
  j["first_byte_minus_device_latency"] = first_byte_minus_device.summary();
  j["whole_reply_latency"] = whole_reply.summary();
  j["reply_span_minus_wire"] = spread.summary();
  return j;
}

}  // namespace lauv::rt_probe
