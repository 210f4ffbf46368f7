#include "onboard/hal/can/can_bus_interface.h"

namespace avs::onboard::hal {

std::string_view ToString(CanBusState state) {
  switch (state) {
    case CanBusState::kErrorActive: return "error-active";
    case CanBusState::kErrorWarning: return "error-warning";
    case CanBusState::kErrorPassive: return "error-passive";
    case CanBusState::kBusOff: return "bus-off";
    case CanBusState::kStopped: return "stopped";
  }
  return "unknown";
}

std::string_view ToString(CanSendResult result) {
  switch (result) {
    case CanSendResult::kOk: return "ok";
    case CanSendResult::kQueueFull: return "queue-full";
    case CanSendResult::kBusOff: return "bus-off";
    case CanSendResult::kNotActive: return "not-active";
    case CanSendResult::kInvalidFrame: return "invalid-frame";
    case CanSendResult::kIoError: return "io-error";
  }
  return "unknown";
}

std::string_view ToString(CanReceiveResult result) {
  switch (result) {
    case CanReceiveResult::kFrame: return "frame";
    case CanReceiveResult::kEmpty: return "empty";
    case CanReceiveResult::kNotActive: return "not-active";
    case CanReceiveResult::kIoError: return "io-error";
  }
  return "unknown";
}

}  // namespace avs::onboard::hal
