// CiA 402 (IEC 61800-7-201) drive profile: the power drive state machine as
// seen through the statusword (0x6041) and driven through the controlword
// (0x6040), plus the object indices of the velocity-mode subset we use.
//
// Statusword bits: 0 ready to switch on, 1 switched on, 2 operation enabled,
// 3 fault, 4 voltage enabled, 5 quick stop (active low), 6 switch on disabled,
// 7 warning, 9 remote, 10 target reached, 11 internal limit active.
// State decoding (CiA 402-2 Table 30, x = don't care):
//   Not ready to switch on   xxxx xxxx x0xx 0000   (mask 0x4F == 0x00)
//   Switch on disabled       xxxx xxxx x1xx 0000   (mask 0x4F == 0x40)
//   Ready to switch on       xxxx xxxx x01x 0001   (mask 0x6F == 0x21)
//   Switched on              xxxx xxxx x01x 0011   (mask 0x6F == 0x23)
//   Operation enabled        xxxx xxxx x01x 0111   (mask 0x6F == 0x27)
//   Quick stop active        xxxx xxxx x00x 0111   (mask 0x6F == 0x07)
//   Fault reaction active    xxxx xxxx x0xx 1111   (mask 0x4F == 0x0F)
//   Fault                    xxxx xxxx x0xx 1000   (mask 0x4F == 0x08)
//
// Controlword bits: 0 switch on, 1 enable voltage, 2 quick stop (active low),
// 3 enable operation, 7 fault reset (rising edge), 8 halt. Commands
// (CiA 402-2 Table 28): shutdown 0b0xxx_x110, switch on 0b0xxx_0111,
// switch on + enable operation / enable operation 0b0xxx_1111, disable voltage
// 0b0xxx_xx0x, quick stop 0b0xxx_x01x, disable operation 0b0xxx_0111, fault
// reset 0b0→1xxx_xxxx.
//
// Pure functions, noexcept, RT-safe.
#pragma once

#include <cstdint>
#include <string_view>

namespace avs::onboard::drivers::canopen {

// Object dictionary indices (CiA 402-2).
inline constexpr uint16_t kAbortConnectionOptionIndex = 0x6007;
inline constexpr uint16_t kControlwordIndex = 0x6040;
inline constexpr uint16_t kStatuswordIndex = 0x6041;
inline constexpr uint16_t kQuickStopOptionIndex = 0x605A;
inline constexpr uint16_t kModesOfOperationIndex = 0x6060;
inline constexpr uint16_t kPositionActualIndex = 0x6064;  // i32, position units (encoder counts)
inline constexpr uint16_t kVelocityActualIndex = 0x606C;  // i32, velocity units (counts/s)
inline constexpr uint16_t kProfileAccelerationIndex = 0x6083;
inline constexpr uint16_t kQuickStopDecelerationIndex = 0x6085;
inline constexpr uint16_t kTargetVelocityIndex = 0x60FF;  // i32, velocity units (counts/s)
inline constexpr int8_t kProfileVelocityMode = 3;         // 0x6060 value for pv

// Statusword bits.
inline constexpr uint16_t kSwReadyToSwitchOn = 1U << 0;
inline constexpr uint16_t kSwSwitchedOn = 1U << 1;
inline constexpr uint16_t kSwOperationEnabled = 1U << 2;
inline constexpr uint16_t kSwFault = 1U << 3;
inline constexpr uint16_t kSwVoltageEnabled = 1U << 4;
inline constexpr uint16_t kSwQuickStop = 1U << 5;  // 0 = quick stop active
inline constexpr uint16_t kSwSwitchOnDisabled = 1U << 6;
inline constexpr uint16_t kSwWarning = 1U << 7;
inline constexpr uint16_t kSwRemote = 1U << 9;
inline constexpr uint16_t kSwTargetReached = 1U << 10;
inline constexpr uint16_t kSwInternalLimit = 1U << 11;

// Controlword bits.
inline constexpr uint16_t kCwSwitchOn = 1U << 0;
inline constexpr uint16_t kCwEnableVoltage = 1U << 1;
inline constexpr uint16_t kCwQuickStop = 1U << 2;  // 0 = quick stop
inline constexpr uint16_t kCwEnableOperation = 1U << 3;
inline constexpr uint16_t kCwFaultReset = 1U << 7;
inline constexpr uint16_t kCwHalt = 1U << 8;

enum class Cia402State : uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,  // bit pattern matches no state (or no statusword yet)
};

enum class Cia402Command : uint8_t {
  kShutdown,
  kSwitchOn,         // also "disable operation" (same bits)
  kEnableOperation,  // also "switch on + enable operation"
  kDisableVoltage,
  kQuickStop,
  kFaultReset,  // bit 7 set; the device acts on its rising edge
};

Cia402State DecodeStatusword(uint16_t statusword) noexcept;
// The canonical statusword of `state` (state bits, voltage-enabled and
// quick-stop bits as a drive reports them); kUnknown gives 0.
uint16_t StatuswordFor(Cia402State state) noexcept;

// The controlword the master sends for `command` (bit 8 halt clear).
uint16_t ControlwordFor(Cia402Command command) noexcept;
// The command a device reads from `controlword` (CiA 402-2 Table 28).
Cia402Command DecodeControlword(uint16_t controlword) noexcept;

constexpr bool IsFaultState(Cia402State s) {
  return s == Cia402State::kFault || s == Cia402State::kFaultReactionActive;
}

std::string_view ToString(Cia402State state);
std::string_view ToString(Cia402Command command);

}  // namespace avs::onboard::drivers::canopen
