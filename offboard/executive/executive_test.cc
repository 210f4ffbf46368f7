// The executive over a SearchEnvironment the test plays: an open floor (a real
// occupancy grid and costmap, so the drives are planned as on the server), one
// place, one placeholder, and a robot whose every command ends with the
// result the test chooses. What the user of `avsctl search watch` sees of it:
// a robot's reason for stopping a command (CommandResult.message) reaches the
// search's events.
#include "offboard/executive/executive.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "offboard/mapping/costmap.h"
#include "offboard/mapping/occupancy_grid.h"

namespace avs::offboard::executive {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;

class OpenFloor : public SearchEnvironment {
 public:
  // Every FollowPath ends with `drive`, every ProcessView with `view`.
  OpenFloor(avs::v1::CommandResult drive, avs::v1::CommandResult view) : drive_(drive), view_(view) {
    mapping::OccupancyGrid grid = *mapping::OccupancyGrid::Create(mapping::GridOptions{});
    for (double x = -3; x <= 6; x += grid.resolution_m()) {
      for (double y = -3; y <= 3; y += grid.resolution_m()) {
        EXPECT_TRUE(grid.SetProbability(grid.CellAt({x, y}), 0.1).ok());
      }
    }
    costmap_ = std::make_shared<const mapping::Costmap>(*mapping::Costmap::Build(grid, mapping::CostmapOptions{}));
    auto* place = map_.add_places();
    place->set_id(1);
    place->set_room_id(1);
    auto* h = map_.add_placeholders();
    h->set_id(5);
    h->set_place_id(1);
    h->mutable_pose()->set_x(2.5);
  }

  absl::StatusOr<WorldSnapshot> Snapshot(bool with_costmap) override {
    WorldSnapshot s;
    s.place_map = map_;
    s.robot_x_m = robot_x_;
    s.robot_y_m = robot_y_;
    if (with_costmap) s.costmap = costmap_;
    return s;
  }
  absl::StatusOr<RoomGeometry> RoomGeometryOf(int64_t) override { return absl::NotFoundError("no rooms here"); }
  absl::StatusOr<uint64_t> Send(avs::v1::Command command) override {
    if (command.has_stop()) return ++next_id_;
    avs::v1::CommandResult r = command.has_process_view() ? view_ : drive_;
    if (command.has_follow_path() && r.outcome() == avs::v1::COMMAND_OUTCOME_SUCCEEDED) {  // the robot got there
      const auto& goal = command.follow_path().waypoints(command.follow_path().waypoints_size() - 1);
      robot_x_ = goal.x();
      robot_y_ = goal.y();
    }
    r.set_command_id(++next_id_);
    results_.push_back(r);
    return next_id_;
  }
  absl::StatusOr<avs::v1::CommandResult> WaitResult(uint64_t command_id, double) override {
    now_s_ += 1.0;
    for (const auto& r : results_) {
      if (r.command_id() == command_id) return r;
    }
    return absl::NotFoundError("no such command");
  }
  double NowS() override { return now_s_; }
  void Sleep(double seconds) override { now_s_ += seconds; }
  void Emit(avs::v1::SearchEvent event) override { events_.push_back(std::move(event)); }
  void ReportSearchedFraction(int64_t, const std::string&, double) override {}
  bool Ended() override { return false; }

  // The decisions' triggers (notes included), in order.
  std::vector<std::string> Notes() const {
    std::vector<std::string> out;
    for (const auto& e : events_) {
      if (e.has_decision()) out.push_back(e.decision().trigger());
    }
    return out;
  }
  int Actions(avs::v1::ActionType type, avs::v1::CommandOutcome outcome) const {
    return static_cast<int>(std::count_if(events_.begin(), events_.end(), [&](const avs::v1::SearchEvent& e) {
      return e.has_action() && e.action().action() == type && e.action().outcome() == outcome;
    }));
  }

 private:
  const avs::v1::CommandResult drive_, view_;
  std::shared_ptr<const mapping::Costmap> costmap_;
  avs::v1::PlaceMap map_;
  std::vector<avs::v1::CommandResult> results_;
  std::vector<avs::v1::SearchEvent> events_;
  uint64_t next_id_ = 0;
  double now_s_ = 0;
  double robot_x_ = 0, robot_y_ = 0;  // map frame
};

avs::v1::CommandResult Result(avs::v1::CommandOutcome outcome, const std::string& message) {
  avs::v1::CommandResult r;
  r.set_outcome(outcome);
  r.set_message(message);
  return r;
}

SearchOutcome RunFrontier(OpenFloor* env) {
  avs::v1::Search search;
  search.set_method(avs::v1::SEARCH_METHOD_FRONTIER);
  search.set_target_label("cereal_box");
  SearchExecutive executive(search, knowledge::Knowledge{}, env);
  return executive.Run();
}

TEST(ExecutiveTest, TheRobotsReasonForASafetyStopReachesTheSearchEvents) {
  const std::string drive_reason = "laser stale: last scan 0.62 s ago (limit 0.5 s)";
  const std::string view_reason = "link lost: server silent 2.01 s wall (abort after 2.0 s)";
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_ABORTED_SAFETY, drive_reason),
                Result(avs::v1::COMMAND_OUTCOME_ABORTED_SAFETY, view_reason));
  const SearchOutcome outcome = RunFrontier(&env);
  EXPECT_EQ(outcome.state, avs::v1::SEARCH_STATE_EXHAUSTED) << outcome.reason;
  // The drive to the placeholder: its action event says ABORTED_SAFETY, a note says why.
  ASSERT_EQ(env.Actions(avs::v1::ACTION_TYPE_MOVE, avs::v1::COMMAND_OUTCOME_ABORTED_SAFETY), 1);
  const std::vector<std::string> notes = env.Notes();
  EXPECT_THAT(notes, Contains(HasSubstr("ended COMMAND_OUTCOME_ABORTED_SAFETY: " + drive_reason)));
  // Views (the frontier method looks around at four headings, before and after the drive):
  // one note each with the robot's reason, as a failed view has (not a second, drive-style one).
  const int views = env.Actions(avs::v1::ACTION_TYPE_PROCESS_VIEW, avs::v1::COMMAND_OUTCOME_ABORTED_SAFETY);
  EXPECT_EQ(views, 8);
  EXPECT_EQ(std::count_if(notes.begin(), notes.end(),
                          [&](const std::string& n) { return n.find(view_reason) != std::string::npos; }),
            views);
}

TEST(ExecutiveTest, NoNoteForADriveThatEndedWell) {
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  (void)RunFrontier(&env);
  EXPECT_GE(env.Actions(avs::v1::ACTION_TYPE_MOVE, avs::v1::COMMAND_OUTCOME_SUCCEEDED), 1);
  for (const std::string& note : env.Notes()) {
    EXPECT_THAT(note, ::testing::Not(HasSubstr("FollowPath command"))) << note;
  }
}

}  // namespace
}  // namespace avs::offboard::executive
