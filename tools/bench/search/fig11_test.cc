// The paper's qualitative runs (§VIII-C, Fig. 11) in three_rooms, on the whole
// stack in-process on simulated time (trial.h: the robot's control loop, laser,
// cameras and the real detector; the server's world model, chain graph, planner
// and executive). Each asserts the decisions the paper describes: which rooms the
// robot searches (where it processed views, by its true position) and how the
// search ends. Simulated time and seeded noise make every run repeatable.
//
// (a) is tests/search_scenario_test.cc with the real processes. (b) holds since the
// chain graph values what lies beyond a placeholder with the rooms a corridor opens
// onto (§VI-C footnote 3; Knowledge::further_rooms) and the planner takes p(a kitchen
// behind the door) as the chain graph gives it (offboard/planner/object_search_domain.h):
// exploring on towards a kitchen off the corridor is worth more than searching the
// office. (c) holds in part: the
// robot explores office2, passes the closed kitchen and explores office1 without
// searching an office while a placeholder is left, and ends EXHAUSTED; but unlike the
// paper's robot it then searches both offices, because with nothing left to explore
// p(cereal box | office) 0.05 × p(search) 0.8 × R 20000 s = 800 s of expected value
// exceeds the 160-320 s a search costs — a matter of the knowledge and R, not of
// placeholders.
//
// Rooms of three_rooms: corridor (x 0-12, y 4-6), office1 (north-west), kitchen
// (south), office2 (east, through the corridor's east end).
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "gtest/gtest.h"
#include "tools/bench/search/trial.h"
#include "tools/sim/world/world_file.h"

namespace avs::bench {
namespace {

struct SearchRun {
  TrialResult result;
  std::vector<std::string> searched_rooms;  // true rooms of the views processed, in order of first view
  std::vector<std::string> visited_rooms;   // true rooms the robot was in at any event, in order
  std::map<std::string, double> first_visit_s, first_search_s;  // by true room, simulated seconds
  // Per room of the robot's own map it ran SEARCHOBJECT in: the true rooms of the views that
  // search processed. The place map may join two true rooms when it misses the door between
  // them; a search of that map room then processes views in both.
  std::map<int64_t, std::set<std::string>> views_by_map_room;
  std::string transcript;                   // decisions and actions, for failure messages
};

class Fig11Test : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<TrialResources> res = LoadTrialResources("firmware_config/robot.yaml");
    ASSERT_TRUE(res.ok()) << res.status();
    resources_ = new TrialResources(*std::move(res));
  }
  static void TearDownTestSuite() {
    delete resources_;
    resources_ = nullptr;
  }

  static sim::World ThreeRooms() {
    absl::StatusOr<sim::World> world = sim::LoadWorld("tools/sim/worlds/three_rooms.yaml");
    EXPECT_TRUE(world.ok()) << world.status();
    return *std::move(world);
  }

  static SearchRun Search(sim::World world, const std::string& target, const std::string& on, sim::Pose2 start,
                          double time_limit_s, sim::Vec2 offset = {0, 0}) {
    TrialSpec spec;
    spec.method = Method::kInformed;
    spec.world = "three_rooms";
    auto shared = std::make_shared<const sim::World>(std::move(world));
    spec.base_world = shared;
    spec.target = target;
    spec.start = start;
    spec.placement.id = "target";
    spec.placement.label = *sim::ParseObjectLabel(target);
    spec.placement.on = on;
    spec.placement.offset = offset;
    spec.seed = 11;
    spec.time_limit_s = time_limit_s;
    SearchRun run;
    auto room_name = [&](const sim::Pose2& X) {
      const int room = shared->RoomAt(X.p);
      return room < 0 ? std::string("outside") : shared->rooms()[static_cast<size_t>(room)].id;
    };
    auto note = [](std::vector<std::string>* rooms, const std::string& room) {
      if (rooms->empty() || rooms->back() != room) rooms->push_back(room);
    };
    int64_t searching = -1;  // the map room of the SEARCHOBJECT running (-1: a view outside one)
    run.result = RunTrial(spec, *resources_, [&](double now_s, const sim::Pose2& X_world_base,
                                                 const avs::v1::SearchEvent& e) {
      const std::string room = room_name(X_world_base);
      note(&run.visited_rooms, room);
      run.first_visit_s.try_emplace(room, now_s);
      if (e.has_decision()) {
        const avs::v1::Plan& plan = e.decision().plan();
        std::vector<std::string> steps;
        for (const avs::v1::PlanStep& step : plan.steps()) steps.push_back(step.text());
        absl::StrAppend(&run.transcript,
                        absl::StrFormat("%7.1f s [%s] %s -> p=%.3f objective %.0f s: %s\n", now_s, room,
                                        e.decision().trigger(), plan.success_probability(), plan.objective_s(),
                                        absl::StrJoin(steps, "; ")));
      } else if (e.has_action()) {
        absl::StrAppend(&run.transcript, absl::StrFormat("%7.1f s [%s] (%.2f, %.2f, %.2f) action %s %d %s\n", now_s,
                                                         room, X_world_base.p.x, X_world_base.p.y,
                                                         X_world_base.yaw_rad,
                                                         avs::v1::ActionType_Name(e.action().action()),
                                                         e.action().subject_id(),
                                                         avs::v1::CommandOutcome_Name(e.action().outcome())));
        if (e.action().action() == avs::v1::ACTION_TYPE_SEARCH_OBJECT) {
          searching = static_cast<int64_t>(e.action().subject_id());
        }
        if (e.action().action() == avs::v1::ACTION_TYPE_PROCESS_VIEW &&
            e.action().outcome() == avs::v1::COMMAND_OUTCOME_SUCCEEDED) {
          run.views_by_map_room[searching].insert(room);
          if (run.first_search_s.try_emplace(room, now_s).second) run.searched_rooms.push_back(room);
        }
      }
    });
    std::cout << absl::StrFormat("%s: %s in %.0f s, %.1f m, %d views; searched [%s]; visited [%s]\n",
                                 ::testing::UnitTest::GetInstance()->current_test_info()->name(), run.result.outcome,
                                 run.result.time_s, run.result.trajectory_m, run.result.views,
                                 absl::StrJoin(run.searched_rooms, ", "), absl::StrJoin(run.visited_rooms, ", "));
    return run;
  }

  static TrialResources* resources_;
};

TrialResources* Fig11Test::resources_ = nullptr;

bool Contains(const std::vector<std::string>& rooms, const std::string& room) {
  for (const std::string& r : rooms) {
    if (r == room) return true;
  }
  return false;
}

// Fig. 11 (b): from office2 for a cereal box in the kitchen. Once office2 looks like an
// office the robot does not search it: p(cereal box | office) is small, and the corridor
// its door opens onto is likely to lead to a kitchen (§VI-C footnote 3: a corridor opens onto
// many rooms; the planner takes p(a kitchen behind the door) as the chain graph gives it,
// offboard/planner/object_search_domain.h). It explores out into the corridor, finds the
// kitchen and the box there: it processes no view in office2, its first view is in the
// kitchen, and every room of its map it searches is one it came upon as the kitchen. (Coming
// from the east, the place map may miss the kitchen door and keep the kitchen and the
// corridor one room until it sees the door later; a search of that room has views in the
// corridor too, so the true rooms of the views are not all "kitchen" — but no room is
// searched that holds no kitchen view.)
TEST_F(Fig11Test, B_FromOffice2ForTheCerealBoxItLeavesTheOfficeUnsearchedAndFindsTheKitchen) {
  const SearchRun run =
      Search(ThreeRooms(), "cereal_box", "k_counter", sim::Pose2{{14.0, 5.0}, M_PI}, 1800, {0.55, 0.0});
  ASSERT_EQ(run.result.outcome, "FOUND") << run.result.reason << "\n" << run.transcript;
  EXPECT_TRUE(run.result.correct) << run.transcript;
  EXPECT_FALSE(Contains(run.searched_rooms, "office2")) << run.transcript;
  ASSERT_FALSE(run.searched_rooms.empty()) << run.transcript;
  EXPECT_EQ(run.searched_rooms.front(), "kitchen") << run.transcript;
  for (const auto& [map_room, true_rooms] : run.views_by_map_room) {
    EXPECT_TRUE(true_rooms.contains("kitchen")) << "map room " << map_room << "\n" << run.transcript;
  }
  ASSERT_FALSE(run.visited_rooms.empty());
  EXPECT_EQ(run.visited_rooms.front(), "office2");
}

// Fig. 11 (c): the kitchen door is closed and the cereal box is behind it. From the
// corridor between the kitchen and office2 (the paper's robot finds office2 first, then
// passes the kitchen) the robot explores office2, then office1, and searches neither while
// there is still a placeholder to explore; it never enters the kitchen and ends EXHAUSTED.
// The paper's robot stops there; ours then searches the two offices (see the file comment:
// 0.05 × 0.8 × R outweighs a search's cost once nothing else is left), so that part of the
// paper's run is not asserted.
TEST_F(Fig11Test, C_WithTheKitchenClosedItExploresBothOfficesBeforeSearchingAnyAndEndsExhausted) {
  sim::World world = ThreeRooms();
  ASSERT_TRUE(world.SetDoorOpen("d_kitchen", false).ok());
  const SearchRun run =
      Search(std::move(world), "cereal_box", "k_counter", sim::Pose2{{10.0, 5.0}, 0.0}, 1800, {0.55, 0.0});
  ASSERT_EQ(run.result.outcome, "EXHAUSTED") << run.result.reason << "\n" << run.transcript;
  EXPECT_FALSE(Contains(run.visited_rooms, "kitchen"));
  ASSERT_TRUE(run.first_visit_s.contains("office2")) << run.transcript;
  ASSERT_TRUE(run.first_visit_s.contains("office1")) << run.transcript;
  EXPECT_LT(run.first_visit_s.at("office2"), run.first_visit_s.at("office1")) << run.transcript;
  // No view processed anywhere before the robot had been in both offices.
  for (const auto& [room, first_s] : run.first_search_s) {
    EXPECT_GT(first_s, run.first_visit_s.at("office1")) << room << "\n" << run.transcript;
  }
}

// Fig. 11 (d): from office1 for a stapler in office2. The robot searches the office it
// is in first, does not find it, passes the kitchen without searching it, and finds the
// stapler in office2.
TEST_F(Fig11Test, D_FromOffice1ForAStaplerInOffice2ItSearchesOffice1FirstAndSkipsTheKitchen) {
  const SearchRun run = Search(ThreeRooms(), "stapler", "o2_desk_b", sim::Pose2{{2.5, 8.0}, -M_PI / 2}, 1800);
  ASSERT_EQ(run.result.outcome, "FOUND") << run.result.reason << "\n" << run.transcript;
  EXPECT_TRUE(run.result.correct);
  ASSERT_FALSE(run.searched_rooms.empty());
  EXPECT_EQ(run.searched_rooms.front(), "office1") << run.transcript;
  EXPECT_FALSE(Contains(run.searched_rooms, "kitchen")) << run.transcript;
  EXPECT_EQ(run.searched_rooms.back(), "office2") << run.transcript;
}

// Fig. 11 (e): from the kitchen for a cereal box in it. The current room is promising:
// the robot calculates views here first and finds the box without leaving.
TEST_F(Fig11Test, E_FromTheKitchenForTheCerealBoxItSearchesTheKitchenFirst) {
  // On the counter between the sink and the coffee machine.
  const SearchRun run =
      Search(ThreeRooms(), "cereal_box", "k_counter", sim::Pose2{{7.8, 1.5}, M_PI}, 1800, {0.55, 0.0});
  ASSERT_EQ(run.result.outcome, "FOUND") << run.result.reason << "\n" << run.transcript;
  EXPECT_TRUE(run.result.correct);
  EXPECT_EQ(run.searched_rooms, std::vector<std::string>{"kitchen"}) << run.transcript;
  EXPECT_EQ(run.visited_rooms, std::vector<std::string>{"kitchen"}) << run.transcript;
}

// Fig. 11 (f): the corridor towards office2 is blocked (its door closed); from the
// corridor for a stapler in office1 the robot finds office1 and the stapler there, and
// does not search the kitchen. (The paper's robot was first driven to the kitchen by
// joystick; here the map starts unknown.)
TEST_F(Fig11Test, F_WithOffice2ClosedTheStaplerIsFoundInOffice1) {
  sim::World world = ThreeRooms();
  ASSERT_TRUE(world.SetDoorOpen("d_office2", false).ok());
  const SearchRun run = Search(std::move(world), "stapler", "o1_desk", sim::Pose2{{6.0, 5.0}, M_PI}, 1800);
  ASSERT_EQ(run.result.outcome, "FOUND") << run.result.reason << "\n" << run.transcript;
  EXPECT_TRUE(run.result.correct);
  EXPECT_FALSE(Contains(run.searched_rooms, "kitchen")) << run.transcript;
  EXPECT_FALSE(Contains(run.visited_rooms, "office2"));
  ASSERT_FALSE(run.searched_rooms.empty());
  EXPECT_EQ(run.searched_rooms.back(), "office1") << run.transcript;
}

}  // namespace
}  // namespace avs::bench
