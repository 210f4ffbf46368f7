#include "onboard/hal/can/can_error.h"

#include <linux/can.h>
#include <linux/can/error.h>

#include <algorithm>

namespace avs::onboard::hal {

bool DecodeCanErrorFrame(const CanFrame& frame, CanErrorInfo* info) noexcept {
  if (!frame.error()) return false;
  CanErrorInfo out;
  const uint32_t c = frame.id & CAN_ERR_MASK;
  out.error_class = c;
  out.tx_timeout = (c & CAN_ERR_TX_TIMEOUT) != 0;
  out.lost_arbitration = (c & CAN_ERR_LOSTARB) != 0;
  out.protocol_violation = (c & CAN_ERR_PROT) != 0;
  out.transceiver = (c & CAN_ERR_TRX) != 0;
  out.no_ack = (c & CAN_ERR_ACK) != 0;
  out.bus_off = (c & CAN_ERR_BUSOFF) != 0;
  out.bus_error = (c & CAN_ERR_BUSERROR) != 0;
  out.restarted = (c & CAN_ERR_RESTARTED) != 0;
  // Bytes past the dlc are not trusted.
  auto byte = [&](size_t i) -> uint8_t { return i < frame.dlc ? frame.data[i] : 0; };
  if ((c & CAN_ERR_CRTL) != 0) {
    const uint8_t d = byte(1);
    out.rx_overflow = (d & CAN_ERR_CRTL_RX_OVERFLOW) != 0;
    out.tx_overflow = (d & CAN_ERR_CRTL_TX_OVERFLOW) != 0;
    out.warning = (d & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0;
    out.passive = (d & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
    out.back_to_active = (d & CAN_ERR_CRTL_ACTIVE) != 0;
  }
  if ((c & CAN_ERR_CNT) != 0 && frame.dlc >= 8) {
    out.has_error_counters = true;
    out.tx_error_count = frame.data[6];
    out.rx_error_count = frame.data[7];
  }
  *info = out;
  return true;
}

CanBusState CanErrorStateTracker::Apply(const CanErrorInfo& info) noexcept {
  if (info.bus_off) {
    state_ = CanBusState::kBusOff;
  } else if (info.restarted || info.back_to_active) {
    state_ = CanBusState::kErrorActive;
  } else if (info.passive) {
    state_ = CanBusState::kErrorPassive;
  } else if (info.warning) {
    if (state_ != CanBusState::kBusOff) state_ = CanBusState::kErrorWarning;
  } else if (info.has_error_counters && state_ != CanBusState::kBusOff) {
    // ISO 11898-1 §12.1.4: warning at 96, error passive at 128.
    const int worst = std::max(info.tx_error_count, info.rx_error_count);
    state_ = worst >= 128  ? CanBusState::kErrorPassive
             : worst >= 96 ? CanBusState::kErrorWarning
                           : CanBusState::kErrorActive;
  }
  return state_;
}

}  // namespace avs::onboard::hal
