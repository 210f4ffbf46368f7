// Planning an experiment: the paper's placement rules, the same episodes for
// every method, start poses, determinism per seed, bad specs, episodes skipped
// where a target cannot be placed, and the generated worlds.
#include "tools/bench/search/experiment.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "gmock/gmock.h"
#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "tools/bench/search/known_maps.h"
#include "tools/sim/world/world_file.h"
#include "tools/sim/worldgen/worldgen.h"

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

// three_rooms with its kitchen turned into a bare storage room: no place for a cereal box.
std::shared_ptr<const sim::World> NoKitchen() {
  sim::WorldSpec spec = Load("three_rooms")->spec();
  spec.name = "no_kitchen";
  std::erase_if(spec.furniture, [](const sim::FurnitureSpec& f) { return f.room == "kitchen"; });
  std::erase_if(spec.objects, [](const sim::ObjectSpec& o) { return o.on.value_or("").rfind("k_", 0) == 0; });
  for (sim::RoomSpec& r : spec.rooms) {
    if (r.category == sim::RoomCategory::kKitchen) r.category = sim::RoomCategory::kStorage;
  }
  absl::StatusOr<sim::World> built = sim::BuildWorld(spec);
  EXPECT_TRUE(built.ok()) << built.status();
  return built.ok() ? std::make_shared<const sim::World>(*std::move(built)) : nullptr;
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
  spec.worlds = {{"no_kitchen", NoKitchen()}};
  spec.targets = {"cereal_box"};
  const absl::Status s = PlanTrials(spec).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(s.message(), HasSubstr("world 'no_kitchen': cannot place the cereal_box"));
}

// With a list for them, unplaceable episodes are skipped with a note and the rest planned.
TEST(BenchExperimentTest, UnplaceableTargetsAreSkippedWithANote) {
  ExperimentSpec spec = CasFloor();  // 3 methods, 3 targets, 2 starts, 4 placements
  spec.worlds.push_back({"no_kitchen", NoKitchen()});
  std::vector<SkippedEpisodes> skipped;
  absl::StatusOr<std::vector<TrialSpec>> trials = PlanTrials(spec, &skipped);
  ASSERT_TRUE(trials.ok()) << trials.status();
  // cas_floor: 3 targets x 8 episodes; no_kitchen: stapler and mug only.
  EXPECT_EQ(trials->size(), 3u * (3u * 8u + 2u * 8u));
  ASSERT_EQ(skipped.size(), 1u);
  EXPECT_EQ(skipped[0].world, "no_kitchen");
  EXPECT_EQ(skipped[0].target, "cereal_box");
  EXPECT_EQ(skipped[0].episodes, 8);
  EXPECT_THAT(skipped[0].reason, HasSubstr("no support surface for a cereal_box"));
  for (const TrialSpec& t : *trials) EXPECT_FALSE(t.world == "no_kitchen" && t.target == "cereal_box");
  // Nothing placeable at all: an empty plan, every episode noted.
  spec.worlds.erase(spec.worlds.begin());
  spec.targets = {"cereal_box"};
  skipped.clear();
  trials = PlanTrials(spec, &skipped);
  ASSERT_TRUE(trials.ok());
  EXPECT_TRUE(trials->empty());
  ASSERT_EQ(skipped.size(), 1u);
  EXPECT_EQ(skipped[0].episodes, 8);
}

// A placement the check refuses is drawn again from the episode's stream: the
// plan keeps its size, no refused placement is in it, placements the check
// accepts stay as they were, and a check that refuses everything leaves the
// episodes out with its reason.
TEST(BenchExperimentTest, PlacementsTheCheckRefusesAreDrawnAgain) {
  ExperimentSpec spec = CasFloor();
  spec.methods = {Method::kInformed};
  absl::StatusOr<std::vector<TrialSpec>> plain = PlanTrials(spec);
  ASSERT_TRUE(plain.ok()) << plain.status();
  int checked = 0;
  spec.placement_check = [&](const WorldEntry& w, const sim::Pose2&, const sim::ObjectSpec& p) {
    ++checked;
    EXPECT_EQ(w.name, "cas_floor");
    const std::string on = p.on.value_or("");
    return on.find("desk") == std::string::npos ? absl::OkStatus() : absl::FailedPreconditionError("on a desk");
  };
  absl::StatusOr<std::vector<TrialSpec>> checked_plan = PlanTrials(spec);
  ASSERT_TRUE(checked_plan.ok()) << checked_plan.status();
  ASSERT_EQ(checked_plan->size(), plain->size());
  int redrawn = 0;
  for (size_t i = 0; i < plain->size(); ++i) {
    const TrialSpec& a = (*plain)[i];
    const TrialSpec& b = (*checked_plan)[i];
    EXPECT_EQ(b.placement.on.value_or("").find("desk"), std::string::npos) << b.placement.on.value_or("");
    EXPECT_EQ(a.seed, b.seed) << "the episode's seed does not change";
    if (a.placement.on.value_or("").find("desk") == std::string::npos) {
      EXPECT_EQ(a.placement.on, b.placement.on);
      EXPECT_EQ(a.placement.offset.x, b.placement.offset.x);
    } else {
      ++redrawn;
    }
  }
  EXPECT_GT(redrawn, 0) << "cas_floor's staplers and mugs go on desks with these seeds";
  EXPECT_GE(checked, static_cast<int>(plain->size()) + redrawn);

  spec.placement_check = [](const WorldEntry&, const sim::Pose2&, const sim::ObjectSpec&) {
    return absl::FailedPreconditionError("never");
  };
  spec.max_placement_draws = 3;
  std::vector<SkippedEpisodes> skipped;
  absl::StatusOr<std::vector<TrialSpec>> none = PlanTrials(spec, &skipped);
  ASSERT_TRUE(none.ok()) << none.status();
  EXPECT_TRUE(none->empty());
  ASSERT_EQ(skipped.size(), 3u);  // per target
  EXPECT_EQ(skipped[0].episodes, 8);
  EXPECT_THAT(skipped[0].reason, HasSubstr("none of 3 placements drawn passed the check"));
  EXPECT_THAT(skipped[0].reason, HasSubstr("never"));
  EXPECT_EQ(PlanTrials(spec).status().code(), absl::StatusCode::kNotFound);
  spec.max_placement_draws = 0;
  EXPECT_EQ(PlanTrials(spec).status().code(), absl::StatusCode::kInvalidArgument);
}

// avs-bench's check: a cereal box on the kitchen table of three_rooms (where the
// scenario tests put it) counts; with the kitchen door closed no pose that sees
// it can be reached; and with a detection range below the views' clearance no
// pose sees it.
TEST(BenchExperimentTest, SeeablePlacementCheckWantsAViewTheRobotCanReach) {
  absl::StatusOr<TrialResources> resources = LoadTrialResources("firmware_config/robot.yaml");
  ASSERT_TRUE(resources.ok()) << resources.status();
  const PlacementCheck check = SeeablePlacementCheck(*resources);
  const WorldEntry open{"three_rooms", Load("three_rooms")};
  const sim::Pose2 start{{1.0, 5.0}, 0.0};
  sim::ObjectSpec box;
  box.id = "target";
  box.label = sim::ObjectLabel::kCerealBox;
  box.on = "k_table";
  box.offset = {0.35, 0.0};
  box.yaw_rad = 1.5708;
  EXPECT_TRUE(check(open, start, box).ok()) << check(open, start, box);
  sim::WorldSpec closed_spec = open.world->spec();
  closed_spec.name = "three_rooms_closed";
  for (sim::DoorSpec& d : closed_spec.doors) {
    if (d.id == "d_kitchen") d.open = false;
  }
  absl::StatusOr<sim::World> closed = sim::BuildWorld(closed_spec);
  ASSERT_TRUE(closed.ok()) << closed.status();
  const WorldEntry shut{"three_rooms_closed", std::make_shared<const sim::World>(*std::move(closed))};
  const absl::Status behind = check(shut, start, box);
  EXPECT_EQ(behind.code(), absl::StatusCode::kFailedPrecondition) << behind;
  EXPECT_THAT(std::string(behind.message()), HasSubstr("none reachable from the start"));
  // A detection range shorter than the views' clearance to the table: no pose is near enough.
  TrialResources short_sighted = *resources;
  short_sighted.oracle.camera.max_range_m = 0.45;
  short_sighted.oracle.camera.min_range_m = 0.1;
  const absl::Status unseen = SeeablePlacementCheck(short_sighted)(open, start, box);
  EXPECT_EQ(unseen.code(), absl::StatusCode::kFailedPrecondition) << unseen;
  EXPECT_THAT(std::string(unseen.message()), HasSubstr("lets the camera see"));
}

TEST(BenchExperimentTest, GeneratedWorldOptionsFollowTheRule) {
  GeneratedWorldsOptions o;
  o.count = 20;
  o.seed = 7;
  std::set<int> rooms;
  std::map<sim::worldgen::Layout, std::set<int>> rooms_per_layout;
  for (int i = 0; i < o.count; ++i) {
    const sim::worldgen::WorldGenOptions w = GeneratedWorldOptions(o, i);
    EXPECT_EQ(w.seed, 7u + static_cast<uint64_t>(i));
    EXPECT_EQ(w.layout, o.layouts[static_cast<size_t>(i) % 3]);
    EXPECT_GE(w.rooms, 8);
    EXPECT_LE(w.rooms, 16);
    // floor(frac(i / phi) * 9), computed here in long double.
    const long double frac = std::fmod(i * 0.6180339887498948482L, 1.0L);
    EXPECT_EQ(w.rooms, 8 + static_cast<int>(frac * 9)) << i;
    EXPECT_EQ(w.closed_door_fraction, 0.0);
    EXPECT_TRUE(w.name.empty());
    EXPECT_TRUE(w.mix.kitchens == std::nullopt);
    rooms.insert(w.rooms);
    rooms_per_layout[w.layout].insert(w.rooms);
  }
  EXPECT_EQ(rooms.size(), 9u);  // 20 worlds take every count of 8..16
  for (const auto& [layout, counts] : rooms_per_layout) {
    EXPECT_GE(*counts.rbegin() - *counts.begin(), 5) << "each layout gets small and large floors";
  }
  // One room count, one layout.
  o.min_rooms = o.max_rooms = 5;
  o.layouts = {sim::worldgen::Layout::kLShaped};
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(GeneratedWorldOptions(o, i).rooms, 5);
    EXPECT_EQ(GeneratedWorldOptions(o, i).layout, sim::worldgen::Layout::kLShaped);
  }
}

TEST(BenchExperimentTest, GeneratedWorldsAreReproducibleAndHostEveryTarget) {
  GeneratedWorldsOptions o;
  o.count = 6;
  absl::StatusOr<std::vector<GeneratedWorldEntry>> a = GenerateWorlds(o);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_EQ(a->size(), 6u);
  // World i does not depend on the count.
  o.count = 3;
  absl::StatusOr<std::vector<GeneratedWorldEntry>> b = GenerateWorlds(o);
  ASSERT_TRUE(b.ok());
  std::set<std::string> names;
  for (size_t i = 0; i < a->size(); ++i) {
    const GeneratedWorldEntry& g = (*a)[i];
    if (i < b->size()) {
      EXPECT_EQ(g.yaml, (*b)[i].yaml) << i;
    }
    const sim::worldgen::WorldGenOptions w = GeneratedWorldOptions(o, static_cast<int>(i));
    EXPECT_EQ(g.entry.name, sim::worldgen::DefaultWorldName(w));
    EXPECT_EQ(g.entry.world->name(), g.entry.name);
    EXPECT_EQ(g.entry.source, g.regenerate);
    EXPECT_THAT(g.regenerate, HasSubstr(absl::StrCat("avs-worldgen --seed ", w.seed, " --rooms ", w.rooms)));
    EXPECT_THAT(g.yaml, HasSubstr(g.regenerate));  // the file's header says how to regenerate it
    EXPECT_GE(g.counts.kitchens, 1);
    EXPECT_GE(g.counts.offices, 1);
    EXPECT_TRUE(g.closed_doors.empty());
    EXPECT_TRUE(g.unreachable_rooms.empty());
    // The file is the world: parsing it gives the same geometry.
    absl::StatusOr<sim::World> parsed = sim::ParseWorld(g.yaml, g.entry.name + ".yaml");
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    EXPECT_EQ(parsed->rooms().size(), g.entry.world->rooms().size());
    EXPECT_EQ(parsed->furniture().size(), g.entry.world->furniture().size());
    // ... and the same known-map key: an archive built for the generated world is
    // reused when the world is replayed from its file (known_maps.h).
    EXPECT_EQ(WorldFingerprint(*parsed), WorldFingerprint(*g.entry.world));
    names.insert(g.entry.name);
  }
  EXPECT_EQ(names.size(), a->size());
  // The paper's three targets can be placed in every one (no skips).
  ExperimentSpec spec;
  spec.methods = {Method::kInformed};
  for (const GeneratedWorldEntry& g : *a) spec.worlds.push_back(g.entry);
  spec.targets = {"cereal_box", "stapler", "mug"};
  spec.placements = 3;
  std::vector<SkippedEpisodes> skipped;
  absl::StatusOr<std::vector<TrialSpec>> trials = PlanTrials(spec, &skipped);
  ASSERT_TRUE(trials.ok()) << trials.status();
  EXPECT_TRUE(skipped.empty());
  EXPECT_EQ(trials->size(), 6u * 3u * 3u);
  for (const TrialSpec& t : *trials) {
    const sim::RoomCategory c = RoomOfPlacement(*t.base_world, t.placement);
    if (t.target == "cereal_box") {
      EXPECT_EQ(c, sim::RoomCategory::kKitchen);
    }
  }
}

TEST(BenchExperimentTest, GeneratedWorldsWithClosedDoorsReportWhatIsCutOff) {
  GeneratedWorldsOptions o;
  o.count = 3;
  o.closed_door_fraction = 0.5;
  absl::StatusOr<std::vector<GeneratedWorldEntry>> worlds = GenerateWorlds(o);
  ASSERT_TRUE(worlds.ok()) << worlds.status();
  for (const GeneratedWorldEntry& g : *worlds) {
    EXPECT_FALSE(g.closed_doors.empty());
    EXPECT_THAT(g.regenerate, HasSubstr("--closed-doors 0.5"));
    // Unreachable rooms are exactly those the door graph cuts off.
    const std::vector<bool> reachable = sim::worldgen::RoomsReachableFromStart(*g.entry.world);
    EXPECT_EQ(g.unreachable_rooms.size(),
              static_cast<size_t>(std::count(reachable.begin(), reachable.end(), false)));
  }
}

TEST(BenchExperimentTest, BadGeneratedWorldsOptions) {
  auto message = [](GeneratedWorldsOptions o) { return std::string(GenerateWorlds(o).status().message()); };
  GeneratedWorldsOptions o;
  o.count = kMaxGeneratedWorlds + 1;
  EXPECT_THAT(message(o), HasSubstr("count: must be in [0, 1000]"));
  o = {};
  o.min_rooms = 1;
  EXPECT_THAT(message(o), HasSubstr("rooms: need 2 <= min <= max <= 200, got 1..16"));
  o = {};
  o.min_rooms = 12;
  o.max_rooms = 10;
  EXPECT_THAT(message(o), HasSubstr("got 12..10"));
  o = {};
  o.layouts.clear();
  EXPECT_THAT(message(o), HasSubstr("layouts"));
  o = {};
  o.closed_door_fraction = 1.5;
  EXPECT_THAT(message(o), HasSubstr("closed_door_fraction"));
  o = {};
  o.count = 0;
  absl::StatusOr<std::vector<GeneratedWorldEntry>> none = GenerateWorlds(o);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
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
