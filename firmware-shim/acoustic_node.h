// A twin that is heard acoustically by the other vehicles of a world (lauv-hil run --world):
// its address, where its transducer is, and the pings it delivered to them and hears from
// them. The bridge passes pings between vehicles through this interface only, whatever the
// device is (today the serial Micro-Modem).
#pragma once

#include <string>
#include <vector>

#include "vehicle_state.h"

namespace lauv::shim {

// A ping of this node reached another vehicle's node; the bridge hands it to that vehicle.
struct PingDelivery {
  std::string vehicle;          // the pinged vehicle (AcousticPeer::vehicle)
  int destination_address = 0;  // its address
  int source_address = 0;       // the pinging node
  double t_arrival_s = 0.0;     // the query's wavefront reaches its transducer
};

class AcousticNode {
 public:
  virtual ~AcousticNode() = default;
  virtual int address() const = 0;
  // Where the transducer is when the vehicle is in this state (its body offset from the CB).
  virtual sim::Vector3 transducer_ned_m(const sim::VehicleState& truth) const = 0;
  // Another vehicle's ping reached this node at t_s.
  virtual void hear_ping(int source_address, int destination_address, double t_s) = 0;
  // The pings this node delivered to other vehicles since the last call, in arrival order.
  virtual std::vector<PingDelivery> take_pings_delivered() = 0;
};

}  // namespace lauv::shim
