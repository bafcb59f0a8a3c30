// How a twin declares its parameters once (key, unit, range, meaning, default in the
// struct's initialiser): the bridge's config loader, its validation errors and
// `lauv-hil config --describe` all read the same declaration through a visitor.
#pragma once

#include <string>

namespace lauv::shim {

// A visitor has: number(key, double& value, min, max, unit, description)
//                flag(key, bool& value, description)
// Each params struct has `template <class Visitor> void visit(Visitor& v)`.

struct DeviceCommonParams {
  bool enabled = true;
  double boot_time_s = 1.0;         // heartbeat says Booting this long after power-on or reset
  double timer_jitter_s = 0.0002;   // +- uniform jitter of the MCU timer on every periodic frame
  double heartbeat_period_s = 1.0;

  template <class Visitor>
  void visit(Visitor& v) {
    v.flag("enabled", enabled, "the device is on the bus");
    v.number("boot_time_s", boot_time_s, 0.0, 60.0, "s", "boot phase after power-on or reset");
    v.number("timer_jitter_s", timer_jitter_s, 0.0, 0.01, "s", "+- jitter of each periodic frame around its nominal time");
    v.number("heartbeat_period_s", heartbeat_period_s, 0.1, 10.0, "s", "heartbeat period");
  }
};

}  // namespace lauv::shim
