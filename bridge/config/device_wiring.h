// How a run's twins reach the on-board side: which buses it wires, and each serial twin's
// line (pty, real port or TCP server). The words users write in YAML are parsed into these
// enums once, when the config is loaded; to_string gives the word back for messages.
#pragma once

#include <string>
#include <vector>

namespace lauv::bridge {

// Which twins `lauv-hil run` puts on the wire (both: each device's `enabled` flag picks its bus).
enum class DevicesOn { kCan, kSerial, kBoth };
// How the on-board side reaches a serial twin.
enum class SerialLinkKind { kPty, kSerial, kTcp };
// A second TCP client while one is connected: refused, or it replaces the first.
enum class TcpClients { kRefuse, kReplace };
// How the CAN runtime times the bus: auto (classic on a virtual interface, ideal on a real
// controller, whose hardware arbitrates), classic (the bus model: bit times, arbitration,
// queues), ideal (every frame on the wire at its own time, as vcan carries it).
enum class CanBusTiming { kAuto, kClassic, kIdeal };

// The YAML words, in each enum's order (what the schema accepts and lists).
const std::vector<std::string>& devices_on_words();   // can, serial, both
const std::vector<std::string>& serial_link_words();  // pty, serial, tcp
const std::vector<std::string>& tcp_clients_words();  // refuse, replace
const std::vector<std::string>& can_bus_timing_words();  // auto, classic, ideal
const std::string& to_string(DevicesOn devices_on);
const std::string& to_string(SerialLinkKind link);
const std::string& to_string(TcpClients clients);
const std::string& to_string(CanBusTiming timing);

inline bool wires_can(DevicesOn d) { return d == DevicesOn::kCan || d == DevicesOn::kBoth; }
inline bool wires_serial(DevicesOn d) { return d == DevicesOn::kSerial || d == DevicesOn::kBoth; }

// How one serial twin reaches the on-board side.
struct SerialDeviceWiring {
  bool enabled = true;
  SerialLinkKind link = SerialLinkKind::kPty;
  std::string path;  // pty: symlink (relative paths under serial.tty_dir); serial: device
  int baud = 0;      // bit/s; 0: the device's own default
  std::string tcp_address = "127.0.0.1";
  int tcp_port = 0;  // 0: one the kernel picks
  TcpClients tcp_clients = TcpClients::kRefuse;
  bool tcp_allow_remote = false;  // listen on a non-loopback address (the line has no authentication)
};

}  // namespace lauv::bridge
