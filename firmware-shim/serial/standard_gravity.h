#pragma once

namespace lauv::shim {
// g0 of the devices' manuals and of DUNE: the 3DM-GX3 reports acceleration in g, Keller depth = p / (rho g0).
inline constexpr double kStandardGravity_m_s2 = 9.80665;
}  // namespace lauv::shim
