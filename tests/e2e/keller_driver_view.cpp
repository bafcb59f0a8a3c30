#include "keller_driver_view.h"

#include "driver_protocols.h"
#include "serial_driver_checks.h"

namespace lauv::test {

std::vector<Recognised> recognise(const StampedStream& s) {
  std::vector<Recognised> out;
  const std::string& b = s.bytes;
  std::size_t i = 0;
  const auto add = [&](KellerItem type, std::size_t n, const std::string& echo_of = {}) {
    out.push_back({type, b.substr(i, n), s.t[i], s.t[i + n - 1], echo_of});
    i += n;
  };
  while (i < b.size()) {
    const std::size_t left = b.size() - i;
    bool matched = false;
    for (const std::string* request : {&kP1, &kTob1, &kF48})
      if (!matched && left >= request->size() && b.compare(i, request->size(), *request) == 0) {
        add(KellerItem::kEcho, request->size(), *request);
        matched = true;
      }
    if (matched) continue;
    if (left >= 9 && u8(b, i) == 0xFA && u8(b, i + 1) == 73 && keller_crc_ok(b.substr(i, 9))) {
      add(KellerItem::kF73, 9);
    } else if (left >= 10 && u8(b, i) == 0xFA && u8(b, i + 1) == 48 && keller_crc_ok(b.substr(i, 10))) {
      add(KellerItem::kF48Reply, 10);
    } else if (left >= 5 && u8(b, i) == 0xFA && (u8(b, i + 1) & 0x80) != 0 && keller_crc_ok(b.substr(i, 5))) {
      add(KellerItem::kException, 5);
    } else if (!out.empty() && out.back().type == KellerItem::kJunk && s.t[i] - out.back().t_last_s < 0.003) {
      out.back().bytes.push_back(b[i]);
      out.back().t_last_s = s.t[i];
      ++i;
    } else {
      add(KellerItem::kJunk, 1);
    }
  }
  return out;
}

std::vector<PollView> poll_views(const std::vector<Sent>& sent, const std::vector<Recognised>& items) {
  std::vector<PollView> out;
  for (std::size_t k = 0; k < sent.size(); ++k) {
    PollView v;
    v.sent = &sent[k];
    const double until = k + 1 < sent.size() ? sent[k + 1].t_wall_s : 1e300;
    for (const auto& r : items)
      if (r.t_first_s >= sent[k].t_wall_s && r.t_first_s < until) v.items.push_back(&r);
    out.push_back(v);
  }
  return out;
}

}  // namespace lauv::test
