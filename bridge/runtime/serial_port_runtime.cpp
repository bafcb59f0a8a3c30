#include "serial_port_runtime.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "time/clock.h"
#include "timing/step_timing_recorder.h"

namespace lauv::bridge {

SerialPortRuntime::SerialPortRuntime(DeviceId device_id, std::unique_ptr<shim::SerialTwin> twin, std::unique_ptr<SerialLink> link, int baud,
                                     const std::string& traffic_log_path, RuntimeContext& context,
                                     const std::string& decoded_log_path)
    : id_(device_id), twin_(std::move(twin)), link_(std::move(link)), configured_baud_(baud > 0 ? baud : twin_->default_baud()),
      pacer_(configured_baud_), log_(traffic_log_path), context_(context) {
  twin_->set_setpoint_output(&context_.world.setpoint_output());
  twin_->set_output(this);
  // Decoded event lines: the twin reports what it understood and answered.
  if (!decoded_log_path.empty()) {
    decoded_log_ = std::make_unique<SerialDecodedLog>(decoded_log_path);
    decoded_log_->set_wall_clock([this] { return context_.clock.wall_now_s(); });
    twin_->set_decoded_sink(decoded_log_.get());
  }
}

std::optional<std::string> SerialPortRuntime::open() { return link_->open(); }

void SerialPortRuntime::start(bool quiet) {
  link_->start(
      [this](const std::uint8_t* data, std::size_t n) {
        // Input on arrival: buffered as the driver sent it, taken by the device now (within
        // the line's rate), its reply queued at now + the device's latency.
        const double t_s = context_.clock.now_s();  // one arrival time for the log and the device
        on_received(data, n, t_s);
        take_received(t_s);
        context_.world.deadlines_changed();
      },
      [this](SerialLinkEvent e, const std::string& detail) {
        context_.events.event(context_.clock.now_s(), twin_->name(), to_string(e), detail);
        // At once: bytes the new opener writes come after this (the link reports the open
        // first) and the device's replies to them must not be discarded with the old port's.
        if (e == SerialLinkEvent::kPeerOpened) twin_->on_port_reopened(context_.clock.now_s());
        if (e == SerialLinkEvent::kBaudChanged) {
          // The line now runs at the driver's speed (a mismatch with the device would garble it
          // on a real UART; the twin decides what it does about it). At once, as a reopen.
          const int baud = link_->line_baud();
          if (baud > 0) {
            pacer_.set_baud(baud);
            twin_->on_baud_changed(baud, context_.clock.now_s());
          }
        }
        if (e == SerialLinkEvent::kFlushed) pacer_.clear();  // what the driver flushed never arrives
      });
  if (!quiet) fmt::print(stderr, "lauv-hil: {} on {}\n", twin_->name(), link_->describe());
}

void SerialPortRuntime::on_received(const std::uint8_t* data, std::size_t n, double t_s) {
  const std::size_t room = kReceiveBufferBytes - receive_pending();
  const std::size_t kept = std::min(n, room);
  if (kept > 0) {
    // The traffic log holds what the device got; the overrun is counted (and an event marks its start).
    log_.record(t_s, context_.clock.wall_now_s(), true, data, kept);
    if (ingress_read_ > 0 && ingress_read_ == ingress_.size()) {
      ingress_.clear();
      ingress_read_ = 0;
    }
    ingress_.insert(ingress_.end(), data, data + kept);
    counters_.rx_buffer_max_bytes = std::max(counters_.rx_buffer_max_bytes, receive_pending());
    in_overrun_ = false;
  }
  if (kept < n) {
    counters_.rx_overrun_bytes += n - kept;
    if (!in_overrun_)
      context_.events.event(t_s, twin_->name(), "rx_overrun",
                            fmt::format("the device's {}-byte receive buffer is full: received bytes are lost (counted)",
                                        kReceiveBufferBytes));
    in_overrun_ = true;
  }
}

SerialPortCounters SerialPortRuntime::counters() const {
  SerialPortCounters c = counters_;
  c.tx_overflow_bytes = pacer_.counters().bytes_dropped;
  c.tx_overflow_blocks = pacer_.counters().blocks_dropped;
  c.tx_queue_max_bytes = pacer_.counters().max_queued_bytes;
  return c;
}

void SerialPortRuntime::begin_step(double /*t_s*/) {
  // The pty's opens, closes and speed changes (a link of its own reports them as they come).
  link_->poll();
}

void SerialPortRuntime::take_received(double t_s) {
  if (receive_pending() == 0) return;
  // The device takes what the line carries: a token bucket filled at the line's byte rate,
  // holding at most a 16550A's FIFO plus a step's worth (10 ms); a burst beyond that waits in
  // the receive buffer (next_deadline_s() says when the line has carried more).
  const double byte_s = pacer_.byte_time_s();
  const double cap = static_cast<double>(kReceiveFifoBytes) + (byte_s > 0.0 ? 0.01 / byte_s : kReceiveBufferBytes);
  if (last_rx_take_s_ < 0.0) {
    rx_tokens_ = cap;
  } else if (byte_s > 0.0) {
    rx_tokens_ = std::min(cap, rx_tokens_ + std::max(0.0, t_s - last_rx_take_s_) / byte_s);
  } else {
    rx_tokens_ = cap;
  }
  last_rx_take_s_ = t_s;
  const std::size_t n = std::min(static_cast<std::size_t>(rx_tokens_ + 1e-9), receive_pending());
  if (n == 0) return;
  rx_tokens_ -= static_cast<double>(n);
  // A command cannot act before the physics it is applied to (a late wake).
  shim::DeviceWorld world = context_.world.world_for(id_);
  const double t_effect_s = std::max(t_s, world.truth.time_s);
  const std::uint8_t* data = ingress_.data() + ingress_read_;
  if (context_.faults != nullptr) {
    fault_scratch_.clear();
    context_.faults->serial_in(to_string(id_), data, n, t_effect_s, fault_scratch_);
    for (auto& c : fault_scratch_) {
      if (c.t_s <= t_effect_s + 1e-9) {
        if (!c.bytes.empty()) twin_->receive(c.bytes.data(), c.bytes.size(), t_effect_s, world);
      } else {
        delayed_ingress_.push_back(std::move(c));
      }
    }
  } else {
    twin_->receive(data, n, t_effect_s, world);
  }
  context_.world.input_taken(t_effect_s);
  if (!first_request_seen_ && twin_->counters().requests > 0 && context_.faults != nullptr) {
    first_request_seen_ = true;
    context_.faults->notify("first_serial_request", t_effect_s);
  }
  ingress_read_ += n;
  if (receive_pending() > 0) ++counters_.rx_deferred_steps;
  if (ingress_read_ == ingress_.size()) {
    ingress_.clear();
    ingress_read_ = 0;
  } else if (ingress_read_ >= kReceiveBufferBytes) {
    ingress_.erase(ingress_.begin(), ingress_.begin() + static_cast<std::ptrdiff_t>(ingress_read_));
    ingress_read_ = 0;
  }
}

void SerialPortRuntime::after_step(double t_s, double dt_s) {
  faults_judge_until_s_ = t_s + dt_s;
  // The device's view every step, due or not: a noise fault draws once per view.
  shim::DeviceWorld world = context_.world.world_for(id_);
  if (twin_->next_deadline_s() < t_s + dt_s) twin_->advance(t_s, dt_s, world);
  if (FaultEngine* faults = context_.faults) {
    fault_scratch_.clear();
    faults->serial_injections(to_string(id_), t_s, t_s + dt_s, true, fault_scratch_);
    for (const auto& c : fault_scratch_) pacer_.push(c.bytes.data(), c.bytes.size(), c.t_s);
    faults->serial_injections(to_string(id_), t_s, t_s + dt_s, false, delayed_ingress_);
  }
}

// Bytes the line-rate budget left: taken when the line has carried a FIFO's worth more.
double SerialPortRuntime::next_rx_take_s() const {
  const double want = std::min<double>(static_cast<double>(receive_pending()), kReceiveFifoBytes);
  return last_rx_take_s_ + std::max(0.0, want - rx_tokens_) * pacer_.byte_time_s();
}

double SerialPortRuntime::next_deadline_s() const {
  double t = std::min(pacer_.next_write_s(kWriteChunkBytes), outbox_.next_time_s());
  for (const auto& c : delayed_ingress_) t = std::min(t, c.t_s);
  if (receive_pending() > 0) t = std::min(t, next_rx_take_s());
  return t;
}

bool SerialPortRuntime::run_due(double t_s) {
  bool did = false;
  if (!delayed_ingress_.empty()) {
    // Driver bytes a delay held back, and what faults put on the line towards the device.
    shim::DeviceWorld world = context_.world.world_for(id_);
    for (std::size_t i = 0; i < delayed_ingress_.size();) {
      if (delayed_ingress_[i].t_s <= t_s + 1e-9) {
        const ByteChunk c = std::move(delayed_ingress_[i]);
        delayed_ingress_.erase(delayed_ingress_.begin() + static_cast<std::ptrdiff_t>(i));
        const double t_effect_s = std::max(c.t_s, world.truth.time_s);
        if (!c.bytes.empty()) twin_->receive(c.bytes.data(), c.bytes.size(), t_effect_s, world);
        context_.world.input_taken(t_effect_s);
        did = true;
      } else {
        ++i;
      }
    }
  }
  if (receive_pending() > 0 && t_s >= next_rx_take_s() - 1e-9) {
    take_received(t_s);
    did = true;
  }
  if (outbox_.next_time_s() <= t_s && outbox_.next_time_s() < faults_judge_until_s_) {
    release_due(t_s);
    did = true;
  }
  if (const double due_s = pacer_.next_write_s(kWriteChunkBytes); due_s <= t_s) {
    // In real time t_s is the wall's virtual time now; fast mode writes
    // every byte at its nominal departure.
    context_.timing.record_serial_send(context_.clock.realtime() ? context_.clock.now_s() - due_s : 0.0);
    send_due(t_s);
    did = true;
  }
  return did;
}

void SerialPortRuntime::hold_for_driver(ByteChunk chunk) {
  if (chunk.bytes.size() > kDelayedHoldBytes - delayed_egress_bytes_) {
    counters_.delayed_dropped_bytes += chunk.bytes.size();
    return;
  }
  delayed_egress_bytes_ += chunk.bytes.size();
  outbox_.push(chunk.t_s, Outgoing{shim::SerialBlock{std::move(chunk.bytes), {}, false}, true});
}

void SerialPortRuntime::send(double t_send_s, shim::SerialBlock block) {
  if (block.bytes.empty()) return;
  outbox_.push(t_send_s, Outgoing{std::move(block), false});
}

std::size_t SerialPortRuntime::discard_unsent() {
  // The device's decisions go with its state; what a delay fault holds is on the line already.
  std::size_t lost_bytes = 0;
  shim::TimedQueue<Outgoing> kept;
  while (!outbox_.empty()) {
    auto [t_s, o] = outbox_.pop();
    if (o.judged) {
      kept.push(t_s, std::move(o));
    } else {
      lost_bytes += o.block.bytes.size();
    }
  }
  outbox_ = std::move(kept);
  return lost_bytes;
}

void SerialPortRuntime::release_due(double t_s) {
  while (outbox_.next_time_s() <= t_s && outbox_.next_time_s() < faults_judge_until_s_) {
    auto [t_send_s, o] = outbox_.pop();
    if (o.judged) {
      delayed_egress_bytes_ -= o.block.bytes.size();
      pacer_.push(o.block.bytes.data(), o.block.bytes.size(), t_send_s);
      continue;
    }
    if (decoded_log_ && !o.block.decoded.empty()) decoded_log_->decoded(t_send_s, false, o.block.decoded);
    if (o.block.line_echo) {
      pacer_.push(o.block.bytes.data(), o.block.bytes.size(), t_send_s);  // the transceiver's: no device fault applies
    } else {
      pass_faults(o.block.bytes, t_send_s);
    }
  }
}

void SerialPortRuntime::pass_faults(const std::vector<std::uint8_t>& bytes, double t_send_s) {
  FaultEngine* faults = context_.faults;
  if (faults == nullptr || !faults->any_active()) {
    pacer_.push(bytes.data(), bytes.size(), t_send_s);
    return;
  }
  // The device's block passes the faults as it leaves; what a delay holds waits in the
  // outbox, outside the transmit queue (a delay is the fault's, not the UART's).
  fault_scratch_.clear();
  faults->serial_out(to_string(id_), bytes.data(), bytes.size(), t_send_s, fault_scratch_);
  for (auto& c : fault_scratch_) {
    if (c.bytes.empty()) continue;
    if (c.t_s < faults_judge_until_s_) {
      pacer_.push(c.bytes.data(), c.bytes.size(), c.t_s);
    } else {
      hold_for_driver(std::move(c));
    }
  }
}

void SerialPortRuntime::send_due(double t_s) {
  // The traffic log's virtual time of what the device sends is when its first byte was due
  // (the device's own timing: arrival + latency for a reply); the wall stamp is the write's.
  const double nominal_s = pacer_.next_departure_s();
  egress_scratch_.clear();
  if (pacer_.pop_due(t_s, egress_scratch_) == 0) return;
  link_->write(egress_scratch_.data(), egress_scratch_.size());
  log_.record(std::min(nominal_s, t_s), context_.clock.wall_now_s(), false, egress_scratch_.data(), egress_scratch_.size());
}

void SerialPortRuntime::describe_devices(FaultRunInfo& info) {
  // By its registry id (serial/ahrs): fault targets resolve to these.
  const std::string& id = to_string(id_);
  info.serial_devices.push_back(id);
  // Asking is harmless: normal replies are restored at once.
  if (twin_->set_error_reply(std::nullopt)) info.error_reply_devices.push_back(id);
  info.serial_baud[id] = configured_baud_;
}

bool SerialPortRuntime::reset_device(DeviceId device, double t_s) {
  if (device != id_) return false;
  twin_->reset(t_s);
  return true;
}

std::optional<bool> SerialPortRuntime::set_error_reply(DeviceId device, std::optional<int> code) {
  if (device != id_) return std::nullopt;
  return twin_->set_error_reply(code);
}

void SerialPortRuntime::add_totals(StatusTotals& totals) const {
  const SerialPortCounters pc = counters();
  totals.serial_bytes_in += link_->counters().bytes_in;
  totals.serial_bytes_out += link_->counters().bytes_out;
  totals.serial_rx_lost_bytes += pc.rx_overrun_bytes;
  totals.serial_tx_lost_bytes += pc.tx_overflow_bytes + pc.delayed_dropped_bytes + link_->counters().bytes_dropped;
}

void SerialPortRuntime::devices_json(nlohmann::ordered_json& list) const {
  const auto& c = twin_->counters();
  // health: the one state machine of every twin; state: the bus's own word (answering once a request was valid).
  list.push_back({{"id", to_string(id_)},
                  {"bus", "serial"},
                  {"state", c.requests > 0 ? "answering" : "waiting"},
                  {"health", shim::to_string(twin_->health())},
                  {"link", link_->describe()},
                  {"name", twin_->name()},
                  {"requests", c.requests},
                  {"bad_requests", c.bad_requests}});
}

namespace {
void add_client_counters(nlohmann::ordered_json& j, const SerialLinkCounters& c) {
  j["clients_accepted"] = c.clients_accepted;
  j["clients_refused"] = c.clients_refused;
  j["client_errors"] = c.client_errors;
  j["accept_errors"] = c.accept_errors;
}
}  // namespace

void SerialPortRuntime::links_json(nlohmann::ordered_json& list) const {
  const auto& c = link_->counters();
  const SerialPortCounters pc = counters();
  list.push_back({{"name", twin_->name()},
                  {"link", link_->describe()},
                  {"bytes_in", c.bytes_in},
                  {"bytes_out", c.bytes_out},
                  {"bytes_dropped", c.bytes_dropped},
                  {"rx_overrun_bytes", pc.rx_overrun_bytes},
                  {"rx_deferred_steps", pc.rx_deferred_steps},
                  {"rx_buffer_max_bytes", pc.rx_buffer_max_bytes},
                  {"tx_overflow_bytes", pc.tx_overflow_bytes},
                  {"tx_overflow_blocks", pc.tx_overflow_blocks},
                  {"tx_queue_max_bytes", pc.tx_queue_max_bytes},
                  {"delayed_dropped_bytes", pc.delayed_dropped_bytes}});
  if (link_->counts_clients()) add_client_counters(list.back(), c);
}

void SerialPortRuntime::summary_json(nlohmann::ordered_json& j) const {
  const auto& tc = twin_->counters();
  const auto& lc = link_->counters();
  auto& sj = j["serial"][twin_->name()];
  sj = {{"link", link_->describe()},      {"bytes_in", lc.bytes_in},
        {"bytes_out", lc.bytes_out},         {"bytes_dropped", lc.bytes_dropped},
        {"requests", tc.requests},           {"bad_requests", tc.bad_requests},
        {"discarded_bytes", tc.discarded_bytes}};
  const SerialPortCounters pc = counters();
  sj["rx_overrun_bytes"] = pc.rx_overrun_bytes;
  sj["rx_deferred_steps"] = pc.rx_deferred_steps;
  sj["rx_buffer_max_bytes"] = pc.rx_buffer_max_bytes;
  sj["tx_overflow_bytes"] = pc.tx_overflow_bytes;
  sj["tx_overflow_blocks"] = pc.tx_overflow_blocks;
  sj["tx_queue_max_bytes"] = pc.tx_queue_max_bytes;
  sj["delayed_dropped_bytes"] = pc.delayed_dropped_bytes;
  if (link_->counts_clients()) add_client_counters(sj, lc);
}

}  // namespace lauv::bridge
