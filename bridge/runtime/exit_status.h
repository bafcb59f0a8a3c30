// The exit statuses of `lauv-hil` (run --help lists them; `ctl` has its own, ctl --help).
#pragma once

namespace lauv::bridge {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRuntimeError = 1;    // also: a run whose logs are not whole
inline constexpr int kExitBadArguments = 2;    // bad config or arguments
inline constexpr int kExitNoEquilibrium = 3;   // trim found no equilibrium
inline constexpr int kExitDiverged = 4;        // the simulation diverged
inline constexpr int kExitCannotOpenLink = 5;  // a CAN interface or serial line cannot be opened

}  // namespace lauv::bridge
