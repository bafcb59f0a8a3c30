// What a fault does while it is active: each kind's effect overrides the hooks it needs
// (on a link's frames or bytes, on what a device samples, on the physics); the rest pass
// everything through untouched. An effect is made per added fault and keeps that fault's
// state (a held frame, a frozen reading, the current it replaced).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "can_error_frame.h"

#include "fault_physics.h"
#include "fault_traffic.h"
#include "vehicle_state.h"

namespace lauv::bridge {

class FaultEngine;
struct FaultEntry;

// Whether a frame or chunk goes on to the next fault, or no further (dropped, held, or
// already put out by the fault).
enum class FaultPass { kOn, kStop };

// One CAN frame on its way through the faults, in the order they were added.
struct CanPass {
  FaultedFrame& current;
  const can::CanFrame& arrived;      // as it came in (what can_in marks)
  std::vector<FaultedFrame>& extra;  // copies that go after it (can_out)
  std::vector<FaultedFrame>& out;    // what goes, in order
};

// One chunk of bytes on a serial device's line.
struct SerialPass {
  const std::string& device;
  ByteChunk& chunk;
  std::vector<ByteChunk>& extra;  // copies that go after it (serial_out)
};

// What one device samples this step, being changed by the faults on it.
struct SampleView {
  const sim::VehicleState& truth;
  sim::VehicleState& view;
  bool& attitude_changed;  // the rotation is rebuilt from the Euler angles when set
  int field;               // Condition::variable_index(target.field), -1 for none
  double elapsed_s;        // since the fault's activation
};

struct FaultActivation {
  double t_s;
  const sim::VehicleState& truth;
  FaultPhysicsPort& physics;
};

class FaultEffect {
 public:
  virtual ~FaultEffect() = default;
  virtual void on_activate(FaultEntry& e, FaultEngine& engine, const FaultActivation& a) {
    (void)e, (void)engine, (void)a;
  }
  virtual void on_deactivate(FaultEntry& e, FaultEngine& engine) { (void)e, (void)engine; }
  // A one-shot fault is over as soon as it acted (a reboot without a duration).
  virtual bool done_when_activated(const FaultEntry& e) const {
    (void)e;
    return false;
  }

  virtual FaultPass can_out(FaultEntry& e, FaultEngine& engine, CanPass& pass) {
    (void)e, (void)engine, (void)pass;
    return FaultPass::kOn;
  }
  virtual FaultPass can_in(FaultEntry& e, FaultEngine& engine, CanPass& pass) {
    (void)e, (void)engine, (void)pass;
    return FaultPass::kOn;
  }
  // Frames the fault puts on the bus during [t0_s, t1_s).
  virtual void can_injections(FaultEntry& e, FaultEngine& engine, double t0_s, double t1_s, std::vector<FaultedFrame>& out) {
    (void)e, (void)engine, (void)t0_s, (void)t1_s, (void)out;
  }
  virtual FaultPass serial_out(FaultEntry& e, FaultEngine& engine, SerialPass& pass) {
    (void)e, (void)engine, (void)pass;
    return FaultPass::kOn;
  }
  virtual FaultPass serial_in(FaultEntry& e, FaultEngine& engine, SerialPass& pass) {
    (void)e, (void)engine, (void)pass;
    return FaultPass::kOn;
  }
  virtual void serial_injections(FaultEntry& e, FaultEngine& engine, const std::string& device, double t0_s, double t1_s,
                                 bool to_onboard, std::vector<ByteChunk>& out) {
    (void)e, (void)engine, (void)device, (void)t0_s, (void)t1_s, (void)to_onboard, (void)out;
  }
  // A transmission attempt of a frame of ours winning arbitration on the modelled bus: the
  // error it fails with, if any (bus_error).
  virtual std::optional<can::BusErrorType> can_bus_error(FaultEntry& e, FaultEngine& engine, const can::CanFrame& frame) {
    (void)e, (void)engine, (void)frame;
    return std::nullopt;
  }
  // Only for kinds whose row says `samples`.
  virtual void sample(FaultEntry& e, SampleView& s) { (void)e, (void)s; }
  virtual void physics(const FaultEntry& e, PhysicsFaultInputs& in, double t_s) const { (void)e, (void)in, (void)t_s; }
};

}  // namespace lauv::bridge
