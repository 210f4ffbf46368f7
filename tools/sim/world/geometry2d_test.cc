#include "tools/sim/world/geometry2d.h"

#include <numbers>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace avs::sim {
namespace {

using ::testing::HasSubstr;

const Polygon kSquare = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
// An L-shaped room: a 4×4 square missing its top-right 2×2 quarter.
const Polygon kEll = {{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}};

TEST(SimPoseTest, ComposeAndInvert) {
  const Pose2 X_a_b{{1, 2}, std::numbers::pi / 2};
  const Vec2 p_a = X_a_b * Vec2{1, 0};
  EXPECT_NEAR(p_a.x, 1, 1e-12);
  EXPECT_NEAR(p_a.y, 3, 1e-12);
  const Pose2 I = X_a_b * X_a_b.Inverse();
  EXPECT_NEAR(I.p.x, 0, 1e-12);
  EXPECT_NEAR(I.p.y, 0, 1e-12);
  EXPECT_NEAR(I.yaw_rad, 0, 1e-12);
  EXPECT_NEAR(WrapAngle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(WrapAngle(-std::numbers::pi / 2 - 4 * std::numbers::pi), -std::numbers::pi / 2, 1e-12);
}

TEST(SimPolygonTest, AreaAndContainment) {
  EXPECT_DOUBLE_EQ(SignedArea(kSquare), 16);
  EXPECT_DOUBLE_EQ(SignedArea(kEll), 12);
  EXPECT_TRUE(PointInPolygon({1, 3}, kEll));
  EXPECT_FALSE(PointInPolygon({3, 3}, kEll));
  EXPECT_NEAR(DistanceToBoundary({1, 1}, kSquare), 1, 1e-12);
}

TEST(SimPolygonTest, ValidatesSimpleCcw) {
  EXPECT_TRUE(ValidateSimpleCcwPolygon(kEll, 0.1).ok());
  Polygon cw(kSquare.rbegin(), kSquare.rend());
  EXPECT_THAT(ValidateSimpleCcwPolygon(cw, 0.1).message(), HasSubstr("clockwise"));
  EXPECT_THAT(ValidateSimpleCcwPolygon({{0, 0}, {1, 0}}, 0.1).message(), HasSubstr("at least 3 vertices"));
  EXPECT_THAT(ValidateSimpleCcwPolygon({{0, 0}, {4, 0}, {4, 0}, {0, 4}}, 0.1).message(), HasSubstr("coincide"));
  EXPECT_THAT(ValidateSimpleCcwPolygon({{0, 0}, {4, 4}, {4, 0}, {0, 4}}, 0.1).message(),
              HasSubstr("self-intersecting"));
  EXPECT_THAT(ValidateSimpleCcwPolygon({{0, 0}, {4, 0}, {2, 0.01}}, 0.1).message(), HasSubstr("degenerate"));
  EXPECT_THAT(ValidateSimpleCcwPolygon({{0, 0}, {4, 0}, {2, 0}, {2, 3}}, 0.1).message(), HasSubstr("fold back"));
}

TEST(SimPolygonTest, TriangulationKeepsArea) {
  for (const Polygon& p : {kSquare, kEll, Polygon{{0, 0}, {2, 0}, {4, 0}, {4, 3}, {0, 3}}}) {
    double area = 0;
    for (const Triangle& t : Triangulate(p)) {
      const double a = SignedArea(Polygon(t.begin(), t.end()));
      EXPECT_GT(a, 0);
      area += a;
    }
    EXPECT_NEAR(area, SignedArea(p), 1e-9);
  }
}

TEST(SimPolygonTest, IntersectionArea) {
  const auto ell = Triangulate(kEll);
  // The missing quarter of the L does not intersect it; a shifted square does by 1 m².
  EXPECT_NEAR(IntersectionArea(ell, Triangulate({{2, 2}, {4, 2}, {4, 4}, {2, 4}})), 0, 1e-12);
  EXPECT_NEAR(IntersectionArea(ell, Triangulate({{1, 1}, {3, 1}, {3, 3}, {1, 3}})), 3, 1e-9);
  // Rooms sharing a wall do not overlap.
  EXPECT_NEAR(IntersectionArea(Triangulate(kSquare), Triangulate({{4, 0}, {8, 0}, {8, 4}, {4, 4}})), 0, 1e-12);
}

TEST(SimPolygonTest, SharedBoundaryMergesCollinearPieces) {
  // The corridor's top edge has a vertex at x = 2 in the middle of the wall it
  // shares with the room above.
  const Polygon corridor = {{0, 0}, {6, 0}, {6, 2}, {2, 2}, {0, 2}};
  const Polygon room = {{1, 2}, {5, 2}, {5, 5}, {1, 5}};
  const auto shared = SharedBoundary(corridor, room, 1e-3);
  ASSERT_EQ(shared.size(), 1u);
  EXPECT_NEAR(Norm(shared[0].b - shared[0].a), 4, 1e-12);
  EXPECT_TRUE(SharedBoundary(kSquare, {{5, 0}, {8, 0}, {8, 4}, {5, 4}}, 1e-3).empty());
}

TEST(SimSegmentTest, IntersectionAndDistance) {
  EXPECT_TRUE(SegmentsIntersect({0, 0}, {2, 2}, {0, 2}, {2, 0}));
  EXPECT_TRUE(SegmentsIntersect({0, 0}, {2, 0}, {2, 0}, {3, 1}));  // touching
  EXPECT_FALSE(SegmentsCrossProperly({0, 0}, {2, 0}, {2, 0}, {3, 1}));
  EXPECT_FALSE(SegmentsIntersect({0, 0}, {1, 0}, {2, 0}, {3, 0}));
  EXPECT_NEAR(SegmentSegmentDistance({0, 0}, {1, 0}, {2, 0}, {3, 0}), 1, 1e-12);
  EXPECT_NEAR(PointSegmentDistance({0.5, 2}, {0, 0}, {1, 0}), 2, 1e-12);
}

}  // namespace
}  // namespace avs::sim
