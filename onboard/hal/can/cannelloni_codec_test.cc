#include "onboard/hal/can/cannelloni_codec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace avs::onboard::hal {
namespace {

using ::testing::ElementsAre;
using ::testing::ElementsAreArray;

std::vector<uint8_t> Encode(uint8_t seq, const std::vector<CanFrame>& frames) {
  std::vector<uint8_t> out(kCannelloniHeaderSize + frames.size() * kCannelloniMaxFrameSize);
  size_t n = 0;
  EXPECT_EQ(EncodeCannelloniPacket(seq, frames, out, &n), CannelloniStatus::kOk);
  out.resize(n);
  return out;
}

CannelloniStatus Decode(const std::vector<uint8_t>& packet, std::vector<CanFrame>* frames, uint8_t* seq = nullptr,
                        size_t capacity = 64) {
  frames->assign(capacity, CanFrame{});
  CannelloniPacketInfo info;
  const CannelloniStatus s = DecodeCannelloniPacket(packet, *frames, &info);
  frames->resize(info.frame_count);
  if (seq != nullptr) *seq = info.sequence;
  return s;
}

std::vector<CanFrame> SampleFrames() {
  std::vector<CanFrame> frames;
  frames.push_back(CanFrame::Standard(0x000, {0x01, 0x05}));  // NMT start node 5
  frames.push_back(CanFrame::Standard(0x7FF, {}));
  frames.push_back(CanFrame::Standard(0x181, {1, 2, 3, 4, 5, 6, 7, 8}));
  CanFrame ext;
  ext.id = 0x1ABCDE0F;
  ext.flags = CanFrame::kExtended;
  ext.dlc = 3;
  ext.data = {9, 8, 7};
  frames.push_back(ext);
  CanFrame rtr;
  rtr.id = 0x705;
  rtr.flags = CanFrame::kRtr;
  rtr.dlc = 1;
  frames.push_back(rtr);
  CanFrame err;
  err.id = 0x40;  // CAN_ERR_BUSOFF
  err.flags = CanFrame::kError;
  err.dlc = 8;
  frames.push_back(err);
  return frames;
}

TEST(CannelloniCodecTest, EncodesTheDocumentedLayout) {
  const auto packet = Encode(0x2A, {CanFrame::Standard(0x181, {0xAA, 0xBB})});
  EXPECT_THAT(packet, ElementsAre(2, 0, 0x2A, 0x00, 0x01,  // version, DATA, seq, count (BE)
                                  0x00, 0x00, 0x01, 0x81,  // can_id (BE)
                                  0x02,                    // len
                                  0xAA, 0xBB));
}

TEST(CannelloniCodecTest, ExtendedRtrAndErrorFlagsUseLinuxBits) {
  const auto frames = SampleFrames();
  const auto packet = Encode(0, {frames[3], frames[4], frames[5]});
  // Extended: EFF flag in the top bit, then len and 3 data bytes.
  EXPECT_THAT(std::vector<uint8_t>(packet.begin() + 5, packet.begin() + 13),
              ElementsAre(0x9A, 0xBC, 0xDE, 0x0F, 3, 9, 8, 7));
  // RTR: flag bit, len = requested dlc, no data bytes.
  EXPECT_THAT(std::vector<uint8_t>(packet.begin() + 13, packet.begin() + 18), ElementsAre(0x40, 0x00, 0x07, 0x05, 1));
  // Error frame: ERR flag.
  EXPECT_EQ(packet[18], 0x20);
  EXPECT_EQ(packet.size(), 5u + 8u + 5u + 13u);
}

TEST(CannelloniCodecTest, RoundTripPreservesEveryFrameAndSequence) {
  const auto frames = SampleFrames();
  for (int seq : {0, 1, 127, 255}) {
    std::vector<CanFrame> out;
    uint8_t got_seq = 0;
    ASSERT_EQ(Decode(Encode(static_cast<uint8_t>(seq), frames), &out, &got_seq), CannelloniStatus::kOk);
    EXPECT_EQ(got_seq, seq);
    EXPECT_THAT(out, ElementsAreArray(frames));
  }
}

TEST(CannelloniCodecTest, RoundTripEveryDlc) {
  for (uint8_t dlc = 0; dlc <= 8; ++dlc) {
    CanFrame f = CanFrame::Standard(0x200 + dlc, {});
    f.dlc = dlc;
    for (uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<uint8_t>(0xF0 + i);
    std::vector<CanFrame> out;
    ASSERT_EQ(Decode(Encode(dlc, {f}), &out), CannelloniStatus::kOk);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0], f);
  }
}

TEST(CannelloniCodecTest, EmptyPacketIsValid) {
  std::vector<CanFrame> out;
  EXPECT_EQ(Decode({2, 0, 9, 0, 0}, &out), CannelloniStatus::kOk);
  EXPECT_TRUE(out.empty());
}

TEST(CannelloniCodecTest, RejectsTruncatedHeader) {
  std::vector<CanFrame> out;
  EXPECT_EQ(Decode({}, &out), CannelloniStatus::kTruncatedHeader);
  EXPECT_EQ(Decode({2, 0, 0, 0}, &out), CannelloniStatus::kTruncatedHeader);
}

TEST(CannelloniCodecTest, RejectsBadVersion) {
  std::vector<CanFrame> out;
  for (uint8_t v : {0, 1, 3, 0xFF}) EXPECT_EQ(Decode({v, 0, 0, 0, 0}, &out), CannelloniStatus::kBadVersion);
}

TEST(CannelloniCodecTest, RejectsNonDataOpCodes) {
  std::vector<CanFrame> out;
  for (uint8_t op : {1, 2, 7}) EXPECT_EQ(Decode({2, op, 0, 0, 0}, &out), CannelloniStatus::kBadOpCode);
}

TEST(CannelloniCodecTest, RejectsCountLargerThanPayload) {
  auto packet = Encode(0, {CanFrame::Standard(0x181, {1})});
  packet[4] = 2;  // claims two frames, holds one
  std::vector<CanFrame> out;
  EXPECT_EQ(Decode(packet, &out), CannelloniStatus::kTruncatedFrame);
  EXPECT_TRUE(out.empty()) << "no frame of a rejected packet is delivered";
}

TEST(CannelloniCodecTest, RejectsEveryTruncationOfAValidPacket) {
  const auto packet = Encode(3, SampleFrames());
  for (size_t n = 0; n < packet.size(); ++n) {
    std::vector<CanFrame> out;
    const CannelloniStatus s = Decode(std::vector<uint8_t>(packet.begin(), packet.begin() + n), &out);
    EXPECT_NE(s, CannelloniStatus::kOk) << "prefix of " << n << " bytes";
    EXPECT_TRUE(out.empty());
    EXPECT_EQ(s, n < 5 ? CannelloniStatus::kTruncatedHeader : CannelloniStatus::kTruncatedFrame) << n;
  }
}

TEST(CannelloniCodecTest, RejectsBadLength) {
  std::vector<CanFrame> out;
  for (uint8_t len : {9, 15, 64, 0x7F}) {
    std::vector<uint8_t> p = {2, 0, 0, 0, 1, 0, 0, 1, 0x81, len};
    p.resize(p.size() + (len & 0x7F), 0);
    EXPECT_EQ(Decode(p, &out), CannelloniStatus::kBadLength) << int{len};
  }
}

TEST(CannelloniCodecTest, RejectsCanFdFrames) {
  std::vector<CanFrame> out;
  // len | 0x80, flags byte, 2 data bytes.
  EXPECT_EQ(Decode({2, 0, 0, 0, 1, 0, 0, 1, 0x81, 0x82, 0x00, 1, 2}, &out), CannelloniStatus::kCanFdUnsupported);
}

TEST(CannelloniCodecTest, RejectsImpossibleIds) {
  std::vector<CanFrame> out;
  // Standard frame with id 0x800 (12 bits).
  EXPECT_EQ(Decode({2, 0, 0, 0, 1, 0x00, 0x00, 0x08, 0x00, 0}, &out), CannelloniStatus::kBadId);
  // Error frame that claims to be extended.
  EXPECT_EQ(Decode({2, 0, 0, 0, 1, 0xA0, 0x00, 0x00, 0x40, 0}, &out), CannelloniStatus::kBadId);
}

TEST(CannelloniCodecTest, RejectsTrailingBytes) {
  auto packet = Encode(0, {CanFrame::Standard(0x181, {1})});
  packet.push_back(0);
  std::vector<CanFrame> out;
  EXPECT_EQ(Decode(packet, &out), CannelloniStatus::kTrailingBytes);
  EXPECT_TRUE(out.empty());
}

TEST(CannelloniCodecTest, RejectsMoreFramesThanTheCallerCanTake) {
  const auto packet = Encode(0, SampleFrames());
  std::vector<CanFrame> out;
  EXPECT_EQ(Decode(packet, &out, nullptr, SampleFrames().size() - 1), CannelloniStatus::kTooManyFrames);
  EXPECT_EQ(Decode(packet, &out, nullptr, SampleFrames().size()), CannelloniStatus::kOk);
}

TEST(CannelloniCodecTest, EncodeChecksBufferAndFrames) {
  const auto frames = SampleFrames();
  std::vector<uint8_t> small(10);
  size_t n = 99;
  EXPECT_EQ(EncodeCannelloniPacket(0, frames, small, &n), CannelloniStatus::kBufferTooSmall);
  EXPECT_EQ(n, 0u);
  CanFrame bad = CanFrame::Standard(0x900, {});
  std::vector<uint8_t> big(64);
  EXPECT_EQ(EncodeCannelloniPacket(0, std::span<const CanFrame>(&bad, 1), big, &n), CannelloniStatus::kInvalidFrame);
}

// Random bytes never crash the decoder; whatever it accepts re-encodes to the
// same bytes (the format has a single encoding per packet).
TEST(CannelloniCodecTest, RandomInputIsRejectedOrCanonical) {
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> length(0, 64);
  size_t accepted = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    std::vector<uint8_t> p(static_cast<size_t>(length(rng)));
    for (auto& b : p) b = static_cast<uint8_t>(byte(rng));
    // Bias towards plausible headers so the frame parser is exercised.
    if (p.size() >= 5 && iter % 2 == 0) {
      p[0] = 2;
      p[1] = 0;
      p[3] = 0;
      p[4] = static_cast<uint8_t>(p[4] % 4);
    }
    std::vector<CanFrame> out;
    uint8_t seq = 0;
    if (Decode(p, &out, &seq) == CannelloniStatus::kOk) {
      ++accepted;
      EXPECT_EQ(Encode(seq, out), p);
    }
  }
  EXPECT_GT(accepted, 0u);
}

}  // namespace
}  // namespace avs::onboard::hal
