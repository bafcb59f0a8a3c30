#include "can_commander.h"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include "dbc.h"
#include "e2e.h"
#include "serial_port.h"

namespace lauv::rt_probe {
namespace {

using onboard_serial::monotonic_now_s;

class RawCanSocket {
 public:
  explicit RawCanSocket(const std::string& interface) {
    fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (fd_ < 0) throw std::runtime_error(fmt::format("no CAN sockets: {} (run inside tools/with-vcan)", std::strerror(errno)));
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(if_nametoindex(interface.c_str()));
    if (addr.can_ifindex == 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
      ::close(fd_);
      throw std::runtime_error(fmt::format("cannot bind to CAN interface {}", interface));
    }
  }
  ~RawCanSocket() { ::close(fd_); }
  RawCanSocket(const RawCanSocket&) = delete;
  RawCanSocket& operator=(const RawCanSocket&) = delete;
  // Receive only these IDs (the heartbeat while booting, nothing afterwards).
  void filter(const std::vector<std::uint32_t>& ids) {
    std::vector<can_filter> f;
    for (auto id : ids) f.push_back({id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
    ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, f.empty() ? nullptr : f.data(),
                 static_cast<socklen_t>(f.size() * sizeof(can_filter)));
  }
  bool send(const can::CanFrame& frame) {
    can_frame raw{};
    raw.can_id = frame.id;
    raw.len = frame.len;
    std::memcpy(raw.data, frame.data.data(), 8);
    return ::write(fd_, &raw, sizeof raw) == static_cast<ssize_t>(sizeof raw);
  }
  std::optional<can::CanFrame> receive(double timeout_s) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout_s * 1000.0)) <= 0) return std::nullopt;
    can_frame raw{};
    if (::read(fd_, &raw, sizeof raw) != static_cast<ssize_t>(sizeof raw)) return std::nullopt;
    can::CanFrame f;
    f.id = raw.can_id & CAN_SFF_MASK;
    f.len = raw.len;
    std::memcpy(f.data.data(), raw.data, 8);
    return f;
  }

 private:
  int fd_ = -1;
};

}  // namespace

nlohmann::ordered_json run_can_commander(const CanCommandSettings& s) {
  const can::Database dbc = can::Database::load_file(s.dbc_path);
  const auto& heartbeat = dbc.message("MCU_Heartbeat");
  const auto& command = dbc.message("OBC_ThrusterCmd");
  RawCanSocket bus(s.interface);
  bus.filter({heartbeat.id});

  const double boot_deadline_s = monotonic_now_s() + s.boot_timeout_s;
  bool operational = false;
  int heartbeats = 0;
  while (!operational && monotonic_now_s() < boot_deadline_s) {
    const auto f = bus.receive(0.2);
    if (!f || f->id != heartbeat.id) continue;
    ++heartbeats;
    operational = can::decode(heartbeat.signal("State"), f->data.data()) == 1.0;
  }
  if (!operational)
    throw std::runtime_error(fmt::format("{}: no MCU_Heartbeat saying Operational within {} s ({} heartbeats seen)",
                                         s.interface, s.boot_timeout_s, heartbeats));
  bus.filter({});  // nothing more to read: the kernel queues nothing for us

  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> phase(0.0, s.phase_spread_s);
  const double period_s = 1.0 / s.rate_hz;
  const auto periods = static_cast<long>(s.duration_s * s.rate_hz);
  int sent = 0, failed = 0;
  const double t0 = monotonic_now_s() + 0.02;
  for (long k = 0; k < periods; ++k) {
    onboard_serial::sleep_until_monotonic_s(t0 + static_cast<double>(k) * period_s + phase(rng));
    can::CanFrame f = can::make_frame(command);
    can::encode(command.signal("RpmSetpoint"), s.rpm, f.data.data());
    can::encode(command.signal("Enable"), 1, f.data.data());
    can::seal(command, f, static_cast<std::uint8_t>(k % 16));
    if (bus.send(f))
      ++sent;
    else
      ++failed;
  }
  nlohmann::ordered_json j;
  j["interface"] = s.interface;
  j["message"] = command.name;
  j["rate_hz_asked"] = s.rate_hz;
  j["phase_spread_s"] = s.phase_spread_s;
  j["seed"] = s.seed;
  j["wall_s"] = monotonic_now_s() - t0;
  j["commands_sent"] = sent;
  j["send_failures"] = failed;
  return j;
}

}  // namespace lauv::rt_probe
