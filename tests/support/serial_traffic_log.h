// Reads a run's serial-<device>.log (bridge/logging/serial_traffic_log.h): one line per block
// of bytes, `t_sim t_wall D>dev|dev>D nbytes hex |ascii|`. Tests judge rates, periods and
// latencies on the daemon's own t_sim stamps here, not on a loaded test process's receive times.
#pragma once

#include <string>
#include <vector>

namespace lauv::test {

struct SerialLogBlock {
  double t_sim_s = 0.0;   // virtual time: when a request was taken in, when a reply's bytes left
  double t_wall_s = 0.0;
  bool from_device = false;  // dev>D (the twin) or D>dev (the driver)
  std::string bytes;
};

// Every block in file order; throws std::runtime_error naming the file and line of a bad line.
std::vector<SerialLogBlock> load_serial_log(const std::string& path);

// The blocks' bytes in one direction, each byte stamped with its block's t_sim.
struct SimStampedBytes {
  std::string bytes;
  std::vector<double> t_sim_s;
};
SimStampedBytes serial_stream(const std::vector<SerialLogBlock>& blocks, bool from_device);

}  // namespace lauv::test
