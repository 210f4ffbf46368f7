// End to end: the whole stack on simulated time (the robot's control loop and
// CAN drives, laser, cameras, the real detector; the server's world model,
// semantics, planner and executive) finds a cereal box on the kitchen table of
// three_rooms, and reports where it is; the oracle, on the same episode, finds
// it too and is a lower bound: no longer a path, no more time.
#include "tools/bench/search/trial.h"

#include <cmath>
#include <iostream>
#include <memory>

#include "gtest/gtest.h"
#include "tools/bench/search/experiment.h"
#include "tools/sim/world/world_file.h"

namespace avs::bench {
namespace {

class BenchTrialTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<TrialResources> res = LoadTrialResources("firmware_config/robot.yaml");
    ASSERT_TRUE(res.ok()) << res.status();
    resources_ = new TrialResources(*std::move(res));
    absl::StatusOr<sim::World> world = sim::LoadWorld("tools/sim/worlds/three_rooms.yaml");
    ASSERT_TRUE(world.ok()) << world.status();
    world_ = new std::shared_ptr<const sim::World>(std::make_shared<const sim::World>(*std::move(world)));
  }
  static void TearDownTestSuite() {
    delete informed_;
    delete resources_;
    delete world_;
  }

  // The informed search of the episode, run once for the tests that need it.
  static const TrialResult& Informed() {
    if (informed_ == nullptr) {
      informed_ = new TrialResult(RunTrial(CerealBoxOnKitchenTable(Method::kInformed), *resources_));
      std::cout << TrialJsonLine(*informed_).substr(0, 1500) << "...\n";
    }
    return *informed_;
  }

  static TrialSpec CerealBoxOnKitchenTable(Method method) {
    TrialSpec spec;
    spec.method = method;
    spec.world = "three_rooms";
    spec.base_world = *world_;
    spec.target = "cereal_box";
    // In the kitchen, just inside its door, facing the counter: the search must map
    // the room, categorise it, plan views and detect the box on the table.
    spec.start = sim::Pose2{{7.5, 3.2}, -M_PI / 2};
    spec.placement.id = "target";
    spec.placement.label = sim::ObjectLabel::kCerealBox;
    spec.placement.on = "k_table";
    spec.placement.offset = {0.1, 0.05};
    spec.placement.yaw_rad = 0.3;
    spec.seed = 7;
    spec.time_limit_s = 600;
    return spec;
  }

  static TrialResources* resources_;
  static std::shared_ptr<const sim::World>* world_;
  static TrialResult* informed_;
};

TrialResult* BenchTrialTest::informed_ = nullptr;
TrialResources* BenchTrialTest::resources_ = nullptr;
std::shared_ptr<const sim::World>* BenchTrialTest::world_ = nullptr;

TEST_F(BenchTrialTest, InformedFindsTheCerealBoxOnTheKitchenTable) {
  const TrialResult& r = Informed();
  ASSERT_EQ(r.outcome, "FOUND") << r.reason;
  ASSERT_TRUE(r.found_position.has_value());
  EXPECT_LT(r.found_error_m, 0.5);
  EXPECT_TRUE(r.correct);
  // The table stands at (6.0, 2.5), 0.75 m high: the box is on it, in the world frame.
  EXPECT_NEAR(r.target_position[0], 6.1, 0.05);
  EXPECT_NEAR(r.target_position[1], 2.55, 0.05);
  EXPECT_NEAR(r.target_position[2], 0.75 + 0.29 / 2, 0.02);
  EXPECT_GT(r.views, 0);
  EXPECT_GT(r.decisions, 0);
  EXPECT_LT(r.time_s, r.spec.time_limit_s);
  EXPECT_EQ(r.telemetry_rejected, 0u);
  EXPECT_EQ(r.commands_rejected, 0u);
  EXPECT_EQ(r.camera_errors, 0u);
}

TEST_F(BenchTrialTest, OracleIsALowerBoundOfInformedOnTheSameEpisode) {
  const TrialResult oracle = RunTrial(CerealBoxOnKitchenTable(Method::kOracle), *resources_);
  std::cout << TrialJsonLine(oracle).substr(0, 1500) << "...\n";
  ASSERT_EQ(oracle.outcome, "FOUND") << oracle.reason;
  EXPECT_TRUE(oracle.correct) << oracle.found_error_m;
  EXPECT_EQ(oracle.target_position, Informed().target_position);
  ASSERT_EQ(Informed().outcome, "FOUND") << Informed().reason;
  EXPECT_LE(oracle.trajectory_m, Informed().trajectory_m);
  EXPECT_LE(oracle.time_s, Informed().time_s);
  EXPECT_LE(oracle.views, Informed().views);
}

// The quick preset's episode (from the corridor's west end, the box placed by the
// episode seed): the informed search explores; the oracle drives straight to a view.
TEST_F(BenchTrialTest, OracleIsALowerBoundOfInformedOnTheQuickEpisode) {
  ExperimentSpec spec;
  spec.methods = {Method::kInformed, Method::kOracle};
  spec.worlds = {{"three_rooms", *world_}};
  spec.targets = {"cereal_box"};
  spec.time_limit_s = 900;
  absl::StatusOr<std::vector<TrialSpec>> trials = PlanTrials(spec);
  ASSERT_TRUE(trials.ok()) << trials.status();
  ASSERT_EQ(trials->size(), 2u);
  const std::vector<TrialResult> results = RunTrials(*trials, *resources_, 2);
  const TrialResult& informed = results[0];
  const TrialResult& oracle = results[1];
  ASSERT_EQ(oracle.spec.method, Method::kOracle);
  std::cout << TrialJsonLine(oracle).substr(0, 800) << "...\n";
  ASSERT_EQ(oracle.outcome, "FOUND") << oracle.reason;
  EXPECT_TRUE(oracle.correct);
  const double straight = std::hypot(oracle.target_position[0] - oracle.spec.start.p.x,
                                     oracle.target_position[1] - oracle.spec.start.p.y);
  EXPECT_GE(oracle.trajectory_m, straight - resources_->oracle.camera.max_range_m);
  if (informed.outcome != "FOUND") GTEST_SKIP() << "the informed search did not find it: " << informed.reason;
  std::cout << "informed " << informed.trajectory_m << " m " << informed.time_s << " s; oracle " << oracle.trajectory_m
            << " m " << oracle.time_s << " s\n";
  EXPECT_LE(oracle.trajectory_m, informed.trajectory_m);
  EXPECT_LE(oracle.time_s, informed.time_s);
}

}  // namespace
}  // namespace avs::bench
