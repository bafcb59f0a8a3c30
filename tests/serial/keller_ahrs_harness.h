// The Keller depth sensor and 3DM-GX3 AHRS twins on the serial bench (serial_bench.h): both are
// tested in a world at the surface with the shipped environment (SerialWorld's default).
#pragma once

#include "serial_bench.h"
