// Planning an experiment: the paper's placement rules, the same episodes for
// every method, start poses, determinism per seed, and bad specs.
#include "tools/bench/search/experiment.h"

#include <map>
#include <set>
#include <tuple>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/sim/world/world_file.h"

namespace avs::bench {
namespace {

using ::testing::HasSubstr;

std::shared_ptr<const sim::World> Load(const std::string& name) {
  absl::StatusOr<sim::World> w = sim::LoadWorld("tools/sim/worlds/" + name + ".yaml");
  EXPECT_TRUE(w.ok()) << w.status();
  return std::make_shared<const sim::World>(*std::move(w));
}

ExperimentSpec CasFloor() {
  ExperimentSpec spec;
  spec.methods = {Method::kInformed, Method::kUninformed, Method::kFrontier};
  spec.worlds = {{"cas_floor", Load("cas_floor")}};
  spec.targets = {"cereal_box", "stapler", "mug"};
  spec.starts = 2;
  spec.placements = 4;
  spec.seed = 11;
  return spec;
}

// The category of the room the furniture a placement stands on is in.
sim::RoomCategory RoomOfPlacement(const sim::World& world, const sim::ObjectSpec& placement) {
  const int f = world.FindFurniture(placement.on.value_or(""));
  EXPECT_GE(f, 0) << placement.on.value_or("(free)");
  return world.rooms()[static_cast<size_t>(world.furniture()[static_cast<size_t>(f)].room)].category;
}

TEST(BenchExperimentTest, EveryMethodRunsTheSameEpisodes) {
  const ExperimentSpec spec = CasFloor();
  absl::StatusOr<std::vector<TrialSpec>> trials = PlanTrials(spec);
  ASSERT_TRUE(trials.ok()) << trials.status();
  ASSERT_EQ(trials->size(), 3u * 3u * 2u * 4u);
  // Per episode (target, start, placement): one trial of each method, identical otherwise.
  std::map<std::tuple<std::string, int, int>, std::vector<const TrialSpec*>> episodes;
  for (const TrialSpec& t : *trials) episodes[{t.target, t.start_index, t.placement_index}].push_back(&t);
  ASSERT_EQ(episodes.size(), 3u * 2u * 4u);
  std::set<uint64_t> seeds;
  for (const auto& [key, ts] : episodes) {
    ASSERT_EQ(ts.size(), 3u);
    std::set<Method> methods;
    for (const TrialSpec* t : ts) {
      methods.insert(t->method);
      EXPECT_EQ(t->seed, ts[0]->seed);
      EXPECT_EQ(t->placement.on, ts[0]->placement.on);
      EXPECT_EQ(t->placement.offset.x, ts[0]->placement.offset.x);
      EXPECT_EQ(t->placement.offset.y, ts[0]->placement.offset.y);
      EXPECT_EQ(t->placement.yaw_rad, ts[0]->placement.yaw_rad);
      EXPECT_EQ(t->start.p.x, ts[0]->start.p.x);
      EXPECT_EQ(t->start.yaw_rad, ts[0]->start.yaw_rad);
      EXPECT_EQ(t->map_mode, MapMode::kUnknown);
      EXPECT_EQ(t->time_limit_s, spec.time_limit_s);
    }
    EXPECT_EQ(methods.size(), 3u);
    seeds.insert(ts[0]->seed);
  }
  EXPECT_EQ(seeds.size(), episodes.size());  // every episode has its own seed
}

TEST(BenchExperimentTest, PlacementsFollowThePapersRules) {
  ExperimentSpec spec = CasFloor();
  spec.methods = {Method::kInformed};
  spec.starts = 1;
  spec.placements = 25;
  absl::StatusOr<std::vector<TrialSpec>> trials = PlanTrials(spec);
  ASSERT_TRUE(trials.ok()) << trials.status();
  const sim::World& world = *spec.worlds[0].world;
  std::map<std::string, std::set<sim::RoomCategory>> seen;
  std::set<std::string> mug_furniture;
  for (const TrialSpec& t : *trials) {
    const sim::RoomCategory c = RoomOfPlacement(world, t.placement);
    seen[t.target].insert(c);
    EXPECT_EQ(t.placement.label, *sim::ParseObjectLabel(t.target));
    EXPECT_EQ(t.placement.id, "target");
    if (t.target == "cereal_box") {
      EXPECT_EQ(c, sim::RoomCategory::kKitchen);
    }
    if (t.target == "stapler") {
      EXPECT_TRUE(c == sim::RoomCategory::kOffice || c == sim::RoomCategory::kMeetingRoom);
    }
    if (t.target == "mug") {
      EXPECT_NE(c, sim::RoomCategory::kCorridor);
      mug_furniture.insert(*t.placement.on);
    }
    // The placement makes a valid world.
    EXPECT_TRUE(sim::WithObjects(world, {t.placement}).ok());
  }
  // 25 mugs land on many different surfaces (not one fixed spot).
  EXPECT_GT(mug_furniture.size(), 8u);
  EXPECT_GT(seen["mug"].size(), 1u);
}

TEST(BenchExperimentTest, DeterministicPerSeedAndDifferentAcrossSeeds) {
  ExperimentSpec spec = CasFloor();
  spec.methods = {Method::kInformed};
  absl::StatusOr<std::vector<TrialSpec>> a = PlanTrials(spec);
  absl::StatusOr<std::vector<TrialSpec>> b = PlanTrials(spec);
  spec.seed = 12;
  absl::StatusOr<std::vector<TrialSpec>> c = PlanTrials(spec);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  int differ = 0;
  for (size_t i = 0; i < a->size(); ++i) {
    EXPECT_EQ((*a)[i].seed, (*b)[i].seed);
    EXPECT_EQ((*a)[i].placement.on, (*b)[i].placement.on);
    EXPECT_EQ((*a)[i].placement.offset.x, (*b)[i].placement.offset.x);
    if ((*a)[i].placement.offset.x != (*c)[i].placement.offset.x) ++differ;
  }
  EXPECT_GT(differ, static_cast<int>(a->size()) / 2);
}

TEST(BenchExperimentTest, StartPoses) {
  const std::shared_ptr<const sim::World> world = Load("cas_floor");
  absl::StatusOr<sim::Pose2> first = StartPose(*world, 1, 0);
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->p.x, world->robot_start().p.x);
  EXPECT_EQ(first->p.y, world->robot_start().p.y);
  std::set<double> xs;
  for (int i = 1; i <= 20; ++i) {
    absl::StatusOr<sim::Pose2> s = StartPose(*world, 1, i);
    ASSERT_TRUE(s.ok()) << s.status();
    const int room = world->RoomAt(s->p);
    ASSERT_GE(room, 0);
    EXPECT_EQ(world->rooms()[static_cast<size_t>(room)].category, sim::RoomCategory::kCorridor);
    EXPECT_GE(world->obstacles().DistanceToNearest(s->p, {0.0, 1.5}, 1.0), kStartClearanceM);
    xs.insert(s->p.x);
    absl::StatusOr<sim::Pose2> again = StartPose(*world, 1, i);
    EXPECT_EQ(again->p.x, s->p.x);
  }
  EXPECT_EQ(xs.size(), 20u);
}

TEST(BenchExperimentTest, BadSpecs) {
  ExperimentSpec spec = CasFloor();
  spec.targets = {"monitor"};
  EXPECT_THAT(PlanTrials(spec).status().message(), HasSubstr("'monitor' is not a search target"));
  spec = CasFloor();
  spec.methods.clear();
  EXPECT_EQ(PlanTrials(spec).status().code(), absl::StatusCode::kInvalidArgument);
  spec = CasFloor();
  spec.placements = 0;
  EXPECT_EQ(PlanTrials(spec).status().code(), absl::StatusCode::kInvalidArgument);
  spec = CasFloor();
  spec.time_limit_s = -1;
  EXPECT_EQ(PlanTrials(spec).status().code(), absl::StatusCode::kInvalidArgument);
  // three_rooms has no meeting room but offices: the stapler fits; a world
  // without a kitchen cannot take the cereal box.
  spec = CasFloor();
  spec.worlds = {{"three_rooms", Load("three_rooms")}};
  spec.targets = {"stapler"};
  EXPECT_TRUE(PlanTrials(spec).ok());
  sim::WorldSpec no_kitchen = Load("three_rooms")->spec();
  std::erase_if(no_kitchen.furniture, [](const sim::FurnitureSpec& f) { return f.room == "kitchen"; });
  std::erase_if(no_kitchen.objects,
                [](const sim::ObjectSpec& o) { return o.on.value_or("").rfind("k_", 0) == 0; });
  for (sim::RoomSpec& r : no_kitchen.rooms) {
    if (r.category == sim::RoomCategory::kKitchen) r.category = sim::RoomCategory::kStorage;
  }
  absl::StatusOr<sim::World> built = sim::BuildWorld(no_kitchen);
  ASSERT_TRUE(built.ok()) << built.status();
  spec.worlds = {{"no_kitchen", std::make_shared<const sim::World>(*std::move(built))}};
  spec.targets = {"cereal_box"};
  const absl::Status s = PlanTrials(spec).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(s.message(), HasSubstr("world 'no_kitchen': cannot place the cereal_box"));
}

TEST(BenchExperimentTest, RunTrialsReportsEveryTrialInPlanOrder) {
  // Trials that cannot be set up (known map mode without the world's known map) still come
  // back, in order.
  ExperimentSpec spec = CasFloor();
  spec.methods = {Method::kInformed, Method::kFrontier};
  spec.targets = {"mug"};
  spec.starts = 1;
  spec.placements = 3;
  spec.map_modes = {MapMode::kKnown};
  absl::StatusOr<std::vector<TrialSpec>> trials = PlanTrials(spec);
  ASSERT_TRUE(trials.ok());
  TrialResources resources;  // no detector: every trial is an ERROR before it starts
  size_t calls = 0;
  const std::vector<TrialResult> results =
      RunTrials(*trials, resources, 3, [&](const TrialResult&, size_t done, size_t total) {
        ++calls;
        EXPECT_EQ(total, trials->size());
        EXPECT_LE(done, total);
      });
  ASSERT_EQ(results.size(), trials->size());
  EXPECT_EQ(calls, trials->size());
  for (size_t i = 0; i < results.size(); ++i) {
    EXPECT_EQ(results[i].outcome, "ERROR");
    EXPECT_THAT(results[i].reason, HasSubstr("needs the world's known map"));
    EXPECT_EQ(results[i].spec.method, (*trials)[i].method);
    EXPECT_EQ(results[i].spec.placement_index, (*trials)[i].placement_index);
  }
}

}  // namespace
}  // namespace avs::bench
