// The registry's rows, in wiring order (device_registry() numbers them and keeps them).
#pragma once

#include <vector>

#include "devices/device_registry.h"

namespace lauv::bridge {

std::vector<DeviceEntry> device_table();

}  // namespace lauv::bridge
