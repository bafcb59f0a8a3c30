#include "config/device_wiring.h"

namespace lauv::bridge {

const std::vector<std::string>& devices_on_words() {
  static const std::vector<std::string> words{"can", "serial", "both"};
  return words;
}

const std::vector<std::string>& serial_link_words() {
  static const std::vector<std::string> words{"pty", "serial", "tcp"};
  return words;
}

const std::vector<std::string>& tcp_clients_words() {
  static const std::vector<std::string> words{"refuse", "replace"};
  return words;
}

const std::vector<std::string>& can_bus_timing_words() {
  static const std::vector<std::string> words{"auto", "classic", "ideal"};
  return words;
}

const std::string& to_string(DevicesOn devices_on) { return devices_on_words().at(static_cast<std::size_t>(devices_on)); }
const std::string& to_string(SerialLinkKind link) { return serial_link_words().at(static_cast<std::size_t>(link)); }
const std::string& to_string(TcpClients clients) { return tcp_clients_words().at(static_cast<std::size_t>(clients)); }
const std::string& to_string(CanBusTiming timing) { return can_bus_timing_words().at(static_cast<std::size_t>(timing)); }

}  // namespace lauv::bridge
