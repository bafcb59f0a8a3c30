// Worst-case response times of a CAN bus's periodic messages by schedulability analysis, as
// corrected by Davis, Burns, Bril and Lukkien ("Controller Area Network (CAN) schedulability
// analysis: refuted, revisited and revised", Real-Time Systems 35(3), 2007, eqs. 8-16): a
// message waits for the longest lower-priority frame already on the bus (blocking, B), for
// every higher-priority frame released meanwhile with its release jitter (interference), and
// in a busy period longer than its period for its own earlier instances too (every instance
// in the busy period is checked). Frames cost their worst-case stuffed length
// (worst_case_frame_bits). Deadlines are the periods.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace lauv::bridge::analysis {

struct CanPeriodicMessage {
  std::string name;
  std::uint32_t id = 0;
  bool extended = false;
  int data_bytes = 8;
  double period_s = 0.0;
  double jitter_s = 0.0;  // release jitter: latest minus earliest release after its nominal time
};

struct CanResponseBound {
  std::string name;
  std::uint32_t id = 0;
  double frame_time_s = 0.0;  // C: worst-case stuffed frame, intermission included
  double blocking_s = 0.0;    // B
  double busy_period_s = 0.0;
  int instances = 0;          // Q: of the message in its busy period
  double response_s = 0.0;    // R: release to the end of its frame, worst over the instances
  // R <= period. False: the iteration passed the deadline (R is where it stopped), or the bus
  // is loaded to 100 % or more at this priority (busy period and R infinite, Q 0).
  bool schedulable = false;
};

struct CanBusAnalysis {
  std::vector<CanResponseBound> messages;  // in priority order, highest first
  double utilisation = 0.0;                // sum of C / T
};

// Throws std::invalid_argument for a non-positive bit rate or period, or two messages with one ID.
CanBusAnalysis analyse_can_bus(std::vector<CanPeriodicMessage> messages, double bit_rate_bps);

}  // namespace lauv::bridge::analysis
