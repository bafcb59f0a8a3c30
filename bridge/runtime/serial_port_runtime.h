// One serial device on its link: the twin, the link, the UART pacer between them and the
// traffic log. The runner feeds it every step and asks it when its next byte is due.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "faults/fault_engine.h"
#include "logging/serial_traffic_log.h"
#include "serial_twin.h"
#include "transport/byte_pacer.h"
#include "transport/serial_link.h"

namespace lauv::bridge {

class SerialPortRuntime : public shim::ByteSink {
 public:
  // decoded_log_path: the twin's decoded event lines (empty: none).
  SerialPortRuntime(std::unique_ptr<shim::SerialTwin> twin, std::unique_ptr<SerialLink> link, int baud,
                    const std::string& traffic_log_path, shim::EventSink& events, const std::string& decoded_log_path = {});

  std::optional<std::string> open();
  void start(double* sim_time_s);  // the runner's current virtual time, for timestamps
  // Step: bytes received since the last step reach the twin; line changes are noticed.
  void before_step(double t_s, shim::DeviceWorld& world);
  // After the physics: the twin queues what it sends before the next step.
  void after_step(double t_s, double dt_s, shim::DeviceWorld& world);
  // Writes the bytes whose time has come (virtual time t_s).
  void send_due(double t_s, double t_wall_s);
  double next_departure_s() const { return pacer_.next_departure_s(); }
  void flush() {
    log_.flush();
    if (decoded_log_) decoded_log_->flush();
  }

  void write(const std::uint8_t* data, std::size_t n, double t_send_s) override;  // ByteSink
  void write_line_echo(const std::uint8_t* data, std::size_t n, double t_send_s) override { pacer_.push(data, n, t_send_s); }
  // Wall-clock stamps for the logs (fast mode: the fixed epoch + virtual time, reproducible).
  void set_wall_clock(std::function<double()> wall_clock);
  // Faults on this link (drop, delay, corrupt, inject, garbage ...); null: none.
  void set_faults(FaultEngine* faults) { faults_ = faults; }

  shim::SerialTwin& twin() { return *twin_; }
  const SerialLink& link() const { return *link_; }

 private:
  std::unique_ptr<shim::SerialTwin> twin_;
  std::unique_ptr<SerialLink> link_;
  BytePacer pacer_;
  SerialTrafficLog log_;
  std::unique_ptr<SerialDecodedLog> decoded_log_;  // the twin reports into it
  shim::EventSink& events_;
  std::vector<std::uint8_t> ingress_;
  FaultEngine* faults_ = nullptr;
  std::function<double()> wall_clock_;
  std::vector<ByteChunk> fault_scratch_;
  std::vector<ByteChunk> delayed_ingress_;  // driver bytes a delay fault holds back
  std::vector<std::uint8_t> egress_scratch_;
  double* sim_time_s_ = nullptr;
  bool reopened_ = false;
  int changed_baud_ = 0;
};

}  // namespace lauv::bridge
