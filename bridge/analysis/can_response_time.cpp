#include "analysis/can_response_time.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "analysis/bus_load.h"
#include "frame_bits.h"

namespace lauv::bridge::analysis {

namespace {

// Priority: the data frame's arbitration field on the wire (can::arbitration_key).
std::uint64_t priority_key(const CanPeriodicMessage& m) {
  can::CanFrame f;
  f.id = m.id;
  f.extended = m.extended;
  return can::arbitration_key(f);
}

// ceil() with a tolerance: x a whole number give or take rounding is that number.
double ceil_of(double x) { return std::ceil(x - 1e-9); }

}  // namespace

CanBusAnalysis analyse_can_bus(std::vector<CanPeriodicMessage> messages, double bit_rate_bps) {
  if (!(bit_rate_bps > 0.0)) throw std::invalid_argument("the bit rate must be above 0");
  std::sort(messages.begin(), messages.end(),
            [](const auto& a, const auto& b) { return priority_key(a) < priority_key(b); });
  const double tau_bit_s = 1.0 / bit_rate_bps;
  std::vector<double> c(messages.size());
  CanBusAnalysis out;
  for (std::size_t i = 0; i < messages.size(); ++i) {
    const auto& m = messages[i];
    if (!(m.period_s > 0.0)) throw std::invalid_argument(fmt::format("{}: a periodic message needs a period above 0", m.name));
    if (i > 0 && priority_key(m) == priority_key(messages[i - 1]))
      throw std::invalid_argument(fmt::format("{} and {} have one ID", messages[i - 1].name, m.name));
    c[i] = worst_case_frame_bits(m.extended, static_cast<std::uint8_t>(std::clamp(m.data_bytes, 0, 8))) * tau_bit_s;
    out.utilisation += c[i] / m.period_s;
  }
  for (std::size_t i = 0; i < messages.size(); ++i) {
    const auto& m = messages[i];
    CanResponseBound r;
    r.name = m.name;
    r.id = m.id;
    r.frame_time_s = c[i];
    for (std::size_t k = i + 1; k < messages.size(); ++k) r.blocking_s = std::max(r.blocking_s, c[k]);
    // At or above full load at this priority level the busy period never ends.
    double level_utilisation = 0.0;
    for (std::size_t k = 0; k <= i; ++k) level_utilisation += c[k] / messages[k].period_s;
    if (level_utilisation >= 1.0 - 1e-12) {
      r.busy_period_s = r.response_s = std::numeric_limits<double>::infinity();
      out.messages.push_back(r);
      continue;
    }
    // A horizon for the iterations: far past any deadline the set could meet.
    const double give_up_s = 1000.0 * m.period_s + 10.0;
    // The busy period at priority m (eq. 12): ends when the bus has caught up with m's level.
    double t = c[i];
    for (;;) {
      double next = r.blocking_s;
      for (std::size_t k = 0; k <= i; ++k) next += ceil_of((t + messages[k].jitter_s) / messages[k].period_s) * c[k];
      if (next <= t + 1e-15 || next > give_up_s) {
        t = next;
        break;
      }
      t = next;
    }
    r.busy_period_s = t;
    r.instances = static_cast<int>(ceil_of((t + m.jitter_s) / m.period_s));
    r.schedulable = t <= give_up_s;
    // Every instance q in the busy period (eqs. 14-16): its queueing delay w and response.
    for (int q = 0; q < std::max(1, r.instances); ++q) {
      double w = r.blocking_s + q * c[i];
      for (;;) {
        double next = r.blocking_s + q * c[i];
        for (std::size_t k = 0; k < i; ++k)
          next += ceil_of((w + messages[k].jitter_s + tau_bit_s) / messages[k].period_s) * c[k];
        if (next <= w + 1e-15) break;
        w = next;
        if (m.jitter_s + w - q * m.period_s + c[i] > m.period_s) break;  // past the deadline: no need to go on
      }
      r.response_s = std::max(r.response_s, m.jitter_s + w - q * m.period_s + c[i]);
    }
    r.schedulable = r.schedulable && r.response_s <= m.period_s + 1e-12;
    out.messages.push_back(r);
  }
  return out;
}

}  // namespace lauv::bridge::analysis
