#include "onboard/drivers/canopen/pdo.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace avs::onboard::drivers::canopen {
namespace {

using ::testing::HasSubstr;

TEST(PdoTest, DefaultLayoutUsesPredefinedCobIds) {
  const PdoLayout l = DefaultPdoLayout(3);
  ASSERT_EQ(l.rpdos.size(), 1u);
  EXPECT_EQ(l.rpdos[0].cob_id, 0x203u);
  EXPECT_EQ(PdoLength(l.rpdos[0]), 6);
  ASSERT_EQ(l.tpdos.size(), 2u);
  EXPECT_EQ(l.tpdos[0].cob_id, 0x183u);
  EXPECT_EQ(l.tpdos[1].cob_id, 0x283u);
  EXPECT_EQ(CheckPdoLayout(l), "");
}

TEST(PdoTest, RpdoBytesAreLittleEndianAtTheirOffsets) {
  const PdoMapping m{0x201, {{PdoObject::kControlword, 0}, {PdoObject::kTargetVelocity, 2}}};
  const CanFrame f = PackRpdo(m, {0x000F, -2});
  EXPECT_EQ(f, CanFrame::Standard(0x201, {0x0F, 0x00, 0xFE, 0xFF, 0xFF, 0xFF}));
  RxPdoValues v;
  uint8_t present = 0;
  ASSERT_TRUE(UnpackRpdo(m, f, &v, &present));
  EXPECT_EQ(v.controlword, 0x000F);
  EXPECT_EQ(v.target_velocity, -2);
  EXPECT_EQ(present, PdoBit(PdoObject::kControlword) | PdoBit(PdoObject::kTargetVelocity));
}

TEST(PdoTest, TpdoRoundTripWithGapsAndReordering) {
  const PdoMapping m{0x381, {{PdoObject::kPositionActual, 4}, {PdoObject::kStatusword, 0}}};
  EXPECT_EQ(PdoLength(m), 8);
  const CanFrame f = PackTpdo(m, {0x0637, 123, -100000});
  EXPECT_EQ(f.dlc, 8);
  EXPECT_EQ(f.data[2], 0) << "gap stays zero";
  TxPdoValues v;
  uint8_t present = 0;
  ASSERT_TRUE(UnpackTpdo(m, f, &v, &present));
  EXPECT_EQ(v.statusword, 0x0637);
  EXPECT_EQ(v.position_actual, -100000);
  EXPECT_EQ(v.velocity_actual, 0) << "not mapped here";
  EXPECT_EQ(present & PdoBit(PdoObject::kVelocityActual), 0);
}

TEST(PdoTest, ShortOrForeignFramesAreNotProcessed) {
  const PdoMapping m{0x181, {{PdoObject::kStatusword, 0}, {PdoObject::kVelocityActual, 2}}};
  TxPdoValues v;
  uint8_t present = 0;
  EXPECT_FALSE(UnpackTpdo(m, CanFrame::Standard(0x181, {0x37, 0x06, 1}), &v, &present));
  EXPECT_FALSE(UnpackTpdo(m, CanFrame::Standard(0x182, {0, 0, 0, 0, 0, 0}), &v, &present));
  EXPECT_EQ(present, 0);
  EXPECT_TRUE(UnpackTpdo(m, CanFrame::Standard(0x181, {0x37, 0x06, 1, 0, 0, 0, 9, 9}), &v, &present))
      << "longer than the mapping is fine";
}

TEST(PdoTest, MappingChecks) {
  EXPECT_THAT(CheckPdoMapping({0x201, {{PdoObject::kStatusword, 0}}}, true), HasSubstr("cannot be mapped into a RPDO"));
  EXPECT_THAT(CheckPdoMapping({0x201, {{PdoObject::kTargetVelocity, 5}}}, true), HasSubstr("does not fit in 8 bytes"));
  EXPECT_THAT(CheckPdoMapping({0x201, {{PdoObject::kControlword, 0}, {PdoObject::kTargetVelocity, 1}}}, true),
              HasSubstr("overlaps"));
  EXPECT_THAT(CheckPdoMapping({0x601, {{PdoObject::kControlword, 0}}}, true), HasSubstr("outside the PDO range"));
  EXPECT_THAT(CheckPdoMapping({0x201, {}}, true), HasSubstr("at least one object"));
  PdoLayout l = DefaultPdoLayout(1);
  l.tpdos.pop_back();
  EXPECT_THAT(CheckPdoLayout(l), HasSubstr("position_actual (0x6064) must be mapped exactly once, found 0"));
  l = DefaultPdoLayout(1);
  l.tpdos[1].entries.push_back({PdoObject::kStatusword, 4});
  EXPECT_THAT(CheckPdoLayout(l), HasSubstr("statusword (0x6041) must be mapped exactly once, found 2"));
}

}  // namespace
}  // namespace avs::onboard::drivers::canopen
