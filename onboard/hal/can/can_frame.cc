#include "onboard/hal/can/can_frame.h"

#include <cstdio>

namespace avs::onboard::hal {

std::string DebugString(const CanFrame& frame) {
  char buf[64];
  int n = std::snprintf(buf, sizeof(buf), frame.extended() || frame.error() ? "%08X" : "%03X",
                        static_cast<unsigned>(frame.id));
  std::string out(buf, static_cast<size_t>(n));
  if (frame.error()) out += "ERR";
  if (frame.extended()) out += "E";
  out += '#';
  if (frame.rtr()) {
    out += 'R';
    out += std::to_string(frame.dlc);
    return out;
  }
  for (uint8_t b : frame.payload()) {
    std::snprintf(buf, sizeof(buf), "%02X", b);
    out += buf;
  }
  if (frame.dlc > kCanMaxDlc) out += "<bad dlc " + std::to_string(frame.dlc) + ">";
  return out;
}

}  // namespace avs::onboard::hal
