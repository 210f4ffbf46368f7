#include "offboard/views/coverage.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

#include "gtest/gtest.h"
#include "offboard/views/candidates.h"
#include "offboard/views/views_test_util.h"

namespace avs::offboard::views {
namespace {

using fixtures::CasOffice;
using fixtures::CoveredTableTopWeight;
using fixtures::TableRoom;
using fixtures::TableTopWeight;

// The camera 1.4 m south of the table's centre, 1.4 m high, looking at it or away from it.
const View kFacingTable{2.0, 1.6, 1.4, kPi / 2, -0.5};
const View kFacingAway{2.0, 1.6, 1.4, -kPi / 2, -0.5};

TargetDistribution Spread(const fixtures::MappedRoom& room) {
  return SpreadObjectProbability(*room.tree, room.room.bounds, 1.0).value();
}

class CoverageMethodTest : public ::testing::TestWithParam<CoverageMethod> {};

TEST_P(CoverageMethodTest, ViewFacingTheTableCoversItAndOneFacingAwayDoesNot) {
  const auto& room = TableRoom();
  const TargetDistribution d = Spread(room);
  const View views[] = {kFacingTable, kFacingAway};
  auto c = ScoreViews(*room.tree, d, views, CameraModel{}, GetParam());
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->size(), 2u);
  const double table = TableTopWeight(d);
  // The near edge of the table is below the image (1.0 m away, 0.6 m lower); the rest is seen.
  EXPECT_GT(CoveredTableTopWeight(d, (*c)[0]), 0.6 * table);
  EXPECT_GT((*c)[0].weight, 0.5);
  EXPECT_DOUBLE_EQ(CoveredTableTopWeight(d, (*c)[1]), 0.0);
  EXPECT_LT((*c)[1].weight, 0.05);  // a strip of floor and the south wall
  // The reported weight is the sum over the listed targets, which are ascending.
  for (const ViewCoverage& v : *c) {
    double sum = 0.0;
    for (uint32_t i : v.targets) sum += d.cells()[i].weight;
    EXPECT_NEAR(v.weight, sum, 1e-12);
    EXPECT_TRUE(std::is_sorted(v.targets.begin(), v.targets.end()));
  }
}

TEST_P(CoverageMethodTest, DetectionRangeLimitsCoverage) {
  const auto& room = TableRoom();
  const TargetDistribution d = Spread(room);
  CameraModel short_range;
  short_range.max_range_m = 1.0;  // the table top is 1.0-1.9 m away from kFacingTable
  auto c = ScoreViews(*room.tree, d, std::span(&kFacingTable, 1), short_range, GetParam());
  ASSERT_TRUE(c.ok());
  EXPECT_LT(CoveredTableTopWeight(d, (*c)[0]), 0.05 * TableTopWeight(d));
}

TEST_P(CoverageMethodTest, AnOccluderBetweenCameraAndTableBlocksCoverage) {
  const auto& open = TableRoom(false);
  const auto& screened = TableRoom(true);
  const TargetDistribution d_open = Spread(open);
  const TargetDistribution d_screened = Spread(screened);
  // The survey saw the table top from the sides, so it carries the mass in both rooms.
  ASSERT_GT(TableTopWeight(d_screened), 0.4);
  auto c_open = ScoreViews(*open.tree, d_open, std::span(&kFacingTable, 1), CameraModel{}, GetParam());
  auto c_screened = ScoreViews(*screened.tree, d_screened, std::span(&kFacingTable, 1), CameraModel{}, GetParam());
  ASSERT_TRUE(c_open.ok() && c_screened.ok());
  EXPECT_GT(CoveredTableTopWeight(d_open, (*c_open)[0]), 0.6 * TableTopWeight(d_open));
  EXPECT_DOUBLE_EQ(CoveredTableTopWeight(d_screened, (*c_screened)[0]), 0.0);
  // A view from beside the screen still sees the table.
  const View from_the_side{0.6, 3.0, 1.4, 0.0, -0.5};
  auto c_side = ScoreViews(*screened.tree, d_screened, std::span(&from_the_side, 1), CameraModel{}, GetParam());
  ASSERT_TRUE(c_side.ok());
  EXPECT_GT(CoveredTableTopWeight(d_screened, (*c_side)[0]), 0.5 * TableTopWeight(d_screened));
}

TEST_P(CoverageMethodTest, ACameraInsideAnObstacleSeesNothing) {
  const auto& room = TableRoom();
  const TargetDistribution d = Spread(room);
  const View in_the_table_top{2.0, 3.0, 0.74, kPi / 2, -0.5};
  auto c = ScoreViews(*room.tree, d, std::span(&in_the_table_top, 1), CameraModel{}, GetParam());
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_TRUE((*c)[0].targets.empty());
}

TEST_P(CoverageMethodTest, BadInputsAreErrors) {
  const auto& room = TableRoom();
  const TargetDistribution d = Spread(room);
  EXPECT_EQ(ScoreViews(*room.tree, d, {}, CameraModel{}, GetParam()).status().code(),
            absl::StatusCode::kInvalidArgument);
  View nan_view = kFacingTable;
  nan_view.x_m = std::nan("");
  const View views[] = {kFacingTable, nan_view};
  auto r = ScoreViews(*room.tree, d, views, CameraModel{}, GetParam());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("view 1: x_m"), std::string::npos) << r.status();
  const View far_away{1e5, 0.0, 1.4, 0.0, 0.0};  // beyond the 10 cm tree's +-3276 m
  r = ScoreViews(*room.tree, d, std::span(&far_away, 1), CameraModel{}, GetParam());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("outside the octree"), std::string::npos) << r.status();
  const octomap::OcTree empty(0.1);
  EXPECT_EQ(ScoreViews(empty, d, views, CameraModel{}, GetParam()).status().code(), absl::StatusCode::kInvalidArgument);
  const octomap::OcTree coarse_tree(0.2);
  EXPECT_EQ(ScoreViews(coarse_tree, d, std::span(&kFacingTable, 1), CameraModel{}, GetParam()).status().code(),
            absl::StatusCode::kInvalidArgument);
  CameraModel bad_camera;
  bad_camera.max_range_m = 0.2;  // below min_range_m
  EXPECT_EQ(ScoreViews(*room.tree, d, std::span(&kFacingTable, 1), bad_camera, GetParam()).status().code(),
            absl::StatusCode::kInvalidArgument);
}

INSTANTIATE_TEST_SUITE_P(BothMethods, CoverageMethodTest,
                         ::testing::Values(CoverageMethod::kNaiveCastRay, CoverageMethod::kDenseGrid),
                         [](const auto& info) { return std::string(CoverageMethodName(info.param)); });

// The fast scorer must agree with one castRay per target on many real candidates.
TEST(CoverageAgreementTest, DenseGridAgreesWithNaiveCastRayInAFurnishedOffice) {
  const auto& office = CasOffice();
  DistributionOptions o;
  o.unknown_mass_fraction = 0.1;  // rays into unknown space too
  const TargetDistribution d = SpreadObjectProbability(*office.tree, office.room.bounds, 1.0, o).value();
  CandidateOptions co;
  co.num_positions = 12;
  const ReachableFn reachable = office.room.Reachability();
  const std::vector<View> views = SampleCandidateViews(office.room.bounds, reachable, co).value();
  ASSERT_EQ(views.size(), 12u * 8u * 3u);
  CoverageStats naive_stats, fast_stats;
  auto naive = ScoreViews(*office.tree, d, views, CameraModel{}, CoverageMethod::kNaiveCastRay, &naive_stats);
  auto fast = ScoreViews(*office.tree, d, views, CameraModel{}, CoverageMethod::kDenseGrid, &fast_stats);
  ASSERT_TRUE(naive.ok() && fast.ok());
  EXPECT_EQ(naive_stats.frustum_targets, fast_stats.frustum_targets);
  EXPECT_LT(fast_stats.rays_cast, naive_stats.rays_cast);  // the per-position cache at work
  int64_t covered_pairs = 0, differing_pairs = 0;
  double covered_weight = 0.0;
  for (size_t v = 0; v < views.size(); ++v) {
    const auto& a = (*naive)[v].targets;
    const auto& b = (*fast)[v].targets;
    std::vector<uint32_t> diff;
    std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(diff));
    covered_pairs += static_cast<int64_t>(a.size());
    differing_pairs += static_cast<int64_t>(diff.size());
    covered_weight += (*naive)[v].weight;
    EXPECT_NEAR((*naive)[v].weight, (*fast)[v].weight, 1e-3) << "view " << v;
  }
  EXPECT_GT(covered_pairs, 10000);  // the comparison is not vacuous
  EXPECT_GT(covered_weight, 1.0);
  EXPECT_LE(differing_pairs, covered_pairs / 1000) << differing_pairs << " of " << covered_pairs << " differ";
}

}  // namespace
}  // namespace avs::offboard::views
