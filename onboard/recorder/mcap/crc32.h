// CRC-32 as MCAP uses it (ISO-HDLC / zlib / PNG: reflected polynomial 0xEDB88320,
// initial value and final XOR 0xFFFFFFFF), computed incrementally.
//
// Crc32 over "123456789" is 0xCBF43926. Slicing-by-8, so checksumming a recording
// costs far less than writing it.
#pragma once

#include <cstdint>
#include <string_view>

namespace avs::onboard::recorder::mcap {

class Crc32 {
 public:
  void Update(std::string_view bytes) { state_ = Extend(state_, bytes); }
  uint32_t value() const { return state_ ^ 0xFFFFFFFFu; }

  // CRC of one buffer.
  static uint32_t Of(std::string_view bytes) { return Extend(0xFFFFFFFFu, bytes) ^ 0xFFFFFFFFu; }

 private:
  // Advances the raw (pre-final-XOR) register over `bytes`.
  static uint32_t Extend(uint32_t state, std::string_view bytes);

  uint32_t state_ = 0xFFFFFFFFu;
};

}  // namespace avs::onboard::recorder::mcap
