// CANopen (CiA 301) primitives used by the drive master and by the simulated
// drives: COB-ids of the predefined connection set, NMT node control,
// heartbeat and EMCY messages, little-endian object packing.
//
// Predefined connection set (CiA 301 §7.3.5): COB-id = function code + node id,
// node ids 1..127:
//   NMT 0x000, SYNC 0x080, EMCY 0x080+n, TPDO1..4 0x180/0x280/0x380/0x480+n,
//   RPDO1..4 0x200/0x300/0x400/0x500+n, heartbeat (NMT error control) 0x700+n.
// TPDO/RPDO are seen from the drive: the drive transmits TPDOs, the master
// transmits RPDOs.
//
// All functions are pure, noexcept and allocation-free (RT-safe), except the
// ToString helpers which return static strings.
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "onboard/hal/can/can_frame.h"

namespace avs::onboard::drivers::canopen {

using hal::CanFrame;

inline constexpr uint32_t kNmtCobId = 0x000;
inline constexpr uint32_t kSyncCobId = 0x080;
inline constexpr uint32_t kEmcyFunction = 0x080;
inline constexpr uint32_t kHeartbeatFunction = 0x700;
inline constexpr uint32_t kMaxNodeId = 127;

constexpr bool IsValidNodeId(uint32_t node) { return node >= 1 && node <= kMaxNodeId; }
constexpr uint32_t EmcyCobId(uint32_t node) { return kEmcyFunction + node; }
constexpr uint32_t HeartbeatCobId(uint32_t node) { return kHeartbeatFunction + node; }
// pdo = 1..4.
constexpr uint32_t TpdoCobId(int pdo, uint32_t node) { return 0x080U + 0x100U * static_cast<uint32_t>(pdo) + node; }
constexpr uint32_t RpdoCobId(int pdo, uint32_t node) { return 0x100U + 0x100U * static_cast<uint32_t>(pdo) + node; }
// COB-ids a PDO may use: 0x181..0x57F (the predefined TPDO/RPDO ranges).
constexpr bool IsPdoCobId(uint32_t cob_id) { return cob_id >= 0x181 && cob_id <= 0x57F && (cob_id & 0x7F) != 0; }

// NMT node control (CiA 301 §7.2.8.3.1): [command specifier, node id (0 = all)].
enum class NmtCommand : uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

// NMT states as carried by heartbeat messages (CiA 301 §7.2.8.3.2.1).
enum class NmtState : uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
  kUnknown = 0xFF,  // not a wire value: nothing heard yet
};

CanFrame MakeNmtCommand(NmtCommand command, uint8_t node) noexcept;
// False unless `frame` is a well-formed NMT command (COB-id 0, dlc 2, known command).
bool ParseNmtCommand(const CanFrame& frame, NmtCommand* command, uint8_t* node) noexcept;

CanFrame MakeHeartbeat(uint8_t node, NmtState state) noexcept;
// False unless `frame` is a heartbeat (0x701..0x77F, dlc 1, known state; bit 7
// is the node-guarding toggle bit and is ignored).
bool ParseHeartbeat(const CanFrame& frame, uint8_t* node, NmtState* state) noexcept;

// Emergency object (CiA 301 §7.2.7.3.1): error code (u16), error register
// (object 0x1001), five manufacturer-specific bytes.
struct Emcy {
  uint16_t error_code = 0;
  uint8_t error_register = 0;
  std::array<uint8_t, 5> vendor{};
  friend bool operator==(const Emcy&, const Emcy&) = default;
};

// Error codes (CiA 301 Table 21; CiA 402-2 Annex) used here.
inline constexpr uint16_t kEmcyNoError = 0x0000;  // "error reset or no error"
inline constexpr uint16_t kEmcyGeneric = 0x1000;
inline constexpr uint16_t kEmcyOverCurrent = 0x2310;  // continuous over-current
inline constexpr uint16_t kEmcyDcLinkOverVoltage = 0x3210;
inline constexpr uint16_t kEmcyDcLinkUnderVoltage = 0x3220;
inline constexpr uint16_t kEmcyOverTemperature = 0x4310;  // drive temperature
inline constexpr uint16_t kEmcyCommunication = 0x8100;    // generic communication error
inline constexpr uint16_t kEmcyCanOverrun = 0x8110;       // CAN overrun (objects lost)
inline constexpr uint16_t kEmcyCanErrorPassive = 0x8120;  // CAN in error passive mode
inline constexpr uint16_t kEmcyHeartbeat = 0x8130;        // life guard or heartbeat error
inline constexpr uint16_t kEmcyBusOffRecovered = 0x8140;  // recovered from bus off
inline constexpr uint16_t kEmcyFollowingError = 0x8611;

// The communication errors (CiA 301 Table 21, class 0x81xx) that go away
// with their cause: a lost or late frame, not a broken device. They are the
// faults the drive master may reset on its own (fault_recovery.h); every
// other code, 0x8100 "communication, generic" and 0x8150 "CAN-ID collision"
// included, needs a person.
//   0x8110 CAN overrun (objects lost)
//   0x8120 CAN in error passive mode
//   0x8130 life guard error or heartbeat error
//   0x8140 recovered from bus off
inline constexpr std::array<uint16_t, 4> kTransientCommunicationEmcyCodes = {kEmcyCanOverrun, kEmcyCanErrorPassive,
                                                                             kEmcyHeartbeat, kEmcyBusOffRecovered};
constexpr bool IsTransientCommunicationEmcy(uint16_t error_code) {
  for (const uint16_t c : kTransientCommunicationEmcyCodes) {
    if (c == error_code) return true;
  }
  return false;
}

// Error register bits (object 0x1001).
inline constexpr uint8_t kErrRegGeneric = 1U << 0;
inline constexpr uint8_t kErrRegCurrent = 1U << 1;
inline constexpr uint8_t kErrRegVoltage = 1U << 2;
inline constexpr uint8_t kErrRegTemperature = 1U << 3;
inline constexpr uint8_t kErrRegCommunication = 1U << 4;
inline constexpr uint8_t kErrRegDeviceProfile = 1U << 5;
inline constexpr uint8_t kErrRegManufacturer = 1U << 7;

CanFrame MakeEmcy(uint8_t node, const Emcy& emcy) noexcept;
// False unless `frame` is an EMCY (0x081..0x0FF) with at least the error code
// and error register (dlc >= 3); missing vendor bytes read as 0.
bool ParseEmcy(const CanFrame& frame, uint8_t* node, Emcy* emcy) noexcept;
// The error register bits CiA 301 implies for an error code (generic bit plus
// the class of the code's first digit).
uint8_t ErrorRegisterFor(uint16_t error_code) noexcept;

std::string_view ToString(NmtState state);
std::string_view ToString(NmtCommand command);
// Coarse class of an EMCY error code ("current", "voltage", "communication", ...).
std::string_view EmcyErrorClass(uint16_t error_code);

// Little-endian object access (CiA 301 §7.1.2: CANopen data is little-endian).
inline void PutLe16(uint8_t* p, uint16_t v) noexcept {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
inline void PutLe32(uint8_t* p, uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
inline uint16_t GetLe16(const uint8_t* p) noexcept { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
inline uint32_t GetLe32(const uint8_t* p) noexcept {
  return uint32_t{p[0]} | (uint32_t{p[1]} << 8) | (uint32_t{p[2]} << 16) | (uint32_t{p[3]} << 24);
}

// Seconds (config units) to the nanosecond durations used for time stamps.
inline std::chrono::nanoseconds SecondsToDuration(double s) noexcept {
  return std::chrono::nanoseconds(static_cast<int64_t>(std::llround(s * 1e9)));
}

}  // namespace avs::onboard::drivers::canopen
