// A world's own logs (lauv-hil run --world): world.csv, every vehicle's truth at every step,
// and world-events.jsonl, what happens between vehicles (contacts, modem pings). Each vehicle's
// own logs stay in its folder (RunLogs).
#pragma once

#include <cstdint>
#include <string>

#include "logging/log_file.h"
#include "vehicle_state.h"

namespace lauv::bridge {

struct ContactRecord {
  double t_s = 0.0;
  std::string a, b;  // vehicle names; b is "seabed" for the seabed
  sim::Vector3 position_ned_m = sim::Vector3::Zero();
  double penetration_m = 0.0;
};

struct PingRecord {
  double t_arrival_s = 0.0;
  std::string from, to;  // vehicle names
  int source_address = 0, destination_address = 0;
};

class WorldLogs {
 public:
  explicit WorldLogs(const std::string& folder);  // creates folder/world.csv, folder/world-events.jsonl

  void vehicle_row(double t_s, const std::string& vehicle, const sim::VehicleState& s);
  void contact(const ContactRecord& contact);
  void modem_ping(const PingRecord& ping);

  void flush();
  void sync();

 private:
  LogFile csv_;
  LogFile events_;
};

}  // namespace lauv::bridge
