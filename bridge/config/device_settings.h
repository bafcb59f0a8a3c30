// Each registered device's config section, by DeviceId: its serial line (serial devices) and
// its twin's declared parameters. The parameters are held as std::any so that the config
// knows no twin type: each registry row puts its twin's Params in and takes the same type out
// (device_registry.cpp), and code that wants one device's params names the type it expects.
#pragma once

#include <any>
#include <string_view>
#include <vector>

#include "config/device_wiring.h"
#include "devices/device_id.h"

namespace lauv::bridge {

struct DeviceSettings {
  SerialDeviceWiring link;  // serial devices; unused on CAN
  std::any params;          // the twin's Params (e.g. shim::KellerParams)
};

class DeviceSettingsTable {
 public:
  // Every registry row's defaults.
  DeviceSettingsTable();

  DeviceSettings& operator[](DeviceId id) { return rows_.at(id.index()); }
  const DeviceSettings& operator[](DeviceId id) const { return rows_.at(id.index()); }

  // One device's parameters as the type its twin declares (std::bad_any_cast for another).
  template <class Params>
  Params& params(std::string_view id) {
    return std::any_cast<Params&>((*this)[device_id(id)].params);
  }
  template <class Params>
  const Params& params(std::string_view id) const {
    return std::any_cast<const Params&>((*this)[device_id(id)].params);
  }
  SerialDeviceWiring& link(std::string_view id) { return (*this)[device_id(id)].link; }
  const SerialDeviceWiring& link(std::string_view id) const { return (*this)[device_id(id)].link; }

 private:
  std::vector<DeviceSettings> rows_;
};

}  // namespace lauv::bridge
