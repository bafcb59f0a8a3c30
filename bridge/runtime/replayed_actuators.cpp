#include "runtime/replayed_actuators.h"

#include <algorithm>

#include <fmt/format.h>

namespace lauv::bridge {

ReplayedActuators::ReplayedActuators(const can::Database& dbc, const std::vector<std::string>& nodes) {
  const auto named = [&](const char* node) { return std::find(nodes.begin(), nodes.end(), node) != nodes.end(); };
  if (named("MCU")) {
    thruster_status_ = dbc.find_message("MCU_ThrusterStatus");
    actual_rpm_ = thruster_status_ ? thruster_status_->find_signal("ActualRpm") : nullptr;
    if (actual_rpm_ == nullptr) thruster_status_ = nullptr;
  }
  if (named("SCU")) {
    fin_status_ = dbc.find_message("SCU_FinStatus");
    for (int i = 0; fin_status_ != nullptr; ++i) {
      const can::SignalDef* s = fin_status_->find_signal(fmt::format("Fin{}Actual", i));
      if (s == nullptr) break;
      fin_actual_.push_back(s);
    }
    if (fin_actual_.empty()) fin_status_ = nullptr;
  }
}

bool ReplayedActuators::apply(const can::CanFrame& frame, sim::ActuatorSetpoints& setpoints) const {
  if (frame.extended || frame.remote) return false;
  if (thruster_status_ != nullptr && frame.id == thruster_status_->id && frame.len >= thruster_status_->length) {
    setpoints.propeller_rpm = can::decode(*actual_rpm_, frame.data.data());
    return true;
  }
  if (fin_status_ != nullptr && frame.id == fin_status_->id && frame.len >= fin_status_->length) {
    for (std::size_t i = 0; i < fin_actual_.size() && i < setpoints.fin_angles_rad.size(); ++i)
      setpoints.fin_angles_rad[i] = can::decode(*fin_actual_[i], frame.data.data());
    return true;
  }
  return false;
}

}  // namespace lauv::bridge
