// The paper's qualitative runs (§VIII-C, Fig. 11) in three_rooms, on the whole
// stack in-process on simulated time (trial.h: the robot's control loop, laser,
// cameras and the real detector; the server's world model, chain graph, planner
// and executive). Each asserts the decisions the paper describes: which rooms the
// robot searches (where it processed views, by its true position) and how the
// search ends. Simulated time and seeded noise make every run repeatable.
//
// (a) is tests/search_scenario_test.cc with the real processes. (b) and (c) are
// not here: with our default knowledge (p(cereal box | office) = 0.05) and the
// bench's R the robot searches the office it starts in (b), and searches both
// offices before it stops (c), where the paper's robot explored on; the issue
// notes give the transcripts.
//
// Rooms of three_rooms: corridor (x 0-12, y 4-6), office1 (north-west), kitchen
// (south), office2 (east, through the corridor's east end).
#include <cmath>
#include <iostream>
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
    run.result = RunTrial(spec, *resources_, [&](double now_s, const sim::Pose2& X_world_base,
                                                 const avs::v1::SearchEvent& e) {
      const std::string room = room_name(X_world_base);
      note(&run.visited_rooms, room);
      if (e.has_decision()) {
        absl::StrAppend(&run.transcript, absl::StrFormat("%7.1f s [%s] %s\n", now_s, room, e.decision().trigger()));
      } else if (e.has_action()) {
        absl::StrAppend(&run.transcript, absl::StrFormat("%7.1f s [%s] action %s %d %s\n", now_s, room,
                                                         avs::v1::ActionType_Name(e.action().action()),
                                                         e.action().subject_id(),
                                                         avs::v1::CommandOutcome_Name(e.action().outcome())));
        if (e.action().action() == avs::v1::ACTION_TYPE_PROCESS_VIEW &&
            e.action().outcome() == avs::v1::COMMAND_OUTCOME_SUCCEEDED) {
          bool seen = false;
          for (const std::string& r : run.searched_rooms) seen |= r == room;
          if (!seen) run.searched_rooms.push_back(room);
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
