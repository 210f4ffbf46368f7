#include "onboard/hal/can/can_frame.h"

#include <gtest/gtest.h>

#include "onboard/hal/can/can_frame_buffer.h"

namespace avs::onboard::hal {
namespace {

TEST(CanFrameTest, ValidityFollowsIdWidthAndDlc) {
  EXPECT_TRUE(CanFrame::Standard(0x7FF, {}).IsValid());
  EXPECT_FALSE(CanFrame::Standard(0x800, {}).IsValid());
  CanFrame ext;
  ext.id = 0x1FFFFFFF;
  ext.flags = CanFrame::kExtended;
  EXPECT_TRUE(ext.IsValid());
  ext.id = 0x20000000;
  EXPECT_FALSE(ext.IsValid());
  CanFrame f = CanFrame::Standard(0x123, {1, 2});
  f.dlc = 9;
  EXPECT_FALSE(f.IsValid());
  f.dlc = 8;
  f.flags = 0x80;  // unknown flag
  EXPECT_FALSE(f.IsValid());
  CanFrame err;
  err.flags = CanFrame::kError;
  err.id = 0x40;
  EXPECT_TRUE(err.IsValid());
  err.flags |= CanFrame::kExtended;
  EXPECT_FALSE(err.IsValid());
}

TEST(CanFrameTest, StandardTakesAtMostEightBytes) {
  const CanFrame f = CanFrame::Standard(0x10, {1, 2, 3, 4, 5, 6, 7, 8, 9});
  EXPECT_EQ(f.dlc, 8);
  EXPECT_EQ(f.data[7], 8);
}

TEST(CanFrameTest, EqualityIgnoresBytesPastDlc) {
  CanFrame a = CanFrame::Standard(0x181, {1, 2});
  CanFrame b = a;
  b.data[5] = 0xEE;
  EXPECT_EQ(a, b);
  b.data[1] = 0;
  EXPECT_NE(a, b);
  CanFrame r1, r2;
  r1.flags = r2.flags = CanFrame::kRtr;
  r1.dlc = r2.dlc = 4;
  r1.data[0] = 9;
  EXPECT_EQ(r1, r2);  // RTR frames carry no data
}

TEST(CanFrameTest, LinuxCanIdRoundTrip) {
  CanFrame f;
  f.id = 0x12345678 & kCanExtendedIdMask;
  f.flags = CanFrame::kExtended | CanFrame::kRtr;
  const uint32_t raw = ToLinuxCanId(f);
  EXPECT_EQ(raw, 0x80000000U | 0x40000000U | f.id);
  CanFrame g;
  ASSERT_TRUE(FromLinuxCanId(raw, &g));
  EXPECT_EQ(g.id, f.id);
  EXPECT_EQ(g.flags, f.flags);

  EXPECT_EQ(ToLinuxCanId(CanFrame::Standard(0x181, {})), 0x181U);
  CanFrame bad;
  EXPECT_FALSE(FromLinuxCanId(0x00000800U, &bad)) << "standard id with bit 11 set";
  EXPECT_FALSE(FromLinuxCanId(kLinuxCanErrFlag | kLinuxCanEffFlag | 1, &bad));
  EXPECT_FALSE(FromLinuxCanId(kLinuxCanErrFlag | kLinuxCanRtrFlag | 1, &bad));
  EXPECT_TRUE(FromLinuxCanId(kLinuxCanErrFlag | 0x40, &bad));
  EXPECT_TRUE(bad.error());
}

TEST(CanFrameTest, DebugStringLooksLikeCandump) {
  EXPECT_EQ(DebugString(CanFrame::Standard(0x181, {0x37, 0x02})), "181#3702");
  CanFrame ext;
  ext.id = 0x1ABCDEF;
  ext.flags = CanFrame::kExtended;
  EXPECT_EQ(DebugString(ext), "01ABCDEFE#");
  CanFrame rtr;
  rtr.id = 0x701;
  rtr.flags = CanFrame::kRtr;
  rtr.dlc = 1;
  EXPECT_EQ(DebugString(rtr), "701#R1");
}

TEST(CanFrameBufferTest, RefusesPastCapacityAndCounts) {
  CanFrameBuffer buf(2);
  EXPECT_TRUE(buf.Push(CanFrame::Standard(1, {})));
  EXPECT_TRUE(buf.Push(CanFrame::Standard(2, {})));
  EXPECT_FALSE(buf.Push(CanFrame::Standard(3, {})));
  EXPECT_EQ(buf.size(), 2u);
  EXPECT_EQ(buf.overflows(), 1u);
  EXPECT_EQ(buf.frames()[1].id, 2u);
  buf.Clear();
  EXPECT_TRUE(buf.empty());
}

}  // namespace
}  // namespace avs::onboard::hal
