#include "onboard/hal/can/cannelloni_codec.h"

#include <algorithm>

namespace avs::onboard::hal {
namespace {

void PutU16(uint8_t* p, uint16_t v) noexcept {
  p[0] = static_cast<uint8_t>(v >> 8);
  p[1] = static_cast<uint8_t>(v);
}
void PutU32(uint8_t* p, uint32_t v) noexcept {
  p[0] = static_cast<uint8_t>(v >> 24);
  p[1] = static_cast<uint8_t>(v >> 16);
  p[2] = static_cast<uint8_t>(v >> 8);
  p[3] = static_cast<uint8_t>(v);
}
uint16_t GetU16(const uint8_t* p) noexcept { return static_cast<uint16_t>((p[0] << 8) | p[1]); }
uint32_t GetU32(const uint8_t* p) noexcept {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

}  // namespace

std::string_view ToString(CannelloniStatus status) {
  switch (status) {
    case CannelloniStatus::kOk: return "ok";
    case CannelloniStatus::kTruncatedHeader: return "truncated header";
    case CannelloniStatus::kBadVersion: return "bad version";
    case CannelloniStatus::kBadOpCode: return "bad op code";
    case CannelloniStatus::kTruncatedFrame: return "truncated frame";
    case CannelloniStatus::kBadLength: return "bad length";
    case CannelloniStatus::kCanFdUnsupported: return "CAN FD unsupported";
    case CannelloniStatus::kBadId: return "bad id";
    case CannelloniStatus::kTrailingBytes: return "trailing bytes";
    case CannelloniStatus::kTooManyFrames: return "too many frames";
    case CannelloniStatus::kBufferTooSmall: return "buffer too small";
    case CannelloniStatus::kInvalidFrame: return "invalid frame";
  }
  return "unknown";
}

CannelloniStatus EncodeCannelloniPacket(uint8_t sequence, std::span<const CanFrame> frames, std::span<uint8_t> out,
                                        size_t* bytes_written) noexcept {
  *bytes_written = 0;
  if (frames.size() > 0xFFFF) return CannelloniStatus::kTooManyFrames;
  size_t total = kCannelloniHeaderSize;
  for (const CanFrame& f : frames) {
    if (!f.IsValid()) return CannelloniStatus::kInvalidFrame;
    total += CannelloniEncodedSize(f);
  }
  if (total > out.size()) return CannelloniStatus::kBufferTooSmall;

  uint8_t* p = out.data();
  p[0] = kCannelloniVersion;
  p[1] = kCannelloniOpData;
  p[2] = sequence;
  PutU16(p + 3, static_cast<uint16_t>(frames.size()));
  p += kCannelloniHeaderSize;
  for (const CanFrame& f : frames) {
    PutU32(p, ToLinuxCanId(f));
    p[4] = f.dlc;
    p += kCannelloniFrameHeaderSize;
    if (!f.rtr()) {
      std::copy_n(f.data.begin(), f.dlc, p);
      p += f.dlc;
    }
  }
  *bytes_written = total;
  return CannelloniStatus::kOk;
}

CannelloniStatus DecodeCannelloniPacket(std::span<const uint8_t> packet, std::span<CanFrame> frames,
                                        CannelloniPacketInfo* info) noexcept {
  info->frame_count = 0;
  if (packet.size() < kCannelloniHeaderSize) return CannelloniStatus::kTruncatedHeader;
  const uint8_t* const begin = packet.data();
  if (begin[0] != kCannelloniVersion) return CannelloniStatus::kBadVersion;
  if (begin[1] != kCannelloniOpData) return CannelloniStatus::kBadOpCode;
  info->sequence = begin[2];
  const size_t count = GetU16(begin + 3);
  if (count > frames.size()) return CannelloniStatus::kTooManyFrames;

  size_t pos = kCannelloniHeaderSize;
  const size_t size = packet.size();
  for (size_t i = 0; i < count; ++i) {
    if (size - pos < kCannelloniFrameHeaderSize) return CannelloniStatus::kTruncatedFrame;
    const uint32_t raw_id = GetU32(begin + pos);
    const uint8_t len = begin[pos + 4];
    pos += kCannelloniFrameHeaderSize;
    if ((len & kCannelloniCanFdFlag) != 0) return CannelloniStatus::kCanFdUnsupported;
    if (len > kCanMaxDlc) return CannelloniStatus::kBadLength;
    CanFrame f;
    if (!FromLinuxCanId(raw_id, &f)) return CannelloniStatus::kBadId;
    f.dlc = len;
    if (!f.rtr()) {
      if (size - pos < len) return CannelloniStatus::kTruncatedFrame;
      std::copy_n(begin + pos, len, f.data.begin());
      pos += len;
    }
    frames[i] = f;
  }
  if (pos != size) return CannelloniStatus::kTrailingBytes;
  info->frame_count = count;
  return CannelloniStatus::kOk;
}

}  // namespace avs::onboard::hal
