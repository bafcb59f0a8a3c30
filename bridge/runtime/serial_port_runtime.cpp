#include "serial_port_runtime.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "devices/device_registry.h"
#include "time/pacer.h"

namespace lauv::bridge {

SerialPortRuntime::SerialPortRuntime(std::unique_ptr<shim::SerialTwin> twin, std::unique_ptr<SerialLink> link, int baud,
                                     const std::string& traffic_log_path, shim::EventSink& events,
                                     const std::string& decoded_log_path)
    : twin_(std::move(twin)), link_(std::move(link)), configured_baud_(baud > 0 ? baud : twin_->default_baud()),
      pacer_(configured_baud_),
      log_(traffic_log_path), events_(events) {
  // Decoded event lines (issue 4): the twin reports what it understood and answered.
  if (!decoded_log_path.empty()) {
    decoded_log_ = std::make_unique<SerialDecodedLog>(decoded_log_path);
    twin_->set_decoded_sink(decoded_log_.get());
  }
}

void SerialPortRuntime::set_wall_clock(std::function<double()> wall_clock) {
  wall_clock_ = wall_clock;
  if (decoded_log_) decoded_log_->set_wall_clock(std::move(wall_clock));
}

std::optional<std::string> SerialPortRuntime::open() { return link_->open(); }

void SerialPortRuntime::start(double* sim_time_s) {
  sim_time_s_ = sim_time_s;
  link_->start([this](const std::uint8_t* data, std::size_t n) { on_received(data, n); },
               [this](SerialLinkEvent e, const std::string& detail) {
                 events_.event(*sim_time_s_, twin_->name(), to_string(e), detail);
                 if (e == SerialLinkEvent::kPeerOpened) reopened_ = true;
                 if (e == SerialLinkEvent::kBaudChanged) changed_baud_ = std::atoi(detail.c_str());
                 if (e == SerialLinkEvent::kFlushed) pacer_.clear();  // what the driver flushed never arrives
               });
}

void SerialPortRuntime::on_received(const std::uint8_t* data, std::size_t n) {
  const std::size_t room = kReceiveBufferBytes - receive_pending();
  const std::size_t kept = std::min(n, room);
  if (kept > 0) {
    // The traffic log holds what the device got; the overrun is counted (and an event marks its start).
    log_.record(sim_time_s_ ? *sim_time_s_ : 0.0, wall_clock_ ? wall_clock_() : Pacer::realtime_now_s(), true, data, kept);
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
      events_.event(sim_time_s_ ? *sim_time_s_ : 0.0, twin_->name(), "rx_overrun",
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

void SerialPortRuntime::before_step(double t_s, shim::DeviceWorld& world) {
  link_->poll();
  if (reopened_) {
    reopened_ = false;
    twin_->on_port_reopened(t_s);
  }
  if (changed_baud_ > 0) {
    // The line now runs at the driver's speed (a mismatch with the device would garble it
    // on a real UART; the twin decides what it does about it).
    pacer_.set_baud(changed_baud_);
    twin_->on_baud_changed(changed_baud_, t_s);
    changed_baud_ = 0;
  }
  if (faults_ != nullptr) {
    // Driver bytes a delay held back, and what faults put on the line towards the device.
    for (std::size_t i = 0; i < delayed_ingress_.size();) {
      if (delayed_ingress_[i].t_s <= t_s + 1e-9) {
        const auto& c = delayed_ingress_[i];
        if (!c.bytes.empty()) twin_->receive(c.bytes.data(), c.bytes.size(), t_s, world);
        delayed_ingress_.erase(delayed_ingress_.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
  }
  // The device takes what the line carried since the last step (plus a FIFO's worth); a
  // burst beyond that waits in the receive buffer for the next steps.
  const double elapsed_s = last_rx_step_s_ < 0.0 ? 0.0 : std::clamp(t_s - last_rx_step_s_, 0.0, 1.0);
  last_rx_step_s_ = t_s;
  const double byte_s = pacer_.byte_time_s();
  const std::size_t budget =
      kReceiveFifoBytes + (byte_s > 0.0 ? static_cast<std::size_t>(std::ceil(elapsed_s / byte_s)) : kReceiveBufferBytes);
  const std::size_t n = std::min(budget, receive_pending());
  if (n > 0) {
    const std::uint8_t* data = ingress_.data() + ingress_read_;
    if (faults_ != nullptr) {
      fault_scratch_.clear();
      faults_->serial_in(serial_device_id(*twin_), data, n, t_s, fault_scratch_);
      for (auto& c : fault_scratch_) {
        if (c.t_s <= t_s + 1e-9) {
          if (!c.bytes.empty()) twin_->receive(c.bytes.data(), c.bytes.size(), t_s, world);
        } else {
          delayed_ingress_.push_back(std::move(c));
        }
      }
    } else {
      twin_->receive(data, n, t_s, world);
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
}

void SerialPortRuntime::after_step(double t_s, double dt_s, shim::DeviceWorld& world) {
  horizon_s_ = t_s + dt_s;
  // Chunks a delay fault held whose time comes before the next step join the line's queue.
  while (!delayed_egress_.empty() && delayed_egress_.begin()->first < horizon_s_) {
    const auto first = delayed_egress_.begin();
    delayed_egress_bytes_ -= first->second.size();
    pacer_.push(first->second.data(), first->second.size(), first->first);
    delayed_egress_.erase(first);
  }
  twin_->advance(t_s, dt_s, world, *this);
  if (faults_ != nullptr) {
    fault_scratch_.clear();
    faults_->serial_injections(serial_device_id(*twin_), t_s, t_s + dt_s, true, fault_scratch_);
    for (const auto& c : fault_scratch_) pacer_.push(c.bytes.data(), c.bytes.size(), c.t_s);
    faults_->serial_injections(serial_device_id(*twin_), t_s, t_s + dt_s, false, delayed_ingress_);
  }
}

void SerialPortRuntime::hold_for_driver(ByteChunk chunk) {
  if (chunk.bytes.size() > kDelayedHoldBytes - delayed_egress_bytes_) {
    counters_.delayed_dropped_bytes += chunk.bytes.size();
    return;
  }
  delayed_egress_bytes_ += chunk.bytes.size();
  delayed_egress_.emplace(chunk.t_s, std::move(chunk.bytes));
}

void SerialPortRuntime::write(const std::uint8_t* data, std::size_t n, double t_send_s) {
  if (faults_ == nullptr || !faults_->any_active()) {
    pacer_.push(data, n, t_send_s);
    return;
  }
  // The twin's own writes pass the faults on their way to the line; what a delay holds past
  // this step waits outside the transmit queue (a delay is the fault's, not the UART's).
  std::vector<ByteChunk> chunks;
  faults_->serial_out(serial_device_id(*twin_), data, n, t_send_s, chunks);
  for (auto& c : chunks) {
    if (c.bytes.empty()) continue;
    if (c.t_s < horizon_s_) {
      pacer_.push(c.bytes.data(), c.bytes.size(), c.t_s);
    } else {
      hold_for_driver(std::move(c));
    }
  }
}

void SerialPortRuntime::send_due(double t_s, double t_wall_s) {
  egress_scratch_.clear();
  if (pacer_.pop_due(t_s, egress_scratch_) == 0) return;
  link_->write(egress_scratch_.data(), egress_scratch_.size());
  log_.record(t_s, t_wall_s, false, egress_scratch_.data(), egress_scratch_.size());
}

}  // namespace lauv::bridge
