// SocketCAN's error frames (linux/can/error.h, as candump -e decodes them), built by the bus
// model for what its emulated controllers detect: a bus error (bit, stuff or CRC) with where in
// the frame it was seen, and a controller's state changes (error-passive, bus-off, restarted).
// The values are the kernel's, so can.log's lines and the pcapng read as a real bus's.
#pragma once

#include <cstdint>

#include "can_frame.h"

namespace lauv::can {

// can_id classes.
inline constexpr std::uint32_t kCanErrCrtl = 0x004;       // controller problems: data[1]
inline constexpr std::uint32_t kCanErrProt = 0x008;       // protocol violations: data[2], data[3]
inline constexpr std::uint32_t kCanErrBusOff = 0x040;
inline constexpr std::uint32_t kCanErrBusError = 0x080;
inline constexpr std::uint32_t kCanErrRestarted = 0x100;
inline constexpr std::uint32_t kCanErrCnt = 0x200;       // data[6] TEC, data[7] REC
// data[1]
inline constexpr std::uint8_t kCanErrCrtlRxWarning = 0x04, kCanErrCrtlTxWarning = 0x08, kCanErrCrtlRxPassive = 0x10,
                              kCanErrCrtlTxPassive = 0x20, kCanErrCrtlActive = 0x40;
// data[2]
inline constexpr std::uint8_t kCanErrProtUnspec = 0x00, kCanErrProtBit = 0x01, kCanErrProtStuff = 0x04,
                              kCanErrProtTx = 0x80;
// data[3]
inline constexpr std::uint8_t kCanErrProtLocData = 0x0A, kCanErrProtLocCrcSeq = 0x08;

enum class BusErrorType : std::uint8_t { kBit, kStuff, kCrc };
inline const char* to_string(BusErrorType type) {
  switch (type) {
    case BusErrorType::kBit: return "bit";
    case BusErrorType::kStuff: return "stuff";
    case BusErrorType::kCrc: return "crc";
  }
  return "?";
}

// The bus error as a controller reports it: bit errors by the transmitter in the data field,
// stuff errors in the data field, CRC errors at the CRC sequence; with the counters.
inline CanFrame bus_error_frame(BusErrorType type, int tec, int rec) {
  CanFrame f;
  f.error = true;
  f.extended = true;
  f.len = 8;
  f.id = kCanErrProt | kCanErrBusError | kCanErrCnt;
  f.data[2] = type == BusErrorType::kBit ? kCanErrProtBit | kCanErrProtTx : type == BusErrorType::kStuff ? kCanErrProtStuff : kCanErrProtUnspec;
  f.data[3] = type == BusErrorType::kCrc ? kCanErrProtLocCrcSeq : kCanErrProtLocData;
  f.data[6] = static_cast<std::uint8_t>(tec > 255 ? 255 : tec);
  f.data[7] = static_cast<std::uint8_t>(rec > 255 ? 255 : rec);
  return f;
}

enum class ControllerStateFrame : std::uint8_t { kErrorPassive, kBusOff, kRestarted };
// A controller's change of state: error-passive (data[1]: which counter), bus-off, restarted.
inline CanFrame controller_state_frame(ControllerStateFrame change, int tec, int rec) {
  CanFrame f;
  f.error = true;
  f.extended = true;
  f.len = 8;
  f.id = kCanErrCnt;
  switch (change) {
    case ControllerStateFrame::kErrorPassive:
      f.id |= kCanErrCrtl;
      f.data[1] = static_cast<std::uint8_t>((tec > 127 ? kCanErrCrtlTxPassive : 0) | (rec > 127 ? kCanErrCrtlRxPassive : 0));
      break;
    case ControllerStateFrame::kBusOff: f.id |= kCanErrBusOff; break;
    case ControllerStateFrame::kRestarted: f.id |= kCanErrRestarted; break;
  }
  f.data[6] = static_cast<std::uint8_t>(tec > 255 ? 255 : tec);
  f.data[7] = static_cast<std::uint8_t>(rec > 255 ? 255 : rec);
  return f;
}

}  // namespace lauv::can
