#include "fault_engine.h"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "devices/device_registry.h"

namespace lauv::bridge {

const char* to_string(FaultState s) {
  switch (s) {
    case FaultState::kArmed: return "armed";
    case FaultState::kActive: return "active";
    case FaultState::kFinished: return "finished";
    case FaultState::kCleared: return "cleared";
  }
  return "?";
}

FaultRefused::FaultRefused(const FaultSpec& spec, const std::string& why)
    : std::invalid_argument(fmt::format("{}: fault '{}': {}", to_string(spec.origin), spec.name, why)),
      detail_(fmt::format("fault '{}': {}", spec.name, why)) {}

FaultEngine::FaultEngine(const can::Database& dbc, std::uint64_t seed, FaultRunInfo run, shim::EventSink& events,
                         FaultMarkLog& marks)
    : dbc_(dbc), seed_(seed), run_(std::move(run)), events_(events), marks_(marks) {}

std::string FaultEngine::can_device_of_node(const std::string& node) const {
  for (std::size_t i = 0; i < run_.can_nodes.size(); ++i)
    if (run_.can_nodes[i] == node) return run_.can_devices[i];
  return node;
}

void FaultEngine::refuse(const FaultSpec& spec, const std::string& why) const { throw FaultRefused(spec, why); }

int FaultEngine::add(const FaultSpec& spec, double t_s) {
  const auto& t = spec.target;
  const FaultParams& params = *spec.params;
  // Names resolve to the device registry's ids among the devices this run wires: the full id
  // (serial/ahrs) or a short name (ahrs, MCU, micromodem) that matches exactly one of them.
  std::string device;
  if (!t.device.empty()) {
    std::vector<std::string> wired = run_.can_devices;
    wired.insert(wired.end(), run_.serial_devices.begin(), run_.serial_devices.end());
    try {
      device = resolve_device_name(t.device, wired);
    } catch (const std::invalid_argument& e) {
      refuse(spec, e.what());
    }
  }
  std::string link = t.link;
  if (!t.link.empty() && t.link != "can" && t.link != run_.can_interface) {
    try {
      link = resolve_serial_device_name(t.link, run_.serial_devices);
    } catch (const std::invalid_argument& e) {
      refuse(spec, fmt::format("{}{}", e.what(),
                               run_.can_interface.empty() ? "" : fmt::format("; the CAN link is 'can' or '{}'", run_.can_interface)));
    }
  }
  if (params.needs_can_bus() && run_.can_interface.empty())
    refuse(spec, fmt::format("{} needs a CAN bus and this run has none", to_string(spec.kind)));
  if (const auto why = params.refusal(spec, run_, device)) refuse(spec, *why);
  if (t.fin >= 0 && static_cast<std::size_t>(t.fin) >= run_.fin_count)
    refuse(spec, fmt::format("fin {} does not exist (the tail has {} fins, 0..{})", t.fin, run_.fin_count, run_.fin_count - 1));
  const std::string serial_device = !device.empty() ? device : link;
  const auto baud = run_.serial_baud.find(serial_device);
  if (const auto why = params.over_budget(
          LinkBudget{baud == run_.serial_baud.end() ? 0 : baud->second, run_.serial_buffer_bytes, run_.can_bitrate_bit_s}))
    refuse(spec, *why);
  Entry e;
  e.id = next_id_++;
  e.spec = spec;
  e.spec.target.device = device;
  e.spec.target.link = link;
  e.random = sim::Random(sim::derive_seed(seed_, fmt::format("fault-{}-{}", e.id, spec.name)));
  e.next_try_s = spec.trigger.after_event.empty() ? std::max(spec.trigger.at_s, t_s) : 0.0;
  e.effect = spec.kind->make_effect(e.spec);
  entries_.push_back(std::move(e));
  events_.event(t_s, "faults", "fault_added", describe(entries_.back()));
  return entries_.back().id;
}

const FaultEngine::Entry* FaultEngine::find(int id) const {
  for (const auto& e : entries_)
    if (e.id == id) return &e;
  return nullptr;
}

std::string FaultEngine::describe(const Entry& e) const {
  const auto& s = e.spec;
  std::string target;
  if (!s.target.link.empty()) target += " link=" + s.target.link;
  if (!s.target.device.empty()) target += " device=" + s.target.device;
  for (const auto& m : s.target.messages) target += " message=" + m;
  if (s.target.messages.empty())
    for (auto id : s.target.can_ids) target += fmt::format(" id=0x{:03X}", id);
  if (s.target.fin >= 0) target += fmt::format(" fin={}", s.target.fin);
  if (!s.target.field.empty()) target += " field=" + s.target.field;
  return fmt::format("{}:{} kind={}{}", e.id, s.name, to_string(s.kind), target);
}

bool FaultEngine::clear(int id, double t_s) {
  for (auto& e : entries_) {
    if (e.id != id) continue;
    if (e.state == FaultState::kActive) deactivate(e, t_s, "cleared");
    if (e.state != FaultState::kCleared) events_.event(t_s, "faults", "fault_cleared", describe(e));
    e.state = FaultState::kCleared;
    return true;
  }
  return false;
}

int FaultEngine::clear_all(double t_s) {
  int n = 0;
  for (auto& e : entries_)
    if (e.state == FaultState::kArmed || e.state == FaultState::kActive) n += clear(e.id, t_s) ? 1 : 0;
  return n;
}

void FaultEngine::notify(const std::string& event, double t_s) {
  if (events_seen_s_.count(event) == 0) events_seen_s_[event] = t_s;
}

const PhysicsFaultInputs& FaultEngine::update(double t_s, double wall_s, const sim::VehicleState& truth,
                                              const sim::VehicleSimulation& simulation) {
  t_now_s_ = t_s;
  wall_now_s_ = wall_s;
  FaultPhysicsPort physics(simulation);
  for (auto& e : entries_) {
    const auto& s = e.spec;
    if (e.state == FaultState::kActive && s.duration_s && t_s >= e.on_s + *s.duration_s - 1e-9) {
      deactivate(e, t_s, "duration");
      finish_or_rearm(e, t_s);
    }
    if (e.state != FaultState::kArmed) continue;
    bool fire = false;
    if (s.trigger.when) {
      const bool now = s.trigger.when->holds(truth);
      fire = now && !e.condition_was;
      e.condition_was = now;
    } else if (!s.trigger.after_event.empty()) {
      const auto seen = events_seen_s_.find(s.trigger.after_event);
      if (seen != events_seen_s_.end()) {
        if (e.activations == 0 && e.next_try_s == 0.0) e.next_try_s = seen->second + s.trigger.plus_s;
        fire = t_s >= e.next_try_s - 1e-9;
      }
    } else {
      fire = t_s >= e.next_try_s - 1e-9;
    }
    if (!fire) continue;
    if (s.chance < 1.0 && e.random.uniform() >= s.chance) {
      events_.event(t_s, "faults", "fault_skipped", describe(e) + fmt::format(" (chance {})", s.chance));
      e.on_s = t_s;
      ++e.activations;  // an attempt that did not happen still uses up one repeat
      finish_or_rearm(e, t_s);
      continue;
    }
    activate(e, t_s, truth, physics);
  }
  add_up_physics(t_s);
  return physics_inputs_;
}

void FaultEngine::activate(Entry& e, double t_s, const sim::VehicleState& truth, FaultPhysicsPort& physics) {
  e.state = FaultState::kActive;
  e.on_s = t_s;
  ++e.activations;
  ++active_count_;
  e.matched = 0;
  e.effect->on_activate(e, *this, FaultActivation{t_s, truth, physics});
  events_.event(t_s, "faults", "fault_on", describe(e) + fmt::format(" activation={}", e.activations));
  if (e.effect->done_when_activated(e)) done(e, t_s);
}

void FaultEngine::deactivate(Entry& e, double t_s, const char* why) {
  if (e.state != FaultState::kActive) return;
  e.state = FaultState::kFinished;
  --active_count_;
  e.effect->on_deactivate(e, *this);
  events_.event(t_s, "faults", "fault_off", describe(e) + fmt::format(" ({}, {} frames touched)", why, e.frames_touched));
}

void FaultEngine::done(Entry& e, double t_s) {
  deactivate(e, t_s, "done");
  finish_or_rearm(e, t_s);
}

void FaultEngine::finish_or_rearm(Entry& e, double t_s) {
  const int count = e.spec.repeat_count;
  if (count != 0 && e.activations >= count) {
    e.state = FaultState::kFinished;
    return;
  }
  e.state = FaultState::kArmed;
  if (e.spec.trigger.when) return;  // waits for the condition's next rising edge
  e.next_try_s = e.on_s + e.spec.repeat_every_s;
  if (e.next_try_s <= t_s) e.next_try_s = t_s + 1e-9;
}

void FaultEngine::add_up_physics(double t_s) {
  PhysicsFaultInputs inputs;
  inputs.actuators.fins.resize(run_.fin_count);
  for (const auto& e : entries_)
    if (e.state == FaultState::kActive) e.effect->physics(e, inputs, t_s);
  inputs.leak_N = std::min(inputs.leak_N, kMaxLeakWeight_N);
  physics_inputs_ = std::move(inputs);
}

std::vector<std::pair<std::string, std::optional<int>>> FaultEngine::take_error_reply_changes() {
  std::vector<std::pair<std::string, std::optional<int>>> out;
  out.swap(error_reply_changes_);
  return out;
}

std::vector<std::string> FaultEngine::take_reboots() {
  std::vector<std::string> out;
  out.swap(reboots_);
  return out;
}

}  // namespace lauv::bridge
