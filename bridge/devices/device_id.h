// A device of the registry, resolved once when a run is wired: a small value (its row's
// index) that the hot paths pass and compare instead of looking its text up. It prints as
// the id users see in logs and replies ("can/ahrs", "serial/umodem").
#pragma once

#include <compare>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <fmt/format.h>

namespace lauv::bridge {

class DeviceId {
 public:
  // The registry's row `index` (device_registry()[index]); see device_id() for a name.
  explicit constexpr DeviceId(std::uint16_t index) : index_(index) {}
  constexpr std::size_t index() const { return index_; }
  friend constexpr auto operator<=>(DeviceId, DeviceId) = default;

 private:
  std::uint16_t index_;
};

// "No device": the physics' own truth, no device's faults applied.
inline constexpr std::optional<DeviceId> kNoDevice = std::nullopt;

// Its text ("can/ahrs"), the registry's: the same string object for the run's life.
const std::string& to_string(DeviceId id);
// The device with this id text, or nothing (ids only, not short names: see resolve_device_name).
std::optional<DeviceId> find_device_id(std::string_view id);
// The same, for an id the code itself names: std::logic_error if no row has it.
DeviceId device_id(std::string_view id);

}  // namespace lauv::bridge

template <>
struct fmt::formatter<lauv::bridge::DeviceId> : fmt::formatter<std::string_view> {
  template <class Context>
  auto format(lauv::bridge::DeviceId id, Context& ctx) const {
    return fmt::formatter<std::string_view>::format(lauv::bridge::to_string(id), ctx);
  }
};
