#include "onboard/drivers/canopen/canopen_protocol.h"

namespace avs::onboard::drivers::canopen {

CanFrame MakeNmtCommand(NmtCommand command, uint8_t node) noexcept {
  return CanFrame::Standard(kNmtCobId, {static_cast<uint8_t>(command), node});
}

bool ParseNmtCommand(const CanFrame& frame, NmtCommand* command, uint8_t* node) noexcept {
  if (frame.id != kNmtCobId || frame.extended() || frame.rtr() || frame.error() || frame.dlc != 2) return false;
  const uint8_t cs = frame.data[0];
  switch (static_cast<NmtCommand>(cs)) {
    case NmtCommand::kStart:
    case NmtCommand::kStop:
    case NmtCommand::kEnterPreOperational:
    case NmtCommand::kResetNode:
    case NmtCommand::kResetCommunication: break;
    default: return false;
  }
  if (frame.data[1] > kMaxNodeId) return false;
  *command = static_cast<NmtCommand>(cs);
  *node = frame.data[1];
  return true;
}

CanFrame MakeHeartbeat(uint8_t node, NmtState state) noexcept {
  return CanFrame::Standard(HeartbeatCobId(node), {static_cast<uint8_t>(state)});
}

bool ParseHeartbeat(const CanFrame& frame, uint8_t* node, NmtState* state) noexcept {
  if (frame.extended() || frame.rtr() || frame.error() || frame.dlc != 1) return false;
  if (frame.id <= kHeartbeatFunction || frame.id > kHeartbeatFunction + kMaxNodeId) return false;
  const uint8_t s = frame.data[0] & 0x7F;
  switch (static_cast<NmtState>(s)) {
    case NmtState::kBootUp:
    case NmtState::kStopped:
    case NmtState::kOperational:
    case NmtState::kPreOperational: break;
    default: return false;
  }
  *node = static_cast<uint8_t>(frame.id - kHeartbeatFunction);
  *state = static_cast<NmtState>(s);
  return true;
}

CanFrame MakeEmcy(uint8_t node, const Emcy& emcy) noexcept {
  CanFrame f;
  f.id = EmcyCobId(node);
  f.dlc = 8;
  PutLe16(&f.data[0], emcy.error_code);
  f.data[2] = emcy.error_register;
  for (size_t i = 0; i < emcy.vendor.size(); ++i) f.data[3 + i] = emcy.vendor[i];
  return f;
}

bool ParseEmcy(const CanFrame& frame, uint8_t* node, Emcy* emcy) noexcept {
  if (frame.extended() || frame.rtr() || frame.error() || frame.dlc < 3 || frame.dlc > 8) return false;
  if (frame.id <= kEmcyFunction || frame.id > kEmcyFunction + kMaxNodeId) return false;
  Emcy e;
  e.error_code = GetLe16(&frame.data[0]);
  e.error_register = frame.data[2];
  for (size_t i = 0; i < e.vendor.size(); ++i) e.vendor[i] = (3 + i < frame.dlc) ? frame.data[3 + i] : 0;
  *node = static_cast<uint8_t>(frame.id - kEmcyFunction);
  *emcy = e;
  return true;
}

uint8_t ErrorRegisterFor(uint16_t error_code) noexcept {
  if (error_code == kEmcyNoError) return 0;
  uint8_t reg = kErrRegGeneric;
  switch (error_code >> 12) {
    case 0x2: reg |= kErrRegCurrent; break;
    case 0x3: reg |= kErrRegVoltage; break;
    case 0x4: reg |= kErrRegTemperature; break;
    case 0x8: reg |= kErrRegCommunication; break;
    default: break;
  }
  return reg;
}

std::string_view ToString(NmtState state) {
  switch (state) {
    case NmtState::kBootUp: return "boot-up";
    case NmtState::kStopped: return "stopped";
    case NmtState::kOperational: return "operational";
    case NmtState::kPreOperational: return "pre-operational";
    case NmtState::kUnknown: return "unknown";
  }
  return "invalid";
}

std::string_view ToString(NmtCommand command) {
  switch (command) {
    case NmtCommand::kStart: return "start";
    case NmtCommand::kStop: return "stop";
    case NmtCommand::kEnterPreOperational: return "enter pre-operational";
    case NmtCommand::kResetNode: return "reset node";
    case NmtCommand::kResetCommunication: return "reset communication";
  }
  return "invalid";
}

std::string_view EmcyErrorClass(uint16_t error_code) {
  if (error_code == kEmcyNoError) return "no error";
  if ((error_code >> 8) == 0xFF) return "device specific";
  switch (error_code >> 12) {
    case 0x1: return "generic";
    case 0x2: return "current";
    case 0x3: return "voltage";
    case 0x4: return "temperature";
    case 0x5: return "device hardware";
    case 0x6: return "device software";
    case 0x7: return "additional modules";
    case 0x8: return "monitoring/communication";
    case 0x9: return "external";
    case 0xF: return "additional functions";
  }
  return "device specific";
}

}  // namespace avs::onboard::drivers::canopen
