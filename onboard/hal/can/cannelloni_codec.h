// Encoder and strict decoder for cannelloni UDP data packets, format version 2
// (github.com/mguentner/cannelloni, doc/udp_format.md), shared by the onboard
// UDP transport and the simulator (DESIGN.md §5 "CAN").
//
// Packet layout, everything big-endian (network byte order):
//
//   header (5 bytes): version u8 (= 2) | op code u8 (DATA = 0) | sequence u8 | frame count u16
//   per frame:        can_id u32 (linux/can.h: CAN_EFF_FLAG, CAN_RTR_FLAG, CAN_ERR_FLAG in
//                     the top bits) | len u8 | data[len]   (RTR frames carry no data bytes)
//
// A len byte with bit 7 set marks a CAN FD frame (followed by a flags byte);
// classic CAN only is supported here, so such packets are rejected.
//
// Invariants of the decoder: it never reads outside the input, never writes
// more than `frames.size()` frames, and either accepts the whole packet (every
// frame valid, no trailing bytes) or rejects it with a reason and delivers no
// frame (frame_count 0; the contents of the output span are then unspecified). All functions are noexcept,
// allocation-free and RT-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "onboard/hal/can/can_frame.h"

namespace avs::onboard::hal {

inline constexpr uint8_t kCannelloniVersion = 2;
inline constexpr uint8_t kCannelloniOpData = 0;
inline constexpr size_t kCannelloniHeaderSize = 5;
inline constexpr size_t kCannelloniFrameHeaderSize = 5;  // can_id + len
inline constexpr uint8_t kCannelloniCanFdFlag = 0x80;    // in the len byte
// Largest encoding of one classic frame.
inline constexpr size_t kCannelloniMaxFrameSize = kCannelloniFrameHeaderSize + kCanMaxDlc;

enum class CannelloniStatus : uint8_t {
  kOk,
  kTruncatedHeader,   // fewer than 5 bytes
  kBadVersion,        // version byte != 2
  kBadOpCode,         // not a DATA packet (ACK/NACK belong to the TCP/SCTP transports)
  kTruncatedFrame,    // a frame header or its data runs past the end of the packet
  kBadLength,         // len > 8 for a classic frame
  kCanFdUnsupported,  // len has the CAN FD bit set
  kBadId,             // standard id above 11 bits, or an impossible flag combination
  kTrailingBytes,     // bytes left after `count` frames
  kTooManyFrames,     // more frames than the caller's buffer (decode) or than 65535 (encode)
  kBufferTooSmall,    // encode: output buffer too small
  kInvalidFrame,      // encode: a frame fails CanFrame::IsValid()
};
inline constexpr size_t kCannelloniStatusCount = 12;

std::string_view ToString(CannelloniStatus status);

// Bytes one frame takes on the wire.
constexpr size_t CannelloniEncodedSize(const CanFrame& frame) noexcept {
  return kCannelloniFrameHeaderSize + (frame.rtr() ? 0 : frame.dlc);
}

// Writes a DATA packet with `frames` into `out`; *bytes_written is the packet
// length on success and 0 otherwise.
CannelloniStatus EncodeCannelloniPacket(uint8_t sequence, std::span<const CanFrame> frames, std::span<uint8_t> out,
                                        size_t* bytes_written) noexcept;

struct CannelloniPacketInfo {
  uint8_t sequence = 0;
  size_t frame_count = 0;  // frames written to the output span
};

// Decodes `packet` into `frames`. On any error *info->frame_count is 0.
CannelloniStatus DecodeCannelloniPacket(std::span<const uint8_t> packet, std::span<CanFrame> frames,
                                        CannelloniPacketInfo* info) noexcept;

}  // namespace avs::onboard::hal
