#include "serial_port_runtime.h"

#include "time/pacer.h"

namespace lauv::bridge {

SerialPortRuntime::SerialPortRuntime(std::unique_ptr<shim::SerialTwin> twin, std::unique_ptr<SerialLink> link, int baud,
                                     const std::string& traffic_log_path, shim::EventSink& events,
                                     const std::string& decoded_log_path)
    : twin_(std::move(twin)), link_(std::move(link)), pacer_(baud > 0 ? baud : twin_->default_baud()),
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
  link_->start(
      [this](const std::uint8_t* data, std::size_t n) {
        log_.record(*sim_time_s_, wall_clock_ ? wall_clock_() : Pacer::realtime_now_s(), true, data, n);
        ingress_.insert(ingress_.end(), data, data + n);
      },
      [this](SerialLinkEvent e, const std::string& detail) {
        events_.event(*sim_time_s_, twin_->name(), to_string(e), detail);
        if (e == SerialLinkEvent::kPeerOpened) reopened_ = true;
        if (e == SerialLinkEvent::kBaudChanged) changed_baud_ = std::atoi(detail.c_str());
        if (e == SerialLinkEvent::kFlushed) pacer_.clear();  // what the driver flushed never arrives
      });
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
  if (!ingress_.empty()) {
    if (faults_ != nullptr) {
      fault_scratch_.clear();
      faults_->serial_in(twin_->name(), ingress_.data(), ingress_.size(), t_s, fault_scratch_);
      for (auto& c : fault_scratch_) {
        if (c.t_s <= t_s + 1e-9) {
          if (!c.bytes.empty()) twin_->receive(c.bytes.data(), c.bytes.size(), t_s, world);
        } else {
          delayed_ingress_.push_back(std::move(c));
        }
      }
    } else {
      twin_->receive(ingress_.data(), ingress_.size(), t_s, world);
    }
    ingress_.clear();
  }
}

void SerialPortRuntime::after_step(double t_s, double dt_s, shim::DeviceWorld& world) {
  twin_->advance(t_s, dt_s, world, *this);
  if (faults_ != nullptr) {
    fault_scratch_.clear();
    faults_->serial_injections(twin_->name(), t_s, t_s + dt_s, true, fault_scratch_);
    for (const auto& c : fault_scratch_) pacer_.push(c.bytes.data(), c.bytes.size(), c.t_s);
    faults_->serial_injections(twin_->name(), t_s, t_s + dt_s, false, delayed_ingress_);
  }
}

void SerialPortRuntime::write(const std::uint8_t* data, std::size_t n, double t_send_s) {
  if (faults_ == nullptr || !faults_->any_active()) {
    pacer_.push(data, n, t_send_s);
    return;
  }
  // The twin's own writes pass the faults on their way to the line.
  std::vector<ByteChunk> chunks;
  faults_->serial_out(twin_->name(), data, n, t_send_s, chunks);
  for (const auto& c : chunks)
    if (!c.bytes.empty()) pacer_.push(c.bytes.data(), c.bytes.size(), c.t_s);
}

void SerialPortRuntime::send_due(double t_s, double t_wall_s) {
  egress_scratch_.clear();
  if (pacer_.pop_due(t_s, egress_scratch_) == 0) return;
  link_->write(egress_scratch_.data(), egress_scratch_.size());
  log_.record(t_s, t_wall_s, false, egress_scratch_.data(), egress_scratch_.size());
}

}  // namespace lauv::bridge
