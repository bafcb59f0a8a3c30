// The Keller's byte stream as its on-board driver makes sense of it after a fault: echoes of
// its requests, CRC-valid replies, exception frames and junk, and what arrived after each poll.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "run_logs.h"

namespace lauv::test {

inline const std::string kF48 = "\xFA\x30\x04\x43";
inline const std::string kP1 = "\xFA\x49\x01\xA1\xA7";
inline const std::string kTob1 = "\xFA\x49\x04\xA2\x67";
// F48's reply on the first F48 since power-on: class 5, group 20, firmware 10/20, STAT 0.
inline constexpr const char* kF48FirstReply = "fa 30 05 14 0a 14 0a 00 19 8a";

// What the driver recognises in the received bytes.
enum class KellerItem { kEcho, kF73, kF48Reply, kException, kJunk };

struct Recognised {
  KellerItem type = KellerItem::kJunk;
  std::string bytes;
  double t_first_s = 0, t_last_s = 0;
  std::string echo_of;  // kEcho: the request
};

// Scans the stream the way a driver resynchronises: an echo of a request, a CRC-valid F73 /
// F48 / exception frame, else a junk byte (runs of junk are one item).
std::vector<Recognised> recognise(const StampedStream& s);

struct Sent {
  double t_wall_s = 0;
  std::string request;
};

// One poll and what arrived between it and the next request.
struct PollView {
  const Sent* sent = nullptr;
  std::vector<const Recognised*> items;
  const Recognised* echo() const {  // the first echo of this poll's request
    for (const auto* r : items)
      if (r->type == KellerItem::kEcho && r->echo_of == sent->request) return r;
    return nullptr;
  }
  std::vector<const Recognised*> of(KellerItem type) const {
    std::vector<const Recognised*> v;
    for (const auto* r : items)
      if (r->type == type) v.push_back(r);
    return v;
  }
  std::size_t bytes() const {
    std::size_t n = 0;
    for (const auto* r : items) n += r->bytes.size();
    return n;
  }
  std::string all() const {
    std::string a;
    for (const auto* r : items) a += r->bytes;
    return a;
  }
  std::string junk() const {
    std::string j;
    for (const auto* r : items)
      if (r->type == KellerItem::kJunk) j += r->bytes;
    return j;
  }
};

std::vector<PollView> poll_views(const std::vector<Sent>& sent, const std::vector<Recognised>& items);

}  // namespace lauv::test
