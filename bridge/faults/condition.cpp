#include "condition.h"

#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace lauv::bridge {

namespace {
constexpr double kDeg = 180.0 / std::numbers::pi;
}

const std::vector<std::string>& Condition::variables() {
  static const std::vector<std::string> names{"t_s",       "depth_m",   "x_m",       "y_m",     "roll_deg",
                                              "pitch_deg", "heading_deg", "u_m_s",   "v_m_s",   "w_m_s",
                                              "p_deg_s",   "q_deg_s",   "r_deg_s",   "speed_m_s"};
  return names;
}

int Condition::variable_index(const std::string& name) {
  const auto& v = variables();
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] == name) return static_cast<int>(i);
  return -1;
}

double Condition::value_of(int variable, const sim::VehicleState& s) {
  switch (variable) {
    case 0: return s.time_s;
    case 1: return s.position_ned_m.z();
    case 2: return s.position_ned_m.x();
    case 3: return s.position_ned_m.y();
    case 4: return s.euler.phi_rad * kDeg;
    case 5: return s.euler.theta_rad * kDeg;
    case 6: return s.euler.psi_rad * kDeg;
    case 7: return s.nu(0);
    case 8: return s.nu(1);
    case 9: return s.nu(2);
    case 10: return s.nu(3) * kDeg;
    case 11: return s.nu(4) * kDeg;
    case 12: return s.nu(5) * kDeg;
    case 13: return s.nu.head<3>().norm();
    default: return 0.0;
  }
}

Condition Condition::parse(const std::string& text) {
  Condition c;
  c.text_ = text;
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  if (words.empty()) throw std::invalid_argument("empty condition");
  std::size_t i = 0;
  while (true) {
    if (i + 3 > words.size())
      throw std::invalid_argument(fmt::format("condition '{}': expected VARIABLE OP NUMBER (e.g. depth_m > 5)", text));
    Term t{};
    t.variable = variable_index(words[i]);
    if (t.variable < 0) {
      std::string known;
      for (const auto& v : variables()) known += (known.empty() ? "" : ", ") + v;
      throw std::invalid_argument(fmt::format("condition '{}': unknown variable '{}' (known: {})", text, words[i], known));
    }
    const std::string& op = words[i + 1];
    if (op == "<") t.op = Op::kLess;
    else if (op == "<=") t.op = Op::kLessEqual;
    else if (op == ">") t.op = Op::kGreater;
    else if (op == ">=") t.op = Op::kGreaterEqual;
    else throw std::invalid_argument(fmt::format("condition '{}': unknown operator '{}' (use < <= > >=)", text, op));
    const std::string& number = words[i + 2];
    const auto r = std::from_chars(number.data(), number.data() + number.size(), t.threshold);
    if (r.ec != std::errc() || r.ptr != number.data() + number.size() || !std::isfinite(t.threshold))
      throw std::invalid_argument(fmt::format("condition '{}': '{}' is not a number", text, number));
    c.terms_.push_back(t);
    i += 3;
    if (i == words.size()) break;
    if (words[i] != "and") throw std::invalid_argument(fmt::format("condition '{}': expected 'and', found '{}'", text, words[i]));
    ++i;
  }
  return c;
}

bool Condition::holds(const sim::VehicleState& s) const {
  for (const Term& t : terms_) {
    const double v = value_of(t.variable, s);
    bool ok = false;
    switch (t.op) {
      case Op::kLess: ok = v < t.threshold; break;
      case Op::kLessEqual: ok = v <= t.threshold; break;
      case Op::kGreater: ok = v > t.threshold; break;
      case Op::kGreaterEqual: ok = v >= t.threshold; break;
    }
    if (!ok) return false;
  }
  return true;
}

}  // namespace lauv::bridge
