// The executive over a SearchEnvironment the test plays: an open floor (a real
// occupancy grid and costmap, so the drives are planned as on the server), one
// place, one placeholder, and a robot whose every command ends with the
// result the test chooses (optionally a kitchen with a counter mapped in 3-D, for the
// informed search's views). What the user of `avsctl search watch` sees of it:
// a robot's reason for stopping a command (CommandResult.message) reaches the
// search's events; what the robot is sent: planned paths it can follow, views driven to
// first, and a blocked view tried once more and then left out.
#include "offboard/executive/executive.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <set>
#include <utility>
#include <vector>

#include "octomap/OcTree.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/mapping/costmap.h"
#include "offboard/mapping/occupancy_grid.h"
#include "offboard/views/view_geometry.h"

namespace avs::offboard::executive {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;

avs::v1::CommandResult Result(avs::v1::CommandOutcome outcome, const std::string& message);

class OpenFloor : public SearchEnvironment {
 public:
  // Every FollowPath ends with `drive`, every ProcessView with `view`.
  // With `counter`, the laser has seen the furniture of MakeAKitchenWithACounter().
  OpenFloor(avs::v1::CommandResult drive, avs::v1::CommandResult view, bool counter = false)
      : drive_(drive), view_(view) {
    mapping::OccupancyGrid grid = *mapping::OccupancyGrid::Create(mapping::GridOptions{});
    for (double x = -3; x <= 6; x += grid.resolution_m()) {
      for (double y = -3; y <= 3; y += grid.resolution_m()) {
        const bool occupied = counter && DistanceToCounter(x, y, x, y) == 0.0;
        EXPECT_TRUE(grid.SetProbability(grid.CellAt({x, y}), occupied ? 0.95 : 0.1).ok());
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
    *s.map_to_odom.mutable_pose() = map_to_odom_;
    if (with_costmap) s.costmap = costmap_;
    return s;
  }
  // The furniture's footprints (map frame): a long counter [1.0, 1.4] x [-2.0, 2.0] across
  // the room between the robot (at the origin) and a table [3.3, 3.7] x [-0.5, 0.5] beyond
  // it, more than the camera's 2 m from anywhere on the robot's side; and the distance from the
  // segment (x0, y0)-(x1, y1) to the nearer of the two (0 if it meets one).
  static double DistanceToCounter(double x0, double y0, double x1, double y1) {
    const auto to_box = [](double x, double y, double bx0, double by0, double bx1, double by1) {
      return std::hypot(std::max({bx0 - x, 0.0, x - bx1}), std::max({by0 - y, 0.0, y - by1}));
    };
    double best = 1e9;
    for (int i = 0; i <= 200; ++i) {
      const double t = i / 200.0, x = x0 + t * (x1 - x0), y = y0 + t * (y1 - y0);
      best = std::min({best, to_box(x, y, 1.0, -2.0, 1.4, 2.0), to_box(x, y, 3.3, -0.5, 3.7, 0.5)});
    }
    return best;
  }
  // Room 1 (place 1's) of `category` with p = 1, as the chain graph may believe it.
  void MakeRoom1(const std::string& category) {
    auto* room = map_.add_rooms();
    room->set_id(1);
    auto* c = room->add_category();
    c->set_category(category);
    c->set_probability(1.0);
  }
  // Room 1 becomes a kitchen (the chain graph's belief, p = 1) with that furniture, 0.9 m
  // high, mapped in 3-D with free space around and above it; no placeholder is worth
  // exploring.
  // With `unmapped_corner`, the depth camera has not seen the room's corner
  // [-2.5, -1.0] x [-2.5, -1.0] yet (its cells stay unknown; the laser mapped it free).
  void MakeAKitchenWithACounter(bool unmapped_corner = false) {
    MakeRoom1("kitchen");
    map_.mutable_placeholders(0)->set_new_room_probability(0.0);
    auto tree = std::make_shared<octomap::OcTree>(0.1);
    for (double x = -2.45; x < 5.5; x += 0.1) {
      for (double y = -2.45; y < 2.5; y += 0.1) {
        if (unmapped_corner && x < -1.0 && y < -1.0) continue;
        for (double z = 0.05; z < 2.0; z += 0.1) {
          const bool counter = DistanceToCounter(x, y, x, y) == 0.0 && z < 0.9;
          tree->updateNode(octomap::point3d(x, y, z), counter);
        }
      }
    }
    geometry_.tree = tree;
    geometry_.bounds = views::RectangleBounds(-2.5, -2.5, 5.5, 2.5, -0.1, 2.6);
  }
  // Room 1 becomes a corridor (p = 1) and placeholder 5 (at (2.5, 0), off place 1) a door
  // likely to lead to a kitchen among other rooms (p(r_h) 0.9; kitchen 0.5, office 0.6).
  void MakeACorridorWithADoor() {
    MakeRoom1("corridor");
    avs::v1::Placeholder* h = map_.mutable_placeholders(0);
    h->set_new_room_probability(0.9);
    for (const auto& [category, p] : {std::pair{"kitchen", 0.5}, std::pair{"office", 0.6}}) {
      auto* e = h->add_new_room_category();
      e->set_category(category);
      e->set_probability(p);
    }
  }
  avs::v1::PlaceMap* place_map() { return &map_; }
  // The n-th ProcessView command sent (from 0) ends with `detections`; the others see nothing.
  void ViewSees(int n, std::vector<avs::v1::Detection> detections) { view_detections_[n] = std::move(detections); }
  // The n-th ProcessView command ends TIMED_OUT (the robot did not get to the view).
  void ViewTimesOut(int n) { view_timeouts_.insert(n); }
  // Once n ProcessView commands were sent, room 1's 3-D map also holds a side table
  // [-2.0, -1.5] x [-2.0, -1.5], 0.7 m high, on the robot's side of the counter: the robot
  // mapped more of the room while it took its views. (After MakeAKitchenWithACounter.)
  void SideTableAfterViews(int n) {
    grow_after_views_ = n;
    auto grown = std::make_shared<octomap::OcTree>(*geometry_.tree);
    for (double x = -1.95; x < -1.5; x += 0.1) {
      for (double y = -1.95; y < -1.5; y += 0.1) {
        for (double z = 0.05; z < 0.7; z += 0.1) {
          for (int hit = 0; hit < 3; ++hit) grown->updateNode(octomap::point3d(x, y, z), true);
        }
      }
    }
    grown_ = std::move(grown);
  }
  // Once the n-th ProcessView command is sent, the world model's map→odom correction is
  // (x, y, yaw): odometry drifted while the robot took that view.
  void CorrectionAfterView(int n, double x, double y, double yaw) {
    correction_view_ = n;
    correction_.set_x(x);
    correction_.set_y(y);
    correction_.set_yaw(yaw);
  }
  // Each FollowPath takes `polls` waits before its result, so the executive polls the world
  // in between; at the k-th such wait of the search (from 0) `on_poll(k, map)` may change the
  // place map.
  void DrivesTake(int polls, std::function<void(int, avs::v1::PlaceMap*)> on_poll) {
    polls_per_drive_ = polls;
    on_poll_ = std::move(on_poll);
  }
  absl::StatusOr<RoomGeometry> RoomGeometryOf(int64_t room) override {
    if (room != 1 || geometry_.tree == nullptr) return absl::NotFoundError("no rooms here");
    if (grown_ != nullptr && views_sent_ >= grow_after_views_) return RoomGeometry{grown_, geometry_.bounds};
    return geometry_;
  }
  absl::StatusOr<uint64_t> Send(avs::v1::Command command) override {
    commands_.push_back(command);  // command ids are 1, 2, ... in the order sent
    if (command.has_stop()) return ++next_id_;
    if (command.has_process_view()) {
      const auto& pose = command.process_view().pose();
      view_commands_[command.process_view().view_id()].push_back({robot_x_, robot_y_, pose.x(), pose.y()});
    }
    avs::v1::CommandResult r = command.has_process_view() ? view_ : drive_;
    if (command.has_process_view()) {
      if (views_sent_ == correction_view_) map_to_odom_ = correction_;
      if (view_timeouts_.count(views_sent_) > 0) r = Result(avs::v1::COMMAND_OUTCOME_TIMED_OUT, "took too long");
      auto seen = view_detections_.find(views_sent_++);
      if (seen != view_detections_.end()) {
        for (const avs::v1::Detection& d : seen->second) *r.add_detections() = d;
      }
    }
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
    const bool drive = commands_.size() >= command_id && commands_[command_id - 1].has_follow_path();
    if (drive && waits_[command_id] < polls_per_drive_) {
      ++waits_[command_id];
      if (on_poll_) on_poll_(polls_++, &map_);
      return absl::DeadlineExceededError("still driving");
    }
    for (const auto& r : results_) {
      if (r.command_id() == command_id) return r;
    }
    return absl::NotFoundError("no such command");
  }
  double NowS() override { return now_s_; }
  void Sleep(double seconds) override { now_s_ += seconds; }
  void Emit(avs::v1::SearchEvent event) override { events_.push_back(std::move(event)); }
  void ReportSearchedFraction(int64_t, const std::string&, double beta) override { betas_.push_back(beta); }
  void ReportDeadEnd(int64_t placeholder_id) override { dead_ends_.push_back(placeholder_id); }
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
  // Every command sent (stops too), in order: command id i is commands()[i - 1].
  const std::vector<avs::v1::Command>& commands() const { return commands_; }
  // The searched fractions β reported, in order.
  const std::vector<double>& betas() const { return betas_; }
  // The placeholders reported as dead ends, in order.
  const std::vector<int64_t>& dead_ends() const { return dead_ends_; }
  // Per view id, each ProcessView command sent for it as the straight drive it asks of the
  // robot: from where the robot stood to the view's position.
  struct ViewDrive {
    double from_x, from_y, to_x, to_y;
    double length() const { return std::hypot(to_x - from_x, to_y - from_y); }
  };
  const std::map<uint64_t, std::vector<ViewDrive>>& view_commands() const { return view_commands_; }

 private:
  const avs::v1::CommandResult drive_, view_;
  RoomGeometry geometry_;
  std::vector<avs::v1::Command> commands_;
  std::map<uint64_t, std::vector<ViewDrive>> view_commands_;
  std::map<int, std::vector<avs::v1::Detection>> view_detections_;
  std::set<int> view_timeouts_;
  int grow_after_views_ = -1;
  std::shared_ptr<const octomap::OcTree> grown_;
  int views_sent_ = 0;
  int correction_view_ = -1;
  avs::v1::Pose2D correction_, map_to_odom_;
  int polls_per_drive_ = 0, polls_ = 0;
  std::function<void(int, avs::v1::PlaceMap*)> on_poll_;
  std::map<uint64_t, int> waits_;  // per command id
  std::shared_ptr<const mapping::Costmap> costmap_;
  avs::v1::PlaceMap map_;
  std::vector<avs::v1::CommandResult> results_;
  std::vector<avs::v1::SearchEvent> events_;
  std::vector<int64_t> dead_ends_;
  std::vector<double> betas_;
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

SearchOutcome RunInformed(OpenFloor* env, const ExecutiveOptions& options = {}) {
  avs::v1::Search search;
  search.set_method(avs::v1::SEARCH_METHOD_INFORMED);
  search.set_target_label("cereal_box");
  absl::StatusOr<knowledge::Knowledge> k = knowledge::LoadKnowledge();
  EXPECT_TRUE(k.ok()) << k.status();
  SearchExecutive executive(search, *std::move(k), env, options);
  return executive.Run();
}

TEST(ExecutiveTest, ABlockedViewIsTriedOnceMoreFromOpenSpaceAndThenLeftOut) {
  // Every view command ends BLOCKED (the robot's obstacle avoidance holds it at the view); the
  // drives there succeed. Each view: a planned drive there, the view command, BLOCKED; into
  // open space; the drive and the view command once more, BLOCKED; then the room search goes
  // on without that view — never the same blocked view again and again.
  const std::string blocked = "blocked 15.01 s (limit 15.0 s): laser return 0.34 m from the robot's centre";
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_BLOCKED, blocked),
                /*counter=*/true);
  env.MakeAKitchenWithACounter();
  const ExecutiveOptions options;
  const SearchOutcome outcome = RunInformed(&env, options);
  EXPECT_EQ(outcome.state, avs::v1::SEARCH_STATE_EXHAUSTED) << outcome.reason;
  const std::vector<std::string> notes = env.Notes();
  ASSERT_GE(env.view_commands().size(), 2u) << "the search did not move on from the first blocked view";
  int driven_first = 0;
  for (const auto& [view, drives] : env.view_commands()) {
    EXPECT_EQ(drives.size(), 2u) << "view " << view;
    for (const OpenFloor::ViewDrive& d : drives) {
      // The robot's straight view drive never runs past the counter closer than its obstacle
      // avoidance allows (0.25 + 0.1 m); where it would, the executive drove it there first.
      EXPECT_GE(OpenFloor::DistanceToCounter(d.from_x, d.from_y, d.to_x, d.to_y), 0.35)
          << "view " << view << " from (" << d.from_x << ", " << d.from_y << ")";
      driven_first += d.length() <= options.view_goal_tolerance_m + 1e-9;
    }
  }
  EXPECT_GT(driven_first, 0) << "no view lay across the counter: the test does not test the planned drive";
  EXPECT_EQ(std::count_if(notes.begin(), notes.end(),
                          [](const std::string& n) { return n.find("the room search goes on without it") != std::string::npos; }),
            static_cast<long>(env.view_commands().size()));
  EXPECT_THAT(notes, Contains(HasSubstr("blocked: moving into open space")));
  EXPECT_THAT(notes, Contains(HasSubstr("COMMAND_OUTCOME_BLOCKED (" + blocked)));
  // A view not processed is no evidence: the room counts as unsearched (β stays 0), so the
  // search ends because every view left the session, not because the room was searched.
  EXPECT_THAT(notes, Contains(HasSubstr("searched without the cereal_box")));
  EXPECT_THAT(notes, Contains(HasSubstr("(β=0.00)")));
}

TEST(ExecutiveTest, DrivesFollowThePlannedPathSampledAlongItsLegs) {
  // Pure pursuit aims a lookahead ahead: given corners only it cuts them. Every FollowPath
  // the executive plans has its waypoints at most path_waypoint_spacing_m apart.
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""),
                /*counter=*/true);
  env.MakeAKitchenWithACounter();
  const ExecutiveOptions options;
  (void)RunInformed(&env, options);
  int long_drives = 0;
  for (const avs::v1::Command& c : env.commands()) {
    if (!c.has_follow_path() || c.follow_path().waypoints_size() < 2) continue;
    const auto& w = c.follow_path().waypoints();
    double length = 0.0;
    for (int i = 1; i < w.size(); ++i) {
      const double step = std::hypot(w[i].x() - w[i - 1].x(), w[i].y() - w[i - 1].y());
      EXPECT_LE(step, options.path_waypoint_spacing_m + 1e-9);
      length += step;
    }
    EXPECT_LE(w.size(), options.max_path_waypoints);
    long_drives += length > 0.5;
  }
  EXPECT_GT(long_drives, 0) << "no drive to a view was planned";
}

// The first FollowPath the executive sent.
const avs::v1::FollowPath* FirstDrive(const OpenFloor& env) {
  for (const avs::v1::Command& c : env.commands()) {
    if (c.has_follow_path()) return &c.follow_path();
  }
  return nullptr;
}

TEST(ExecutiveTest, AnExploreWhosePlaceholderClosesOnTheWayDrivesOnIntoWhatLayBehindIt) {
  // On the way to placeholder 5 the laser sees past it and the frontier closes (no placeholder
  // left there). The robot has not been in that space yet — the place map makes rooms of the
  // places the robot stands at — so the drive goes on instead of being replanned away.
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  env.MakeACorridorWithADoor();
  env.DrivesTake(3, [](int k, avs::v1::PlaceMap* map) {
    if (k == 0) map->clear_placeholders();
  });
  (void)RunInformed(&env);
  const avs::v1::FollowPath* first = FirstDrive(env);
  ASSERT_NE(first, nullptr);
  EXPECT_NEAR(first->waypoints(first->waypoints_size() - 1).x(), 2.5, 0.05);
  EXPECT_EQ(env.Actions(avs::v1::ACTION_TYPE_MOVE, avs::v1::COMMAND_OUTCOME_PREEMPTED), 0);
  EXPECT_GT(env.Actions(avs::v1::ACTION_TYPE_MOVE, avs::v1::COMMAND_OUTCOME_SUCCEEDED), 0);
  EXPECT_THAT(env.Notes(), Contains(HasSubstr("placeholder 5 closed as the robot came: driving on")));
}

TEST(ExecutiveTest, AnExploreWhosePlaceholderMovesOnIsReplanned) {
  // The same frontier, a little further on under a new id: not closed, the planner decides.
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  env.MakeACorridorWithADoor();
  env.DrivesTake(3, [](int k, avs::v1::PlaceMap* map) {
    if (k != 0) return;
    avs::v1::Placeholder* h = map->mutable_placeholders(0);
    h->set_id(6);
    h->mutable_pose()->set_x(3.0);
  });
  (void)RunInformed(&env);
  EXPECT_GE(env.Actions(avs::v1::ACTION_TYPE_MOVE, avs::v1::COMMAND_OUTCOME_PREEMPTED), 1);
  for (const std::string& note : env.Notes()) EXPECT_THAT(note, ::testing::Not(HasSubstr("closed as the robot came")));
}

TEST(ExecutiveTest, AMoveToThePlaceAnExploreStartsFromIsOneDriveWithIt) {
  // Placeholder 5 hangs off place 2 (3 m east); the plan is MOVE place 1 -> place 2, EXPLORE
  // placeholder 5. The executive drives straight to the placeholder.
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  env.MakeACorridorWithADoor();
  avs::v1::PlaceMap* map = env.place_map();
  auto* place = map->add_places();
  place->set_id(2);
  place->set_room_id(1);
  place->mutable_pose()->set_x(3.0);
  map->mutable_rooms(0)->add_place_ids(1);
  map->mutable_rooms(0)->add_place_ids(2);
  auto* path = map->add_paths();
  path->set_from_place_id(1);
  path->set_to_place_id(2);
  path->set_length_m(3.0);
  avs::v1::Placeholder* h = map->mutable_placeholders(0);
  h->set_place_id(2);
  h->mutable_pose()->set_x(4.0);
  h->mutable_pose()->set_y(1.0);
  (void)RunInformed(&env);
  const std::vector<std::string> notes = env.Notes();
  ASSERT_FALSE(notes.empty());
  ASSERT_THAT(notes.front(), HasSubstr("MOVE place 1 -> place 2")) << "not the plan this test is about";
  ASSERT_THAT(notes.front(), HasSubstr("EXPLORE placeholder 5"));
  const avs::v1::FollowPath* first = FirstDrive(env);
  ASSERT_NE(first, nullptr);
  EXPECT_NEAR(first->waypoints(first->waypoints_size() - 1).x(), 4.0, 0.05);
  EXPECT_NEAR(first->waypoints(first->waypoints_size() - 1).y(), 1.0, 0.05);
  EXPECT_GT(env.Actions(avs::v1::ACTION_TYPE_EXPLORE, avs::v1::COMMAND_OUTCOME_UNSPECIFIED), 0);
}

// Placeholder 5 never closes: the frontier baseline drives to it, looks around there, and
// reports it as a dead end once (the world model then keeps it from becoming a placeholder
// again, in this run and in a known map saved from it). A drive that fails is no dead end.
TEST(ExecutiveTest, APlaceholderStillOpenOnceTheRobotLookedAroundAtItIsADeadEnd) {
  {
    OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
    (void)RunFrontier(&env);
    EXPECT_THAT(env.dead_ends(), ::testing::ElementsAre(5));
    EXPECT_THAT(env.Notes(), Contains(HasSubstr("placeholder 5 stays open with the robot at it")));
  }
  {
    OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_BLOCKED, "blocked"), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
    (void)RunFrontier(&env);
    EXPECT_THAT(env.dead_ends(), ::testing::IsEmpty());
  }
}

TEST(ExecutiveTest, NoNoteForADriveThatEndedWell) {
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  (void)RunFrontier(&env);
  EXPECT_GE(env.Actions(avs::v1::ACTION_TYPE_MOVE, avs::v1::COMMAND_OUTCOME_SUCCEEDED), 1);
  for (const std::string& note : env.Notes()) {
    EXPECT_THAT(note, ::testing::Not(HasSubstr("FollowPath command"))) << note;
  }
}

avs::v1::Detection CerealBoxAt(double x, double y, double z) {
  avs::v1::Detection d;
  d.mutable_header()->set_frame_id("map");
  d.set_label("cereal_box");
  d.set_confidence(0.9f);
  d.mutable_position()->set_x(x);
  d.mutable_position()->set_y(y);
  d.mutable_position()->set_z(z);
  return d;
}

std::vector<avs::v1::Command> ViewCommands(const OpenFloor& env) {
  std::vector<avs::v1::Command> out;
  for (const avs::v1::Command& c : env.commands()) {
    if (c.has_process_view()) out.push_back(c);
  }
  return out;
}

// A confirming view of the point (x, y): from confirm_distance_m, facing it.
void ExpectAimedAt(const avs::v1::ProcessView& view, double x, double y) {
  EXPECT_NEAR(std::hypot(view.pose().x() - x, view.pose().y() - y), ExecutiveOptions{}.confirm_distance_m, 1e-6);
  EXPECT_NEAR(view.pose().yaw(), std::atan2(y - view.pose().y(), x - view.pose().x()), 1e-6);
}

// The first view sees the cereal box; the robot looks at it once more, from 1.2 m and aimed
// at it, and only that second detection, 0.07 m from the first, ends the search FOUND.
TEST(ExecutiveTest, ASecondViewAimedAtADetectionConfirmsItBeforeTheSearchEndsFound) {
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  env.ViewSees(0, {CerealBoxAt(1.5, 0.5, 0.8)});
  env.ViewSees(1, {CerealBoxAt(1.55, 0.45, 0.8)});
  const SearchOutcome outcome = RunFrontier(&env);
  ASSERT_EQ(outcome.state, avs::v1::SEARCH_STATE_FOUND) << outcome.reason;
  ASSERT_TRUE(outcome.found.has_value());
  EXPECT_NEAR(outcome.found->position().x(), 1.55, 1e-6);
  const std::vector<avs::v1::Command> views = ViewCommands(env);
  ASSERT_EQ(views.size(), 2u);
  const avs::v1::ProcessView& second = views[1].process_view();
  ExpectAimedAt(second, 1.5, 0.5);
  EXPECT_LT(second.tilt_rad(), 0.0);  // the box is below the camera (1.4 m)
  EXPECT_THAT(env.Notes(), Contains(HasSubstr("cereal_box confirmed")));
}

// A detection the second view does not repeat (an ORB match on something else) is no find:
// the search goes on to its end without the target.
TEST(ExecutiveTest, ADetectionTheSecondViewDoesNotRepeatIsNoFind) {
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  env.ViewSees(0, {CerealBoxAt(1.5, 0.5, 0.8)});
  const SearchOutcome outcome = RunFrontier(&env);
  EXPECT_EQ(outcome.state, avs::v1::SEARCH_STATE_EXHAUSTED) << outcome.reason;
  EXPECT_FALSE(outcome.found.has_value());
  EXPECT_THAT(env.Notes(), Contains(HasSubstr("cereal_box at (1.50, 0.50, 0.80) not confirmed")));
  // The frontier method's eight views (four headings before and after its drive) and the one
  // confirming view.
  EXPECT_EQ(ViewCommands(env).size(), 9u);
}

SearchOutcome RunFrontier(OpenFloor* env, const ExecutiveOptions& options) {
  avs::v1::Search search;
  search.set_method(avs::v1::SEARCH_METHOD_FRONTIER);
  search.set_target_label("cereal_box");
  SearchExecutive executive(search, knowledge::Knowledge{}, env, options);
  return executive.Run();
}

int NotesWith(const std::vector<std::string>& notes, const std::string& text) {
  return static_cast<int>(
      std::count_if(notes.begin(), notes.end(), [&](const std::string& n) { return n.find(text) != std::string::npos; }));
}

// Without confirm_by_agreement: something at one place that looks like the target from the
// frontier method's own views but never from a view aimed at it. Two confirmations fail,
// then that place gives no more candidates — every later view sees it, and none of them is
// taken for a find.
TEST(ExecutiveTest, APlaceWhoseDetectionsTwiceFailedConfirmationGivesNoMoreCandidates) {
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  // Views 1 and 3 are the two confirmations; from view 4 on every view would confirm.
  for (int n : {0, 2, 4, 5, 6, 7, 8, 9, 10, 11}) env.ViewSees(n, {CerealBoxAt(1.5, 0.5, 0.8)});
  ExecutiveOptions options;
  options.confirm_by_agreement = false;
  const SearchOutcome outcome = RunFrontier(&env, options);
  EXPECT_EQ(outcome.state, avs::v1::SEARCH_STATE_EXHAUSTED) << outcome.reason;
  EXPECT_EQ(ViewCommands(env).size(), 10u);  // eight of its own, two confirmations
  const std::vector<std::string> notes = env.Notes();
  EXPECT_EQ(std::count_if(notes.begin(), notes.end(),
                          [](const std::string& n) { return n.find("not confirmed") != std::string::npos; }),
            2);
}

// With confirm_by_agreement (the default), the same views: the frontier method looks around
// at four headings from the start (views 0, 2 and 4 there, with the aimed views 1 and 3 in
// between), then from (2.5, 0) after its drive. Views from one spot are one viewpoint: views
// 0 and 2 agree but do not confirm, and both aimed views miss, so the place gives no more
// candidates. The first view from (2.5, 0) places the box with them: that is the find,
// without a third aimed view.
TEST(ExecutiveTest, TwoViewpointsThatPlaceTheTargetTogetherConfirmItThoughTheAimedViewsMissedIt) {
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  for (int n : {0, 2, 4}) env.ViewSees(n, {CerealBoxAt(1.5, 0.5, 0.8)});
  env.ViewSees(6, {CerealBoxAt(1.56, 0.46, 0.82)});
  const SearchOutcome outcome = RunFrontier(&env);
  ASSERT_EQ(outcome.state, avs::v1::SEARCH_STATE_FOUND) << outcome.reason;
  EXPECT_NEAR(outcome.found->position().x(), 1.56, 1e-6);
  const std::vector<avs::v1::Command> views = ViewCommands(env);
  ASSERT_EQ(views.size(), 7u);  // four from the start, two aimed, one from (2.5, 0)
  ExpectAimedAt(views[1].process_view(), 1.5, 0.5);
  ExpectAimedAt(views[3].process_view(), 1.5, 0.5);
  EXPECT_NEAR(views[6].process_view().pose().x(), 2.5, 1e-6);
  const std::vector<std::string> notes = env.Notes();
  EXPECT_EQ(NotesWith(notes, "not confirmed"), 2);
  EXPECT_EQ(NotesWith(notes, "cereal_box confirmed: two views 2.5 m apart"), 1);
}

// The aimed view misses the candidate but sees the box where the first view also had it
// (its second detection): those two viewpoints, 0.38 m apart, agree, and that is the find.
TEST(ExecutiveTest, TheAimedViewsDetectionElsewhereAgreesWithTheFirstViewsOther) {
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  env.ViewSees(0, {CerealBoxAt(1.5, 0.5, 0.8), CerealBoxAt(1.5, 1.2, 0.8)});
  env.ViewSees(1, {CerealBoxAt(1.52, 1.18, 0.8)});
  const SearchOutcome outcome = RunFrontier(&env);
  ASSERT_EQ(outcome.state, avs::v1::SEARCH_STATE_FOUND) << outcome.reason;
  EXPECT_NEAR(outcome.found->position().y(), 1.18, 1e-6);
  const std::vector<avs::v1::Command> views = ViewCommands(env);
  ASSERT_EQ(views.size(), 2u);
  ExpectAimedAt(views[1].process_view(), 1.5, 0.5);
  const std::vector<std::string> notes = env.Notes();
  EXPECT_EQ(NotesWith(notes, "cereal_box at (1.50, 0.50, 0.80) not confirmed"), 1);
  EXPECT_EQ(NotesWith(notes, "cereal_box confirmed: two views 0.4 m apart"), 1);
}

// Views from two places that put the box more than confirm_radius_m apart do not agree:
// the search goes on to its end without the target.
TEST(ExecutiveTest, TwoViewpointsThatPlaceTheTargetApartAreNoFind) {
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  env.ViewSees(0, {CerealBoxAt(1.5, 0.5, 0.8)});
  env.ViewSees(5, {CerealBoxAt(1.5, 1.2, 0.8)});  // 0.7 m from the first, from (2.5, 0)
  const SearchOutcome outcome = RunFrontier(&env);
  EXPECT_EQ(outcome.state, avs::v1::SEARCH_STATE_EXHAUSTED) << outcome.reason;
  EXPECT_FALSE(outcome.found.has_value());
  const std::vector<std::string> notes = env.Notes();
  EXPECT_EQ(NotesWith(notes, "not confirmed"), 2);
  EXPECT_EQ(NotesWith(notes, "confirmed: two views"), 0);
}

// The first view's detection was placed by the robot with the correction the command
// carried; while it took the view, the world model's correction moved on by 1 m (odometry
// drifted). Re-placed with the new one, the detection is where the confirming view, sent
// with the new correction, sees the box again; left where the robot put it, it would be
// 1 m off and never confirmed.
TEST(ExecutiveTest, AViewsDetectionsArePlacedWithTheCorrectionAtItsResult) {
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  env.ViewSees(0, {CerealBoxAt(1.5, 0.5, 0.8)});    // placed with the identity correction
  env.CorrectionAfterView(0, 1.0, 0.0, 0.0);        // odom's origin is at (1, 0) in the map now
  env.ViewSees(1, {CerealBoxAt(2.5, 0.5, 0.8)});    // the confirming view, with the new one
  const SearchOutcome outcome = RunFrontier(&env);
  ASSERT_EQ(outcome.state, avs::v1::SEARCH_STATE_FOUND) << outcome.reason;
  EXPECT_NEAR(outcome.found->position().x(), 2.5, 1e-6);
  const std::vector<avs::v1::Command> views = ViewCommands(env);
  ASSERT_EQ(views.size(), 2u);
  const avs::v1::ProcessView& second = views[1].process_view();
  ExpectAimedAt(second, 2.5, 0.5);
  EXPECT_NEAR(second.map_to_odom().pose().x(), 1.0, 1e-12);
}

// The robot cannot get to the confirming view (it ends TIMED_OUT): that is no evidence
// against the candidate. The view that detected it is taken again, and its second
// detection there confirms it.
TEST(ExecutiveTest, AConfirmingViewTheRobotCannotGetToGivesWayToTheDetectingViewAgain) {
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  env.ViewSees(0, {CerealBoxAt(1.5, 0.5, 0.8)});
  env.ViewTimesOut(1);
  env.ViewSees(2, {CerealBoxAt(1.52, 0.5, 0.8)});
  const SearchOutcome outcome = RunFrontier(&env);
  ASSERT_EQ(outcome.state, avs::v1::SEARCH_STATE_FOUND) << outcome.reason;
  const std::vector<avs::v1::Command> views = ViewCommands(env);
  ASSERT_EQ(views.size(), 3u);
  ExpectAimedAt(views[1].process_view(), 1.5, 0.5);
  const avs::v1::Pose2D& first = views[0].process_view().pose();
  const avs::v1::Pose2D& again = views[2].process_view().pose();
  EXPECT_DOUBLE_EQ(again.x(), first.x());
  EXPECT_DOUBLE_EQ(again.y(), first.y());
  EXPECT_DOUBLE_EQ(again.yaw(), first.yaw());
  EXPECT_DOUBLE_EQ(views[2].process_view().tilt_rad(), views[0].process_view().tilt_rad());
  EXPECT_THAT(env.Notes(), Contains(HasSubstr("cereal_box confirmed")));
}

// A room whose 3-D map grew while the robot took its views (a side table it had not seen
// when the views were planned) is not searched to threshold: it gets a new round of
// views, planned with the earlier views' misses applied; at most max_view_rounds rounds.
// A room whose map did not change gets one.
// Some view within the camera's 2 m of (x, y) and facing it.
bool AViewFaces(const OpenFloor& env, double x, double y) {
  for (const avs::v1::Command& c : ViewCommands(env)) {
    const avs::v1::Pose2D& pose = c.process_view().pose();
    if (std::hypot(pose.x() - x, pose.y() - y) < 2.0 &&
        std::cos(std::atan2(y - pose.y(), x - pose.x()) - pose.yaw()) > 0.8) {
      return true;
    }
  }
  return false;
}

TEST(ExecutiveTest, ARoomWhoseMapGrewWhileTheRobotLookedGetsANewRoundOfViews) {
  auto rounds = [](const std::vector<std::string>& notes) {
    return std::count_if(notes.begin(), notes.end(),
                         [](const std::string& n) { return n.find("CALCULATEVIEWS room 1") != std::string::npos; });
  };
  // The side table's centre.
  auto faces_side_table = [](const OpenFloor& env) { return AViewFaces(env, -1.75, -1.75); };
  const ExecutiveOptions options;
  {
    OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""),
                  /*counter=*/true);
    env.MakeAKitchenWithACounter();
    EXPECT_EQ(RunInformed(&env, options).state, avs::v1::SEARCH_STATE_EXHAUSTED);
    EXPECT_EQ(rounds(env.Notes()), 1);
    EXPECT_THAT(env.Notes(), testing::Not(Contains(HasSubstr("open to new views"))));
    EXPECT_FALSE(faces_side_table(env)) << "the first round alone already faces where the side table appears";
  }
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""),
                /*counter=*/true);
  env.MakeAKitchenWithACounter();
  env.SideTableAfterViews(1);
  EXPECT_EQ(RunInformed(&env, options).state, avs::v1::SEARCH_STATE_EXHAUSTED);
  const std::vector<std::string> notes = env.Notes();
  EXPECT_THAT(notes, Contains(HasSubstr("its map grew while the robot looked")));
  EXPECT_THAT(notes, Contains(HasSubstr("CALCULATEVIEWS room 1 (round 2")));
  EXPECT_GE(rounds(notes), 2);
  EXPECT_LE(rounds(notes), options.max_view_rounds);
  // The second round looks at the side table.
  EXPECT_TRUE(faces_side_table(env)) << "no view faced the side table";
}

// With a share of the room's probability on the cells its 3-D map has not seen yet
// (distribution.unknown_mass_fraction), some view looks into the unmapped corner; without
// it the views look only where the map shows something to rest on (the counter).
TEST(ExecutiveTest, WithUnknownMassAViewLooksIntoThePartOfTheRoomTheMapHasNotSeen) {
  for (double share : {0.0, 0.3}) {
    OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""),
                  /*counter=*/true);
    env.MakeAKitchenWithACounter(/*unmapped_corner=*/true);
    ExecutiveOptions options;
    options.distribution.unknown_mass_fraction = share;
    EXPECT_EQ(RunInformed(&env, options).state, avs::v1::SEARCH_STATE_EXHAUSTED) << share;
    EXPECT_EQ(AViewFaces(env, -1.75, -1.75), share > 0.0) << "unknown mass " << share;
  }
}

// target_recall: a search for a target the detector finds in half the views that show it
// takes less off the room's distribution with each view that misses (the sensor model misses
// with 0.5, not 0.1), so β after the first view is lower; a recall given for another label
// changes nothing.
TEST(ExecutiveTest, ATargetsRecallSetsHowMuchAMissedViewSearches) {
  auto first_beta = [](const ExecutiveOptions& options) {
    OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""),
                  /*counter=*/true);
    env.MakeAKitchenWithACounter();
    EXPECT_EQ(RunInformed(&env, options).state, avs::v1::SEARCH_STATE_EXHAUSTED);
    EXPECT_FALSE(env.betas().empty());
    return env.betas().empty() ? -1.0 : env.betas().front();
  };
  const double by_default = first_beta(ExecutiveOptions{});
  ExecutiveOptions half;
  half.target_recall = {{"cereal_box", 0.5}};
  ExecutiveOptions other;
  other.target_recall = {{"stapler", 0.5}};
  EXPECT_GT(by_default, 0.0);
  EXPECT_LT(first_beta(half), 0.8 * by_default);
  EXPECT_DOUBLE_EQ(first_beta(other), by_default);
}

// Off (confirm_detections false): the first detection is the find.
TEST(ExecutiveTest, WithoutConfirmationTheFirstDetectionIsTheFind) {
  OpenFloor env(Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""), Result(avs::v1::COMMAND_OUTCOME_SUCCEEDED, ""));
  env.ViewSees(0, {CerealBoxAt(1.5, 0.5, 0.8)});
  avs::v1::Search search;
  search.set_method(avs::v1::SEARCH_METHOD_FRONTIER);
  search.set_target_label("cereal_box");
  ExecutiveOptions options;
  options.confirm_detections = false;
  SearchExecutive executive(search, knowledge::Knowledge{}, &env, options);
  const SearchOutcome outcome = executive.Run();
  EXPECT_EQ(outcome.state, avs::v1::SEARCH_STATE_FOUND) << outcome.reason;
  EXPECT_EQ(ViewCommands(env).size(), 1u);
}

}  // namespace
}  // namespace avs::offboard::executive
