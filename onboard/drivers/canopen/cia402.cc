#include "onboard/drivers/canopen/cia402.h"

namespace avs::onboard::drivers::canopen {

Cia402State DecodeStatusword(uint16_t sw) noexcept {
  switch (sw & 0x4F) {
    case 0x00: return Cia402State::kNotReadyToSwitchOn;
    case 0x40: return Cia402State::kSwitchOnDisabled;
    case 0x0F: return Cia402State::kFaultReactionActive;
    case 0x08: return Cia402State::kFault;
    default: break;
  }
  switch (sw & 0x6F) {
    case 0x21: return Cia402State::kReadyToSwitchOn;
    case 0x23: return Cia402State::kSwitchedOn;
    case 0x27: return Cia402State::kOperationEnabled;
    case 0x07: return Cia402State::kQuickStopActive;
    default: return Cia402State::kUnknown;
  }
}

uint16_t StatuswordFor(Cia402State state) noexcept {
  switch (state) {
    case Cia402State::kNotReadyToSwitchOn: return 0x0000;
    case Cia402State::kSwitchOnDisabled: return kSwSwitchOnDisabled;
    case Cia402State::kReadyToSwitchOn: return kSwQuickStop | kSwVoltageEnabled | kSwReadyToSwitchOn;
    case Cia402State::kSwitchedOn: return kSwQuickStop | kSwVoltageEnabled | kSwSwitchedOn | kSwReadyToSwitchOn;
    case Cia402State::kOperationEnabled:
      return kSwQuickStop | kSwVoltageEnabled | kSwOperationEnabled | kSwSwitchedOn | kSwReadyToSwitchOn;
    case Cia402State::kQuickStopActive:
      return kSwVoltageEnabled | kSwOperationEnabled | kSwSwitchedOn | kSwReadyToSwitchOn;
    case Cia402State::kFaultReactionActive:
      return kSwVoltageEnabled | kSwFault | kSwOperationEnabled | kSwSwitchedOn | kSwReadyToSwitchOn;
    case Cia402State::kFault: return kSwFault;
    case Cia402State::kUnknown: return 0;
  }
  return 0;
}

uint16_t ControlwordFor(Cia402Command command) noexcept {
  switch (command) {
    case Cia402Command::kShutdown: return kCwQuickStop | kCwEnableVoltage;                // 0x0006
    case Cia402Command::kSwitchOn: return kCwQuickStop | kCwEnableVoltage | kCwSwitchOn;  // 0x0007
    case Cia402Command::kEnableOperation:
      return kCwEnableOperation | kCwQuickStop | kCwEnableVoltage | kCwSwitchOn;  // 0x000F
    case Cia402Command::kDisableVoltage: return 0x0000;
    case Cia402Command::kQuickStop: return kCwEnableVoltage;  // 0x0002
    case Cia402Command::kFaultReset: return kCwFaultReset;    // 0x0080
  }
  return 0;
}

Cia402Command DecodeControlword(uint16_t cw) noexcept {
  if ((cw & kCwFaultReset) != 0) return Cia402Command::kFaultReset;
  if ((cw & kCwEnableVoltage) == 0) return Cia402Command::kDisableVoltage;
  if ((cw & kCwQuickStop) == 0) return Cia402Command::kQuickStop;
  if ((cw & kCwSwitchOn) == 0) return Cia402Command::kShutdown;
  if ((cw & kCwEnableOperation) == 0) return Cia402Command::kSwitchOn;
  return Cia402Command::kEnableOperation;
}

std::string_view ToString(Cia402State state) {
  switch (state) {
    case Cia402State::kNotReadyToSwitchOn: return "not ready to switch on";
    case Cia402State::kSwitchOnDisabled: return "switch on disabled";
    case Cia402State::kReadyToSwitchOn: return "ready to switch on";
    case Cia402State::kSwitchedOn: return "switched on";
    case Cia402State::kOperationEnabled: return "operation enabled";
    case Cia402State::kQuickStopActive: return "quick stop active";
    case Cia402State::kFaultReactionActive: return "fault reaction active";
    case Cia402State::kFault: return "fault";
    case Cia402State::kUnknown: return "unknown";
  }
  return "invalid";
}

std::string_view ToString(Cia402Command command) {
  switch (command) {
    case Cia402Command::kShutdown: return "shutdown";
    case Cia402Command::kSwitchOn: return "switch on";
    case Cia402Command::kEnableOperation: return "enable operation";
    case Cia402Command::kDisableVoltage: return "disable voltage";
    case Cia402Command::kQuickStop: return "quick stop";
    case Cia402Command::kFaultReset: return "fault reset";
  }
  return "invalid";
}

}  // namespace avs::onboard::drivers::canopen
