// A condition on the vehicle's state for fault triggers: "depth_m > 5", "pitch_deg < -20",
// "depth_m > 2 and speed_m_s > 1". Parsed once; evaluated every step without allocating.
#pragma once

#include <string>
#include <vector>

#include "vehicle_state.h"

namespace lauv::bridge {

class Condition {
 public:
  // Throws std::invalid_argument with a message naming the bad word.
  static Condition parse(const std::string& text);
  bool holds(const sim::VehicleState& s) const;
  const std::string& text() const { return text_; }
  // The quantities a condition (and a device fault's `field`) may name.
  static const std::vector<std::string>& variables();
  // Value of a named quantity (variables()) in SI units or degrees as its suffix says.
  static double value_of(int variable, const sim::VehicleState& s);
  static int variable_index(const std::string& name);  // -1 if unknown

 private:
  enum class Op { kLess, kLessEqual, kGreater, kGreaterEqual };
  struct Term {
    int variable;
    Op op;
    double threshold;
  };
  std::vector<Term> terms_;  // all must hold
  std::string text_;
};

}  // namespace lauv::bridge
