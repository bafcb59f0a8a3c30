// One serial device on its link: the twin, the link, the UART pacer between them and the
// traffic log. Bytes from the driver reach the twin as they arrive (within the line's rate);
// what the twin decides (a reply at arrival + its latency, a periodic sentence) waits in one
// time-ordered outbox until its time, then passes the faults into the pacer. The runner's
// scheduler asks it when its next block, byte or held input is due.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "faults/fault_engine.h"
#include "runtime/bus_runtime.h"
#include "time/clock.h"
#include "logging/serial_traffic_log.h"
#include "serial_twin.h"
#include "timed_queue.h"
#include "transport/byte_pacer.h"
#include "transport/serial_link.h"

namespace lauv::bridge {

// What the bounds of one serial port cost: every byte the port did not carry is counted.
struct SerialPortCounters {
  std::uint64_t rx_overrun_bytes = 0;    // from the driver, beyond the device's receive buffer: lost
  std::uint64_t rx_deferred_steps = 0;   // steps that left received bytes for later (the line-rate budget)
  std::uint64_t tx_overflow_bytes = 0;   // the device's writes that did not fit its transmit queue
  std::uint64_t tx_overflow_blocks = 0;
  std::uint64_t delayed_dropped_bytes = 0;  // a delay fault's held bytes beyond kDelayedHoldBytes
  std::size_t rx_buffer_max_bytes = 0;   // high-water marks
  std::size_t tx_queue_max_bytes = 0;
};

class SerialPortRuntime : public BusRuntime, public shim::SerialOutput {
 public:
  // decoded_log_path: the twin's decoded event lines (empty: none).
  // device_id: the twin's registry id (serial/ahrs), for the faults and the world.
  SerialPortRuntime(DeviceId device_id, std::unique_ptr<shim::SerialTwin> twin, std::unique_ptr<SerialLink> link, int baud,
                    const std::string& traffic_log_path, RuntimeContext& context, const std::string& decoded_log_path = {});
  DeviceId device_id() const { return id_; }

  // The device's receive buffer (Linux N_TTY's 4 KiB): what the driver sends beyond it while
  // the device has not taken it is lost (counted), as on a UART overrun.
  static constexpr std::size_t kReceiveBufferBytes = 4096;
  // Per step the device takes what the line carries in that time plus a 16550A-style FIFO.
  static constexpr std::size_t kReceiveFifoBytes = 64;
  // Bytes towards the driver are written in chunks of at most this (a 16550A's FIFO): the
  // first byte of a block at its departure, the rest as each chunk has become due.
  static constexpr std::size_t kWriteChunkBytes = 16;
  // Bytes a delay fault holds back towards the driver (beyond: dropped, counted).
  static constexpr std::size_t kDelayedHoldBytes = 1 << 20;

  std::optional<std::string> open() override;
  void start(bool quiet) override;
  void close() override {}
  // Before each step: line changes (reopen, baud) and the line-rate budget's new slice.
  void begin_step(double t_s) override;
  // After the physics: the twin samples the new truth if one of its timers falls in the step.
  void after_step(double t_s, double dt_s) override;
  double next_deadline_s() const override;
  // Held input and received bytes the budget left, the decided blocks whose time has come
  // (through the faults), then the bytes the line carries by t_s.
  bool run_due(double t_s) override;
  void describe_devices(FaultRunInfo& info) override;
  bool reset_device(DeviceId device, double t_s) override;
  std::optional<bool> set_error_reply(DeviceId device, std::optional<int> code) override;
  void add_totals(StatusTotals& totals) const override;
  void devices_json(nlohmann::ordered_json& list) const override;
  void links_json(nlohmann::ordered_json& list) const override;
  void summary_json(nlohmann::ordered_json& summary) const override;
  void flush_logs() override {
    log_.flush();
    if (decoded_log_) decoded_log_->flush();
  }
  double next_departure_s() const { return pacer_.next_departure_s(); }
  // Received bytes the device takes at virtual time t_s, within the line's rate (public for
  // the unit tests; the link's handler calls it on arrival).
  void take_received(double t_s);

  // SerialOutput: what the twin decided, held until its time; a power cycle's discard.
  void send(double t_send_s, shim::SerialBlock block) override;
  std::size_t discard_unsent() override;
  // Bytes received from the driver, as the link hands them over (public for the unit tests).
  void on_received(const std::uint8_t* data, std::size_t n, double t_s);
  void on_received(const std::uint8_t* data, std::size_t n) { on_received(data, n, context_.clock.now_s()); }
  std::size_t receive_pending() const { return ingress_.size() - ingress_read_; }
  SerialPortCounters counters() const;

  int configured_baud() const { return configured_baud_; }
  shim::SerialTwin& twin() { return *twin_; }
  const SerialLink& link() const { return *link_; }

 private:
  DeviceId id_;
  std::unique_ptr<shim::SerialTwin> twin_;
  std::unique_ptr<SerialLink> link_;
  int configured_baud_;
  BytePacer pacer_;
  SerialTrafficLog log_;
  std::unique_ptr<SerialDecodedLog> decoded_log_;  // the twin reports into it
  RuntimeContext& context_;
  void send_due(double t_s);
  void release_due(double t_s);             // the outbox's blocks due by t_s, to the pacer
  void pass_faults(const std::vector<std::uint8_t>& bytes, double t_send_s);
  void hold_for_driver(ByteChunk chunk);  // a delay fault's chunk, until it is due
  std::vector<std::uint8_t> ingress_;  // received, not yet taken by the device: [ingress_read_, end)
  std::size_t ingress_read_ = 0;
  double last_rx_take_s_ = -1.0;  // when the device last took bytes (the budget's clock)
  double rx_tokens_ = 0.0;        // bytes the line has carried that the device has not taken
  double next_rx_take_s() const;
  bool in_overrun_ = false;
  SerialPortCounters counters_;
  // What the device decided and a delay fault holds back, each until its time.
  struct Outgoing {
    shim::SerialBlock block;
    bool judged = false;  // passed the faults already (a delay's chunk): straight to the pacer
  };
  shim::TimedQueue<Outgoing> outbox_;
  std::size_t delayed_egress_bytes_ = 0;  // the judged blocks' bytes (bounded by kDelayedHoldBytes)
  // The faults stand as decided at the last step until the next step's end: a block due from
  // then on waits for that step's faults to judge it (fast mode releases ahead of the clock).
  double faults_judge_until_s_ = 0.0;
  std::vector<ByteChunk> fault_scratch_;
  std::vector<ByteChunk> delayed_ingress_;  // driver bytes a delay fault holds back
  std::vector<std::uint8_t> egress_scratch_;
  bool first_request_seen_ = false;
};

}  // namespace lauv::bridge
