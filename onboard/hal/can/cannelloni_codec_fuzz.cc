// libFuzzer target: any byte string either decodes to frames that re-encode to
// the same bytes, or is rejected; never a crash or an out-of-bounds access.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "onboard/hal/can/cannelloni_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace avs::onboard::hal;
  std::vector<CanFrame> frames(64);
  CannelloniPacketInfo info;
  if (DecodeCannelloniPacket({data, size}, frames, &info) != CannelloniStatus::kOk) return 0;
  std::vector<uint8_t> again(size + 1);
  size_t n = 0;
  if (EncodeCannelloniPacket(info.sequence, std::span<const CanFrame>(frames.data(), info.frame_count), again, &n) !=
          CannelloniStatus::kOk ||
      n != size || std::memcmp(again.data(), data, size) != 0) {
    std::abort();
  }
  return 0;
}
