// Whole searches with the real processes (issue 7 item 8; paper §VIII-C, Fig. 11): avs-server
// with the default knowledge and avs-onboard on the simulated robot in three_rooms, a cereal
// box on the kitchen table, on loopback, the simulation at a few times wall-clock speed. A user
// starts a search with SearchService.StartSearch and watches it; the test asserts what that user
// would check: the search ends FOUND with the box where it really is, the decisions say why the
// robot went where it went, and cancelling stops the robot.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <cmath>
#include <filesystem>
#include <thread>

#include "avs/v1/search.grpc.pb.h"
#include "grpcpp/create_channel.h"
#include "tests/support/process.h"

namespace avs::testing {
namespace {

constexpr double kTimeScale = 3.0;
// The box on the kitchen table (6.0, 2.5) at offset (0.35, 0), its front facing east.
constexpr char kBox[] = "cereal_box@k_table:0.35:0:1.5708";
constexpr double kBoxWorld[2] = {6.35, 2.5};

std::unique_ptr<grpc::ClientContext> Context(int seconds = 10) {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(seconds));
  return context;
}

class SearchScenarioTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir();
    StartServer();
  }
  void TearDown() override {
    StopRobot();
    StopServer();
    std::filesystem::remove_all(dir_);
  }

  // avs-server on a free port, its saved maps in dir_/maps (kept across restarts).
  void StartServer() {
    const std::string port_file = dir_ + "/server" + std::to_string(++servers_) + ".port";
    server_ = std::make_unique<Process>(std::vector<std::string>{BinPath("avs-server"), "--listen", "127.0.0.1:0",
                                                                 "--port-file", port_file, "--maps-dir", dir_ + "/maps"},
                                        dir_, "server" + std::to_string(servers_));
    ASSERT_TRUE(WaitFor([&] { return !ReadFile(port_file).empty(); }, std::chrono::seconds(10))) << server_->Stderr();
    address_ = "127.0.0.1:" + ReadFile(port_file);
    while (!address_.empty() && (address_.back() == '\n' || address_.back() == ' ')) address_.pop_back();
    search_ = avs::v1::SearchService::NewStub(grpc::CreateChannel(address_, grpc::InsecureChannelCredentials()));
  }
  void StopServer() {
    if (!server_) return;
    server_->Signal(SIGTERM);
    EXPECT_EQ(server_->Wait(std::chrono::seconds(15)), std::optional<int>(0)) << server_->Stderr();
    server_.reset();
  }
  void StopRobot() {
    if (!onboard_) return;
    onboard_->Signal(SIGINT);
    onboard_->Wait(std::chrono::seconds(10));
    onboard_.reset();
  }

  // The robot at `start` (world frame) in three_rooms, with the box on the kitchen table
  // unless `with_box` is false.
  void StartRobot(std::array<double, 3> start, bool with_box = true) {
    start_ = start;
    const std::string pose = std::to_string(start[0]) + "," + std::to_string(start[1]) + "," + std::to_string(start[2]);
    std::vector<std::string> argv = {BinPath("avs-onboard"), "--config", "firmware_config/robot.yaml", "--server",
                                     address_, "--no-record", "--world", "tools/sim/worlds/three_rooms.yaml",
                                     "--start", pose, "--time-scale", std::to_string(kTimeScale)};
    if (with_box) argv.insert(argv.end(), {"--place-object", kBox});
    onboard_ = std::make_unique<Process>(argv, dir_, "onboard" + std::to_string(++robots_));
    ASSERT_TRUE(WaitFor(
        [&] {
          avs::v1::ListRobotsResponse r;
          return search_->ListRobots(Context().get(), {}, &r).ok() && r.robots_size() > 0 && r.robots(0).connected() &&
                 r.robots(0).telemetry_received() > 50;
        },
        std::chrono::seconds(20)))
        << onboard_->Stderr();
  }

  // The box in the map frame: the map is the robot's odometry frame at its start.
  std::array<double, 2> BoxInMap() const {
    const double dx = kBoxWorld[0] - start_[0], dy = kBoxWorld[1] - start_[1];
    const double c = std::cos(start_[2]), s = std::sin(start_[2]);
    return {c * dx + s * dy, -s * dx + c * dy};
  }

  grpc::Status Start(const std::string& label, avs::v1::Search* out,
                     avs::v1::MapMode mode = avs::v1::MAP_MODE_UNKNOWN,
                     avs::v1::SearchMethod method = avs::v1::SEARCH_METHOD_INFORMED,
                     const avs::v1::StartSearchRequest& known = {}) {
    avs::v1::StartSearchRequest request = known;
    request.set_robot_id("avs-robot-1");
    request.set_target_label(label);
    request.set_method(method);
    request.set_map_mode(mode);
    request.set_timeout_s(900);
    avs::v1::StartSearchResponse response;
    grpc::Status status = search_->StartSearch(Context().get(), request, &response);
    *out = response.search();
    return status;
  }

  // Every event until the search ends (or `limit` passes).
  std::vector<avs::v1::SearchEvent> Watch(const std::string& id, std::chrono::seconds limit) {
    std::vector<avs::v1::SearchEvent> events;
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + limit);
    avs::v1::WatchSearchRequest request;
    request.set_search_id(id);
    auto reader = search_->WatchSearch(&context, request);
    avs::v1::WatchSearchResponse response;
    while (reader->Read(&response)) events.push_back(response.event());
    (void)reader->Finish();
    return events;
  }

  avs::v1::Search Get(const std::string& id) {
    avs::v1::GetSearchRequest request;
    request.set_search_id(id);
    avs::v1::GetSearchResponse response;
    EXPECT_TRUE(search_->GetSearch(Context().get(), request, &response).ok());
    return response.search();
  }

  std::string dir_, address_;
  int servers_ = 0, robots_ = 0;
  std::array<double, 3> start_{};
  std::unique_ptr<Process> server_, onboard_;
  std::unique_ptr<avs::v1::SearchService::Stub> search_;
};

std::string Transcript(const std::vector<avs::v1::SearchEvent>& events) {
  std::string out;
  for (const auto& e : events) {
    if (e.has_decision()) out += "decision: " + e.decision().trigger() + "\n";
    if (e.has_action()) {
      out += "action " + avs::v1::ActionType_Name(e.action().action()) + " " + std::to_string(e.action().subject_id()) +
             " " + avs::v1::CommandOutcome_Name(e.action().outcome()) + "\n";
    }
    if (e.has_state()) out += "state " + avs::v1::SearchState_Name(e.state()) + "\n";
  }
  return out;
}

// One line per search for the test log: how it went, so a slow or odd run can be told
// from the others without rerunning it (the server's wall time from start to end, about
// kTimeScale times as much simulated, and which actions did not succeed).
void Report(const avs::v1::Search& done, const std::vector<avs::v1::SearchEvent>& events) {
  const double wall_s = static_cast<double>(done.end_time().seconds() - done.start_time().seconds()) +
                         1e-9 * static_cast<double>(done.end_time().nanos() - done.start_time().nanos());
  std::map<std::string, int> outcomes;
  int actions = 0;
  for (const auto& e : events) {
    if (!e.has_action() || e.action().outcome() == avs::v1::COMMAND_OUTCOME_UNSPECIFIED) continue;
    ++actions;
    if (e.action().outcome() != avs::v1::COMMAND_OUTCOME_SUCCEEDED) {
      ++outcomes[avs::v1::ActionType_Name(e.action().action()) + " " + avs::v1::CommandOutcome_Name(e.action().outcome())];
    }
  }
  std::string others;
  for (const auto& [what, n] : outcomes) others += " " + what + " x" + std::to_string(n) + ";";
  std::printf("search %s: %s after %.0f s wall (time scale %.0f), %.1f m, %u views, %u decisions, "
              "%d actions ended; not succeeded:%s\n",
              done.search_id().c_str(), avs::v1::SearchState_Name(done.state()).c_str(), wall_s, kTimeScale,
              done.trajectory_m(), done.views(), done.decisions(), actions,
              others.empty() ? " none" : others.c_str());
}

// Fig. 11 (a): from the west end of the corridor the robot looks for the cereal box; it
// goes into the kitchen, searches it and finds the box there.
TEST_F(SearchScenarioTest, FromTheCorridorTheRobotFindsTheCerealBoxInTheKitchen) {
  StartRobot({1.0, 5.0, 0.0});
  avs::v1::Search search;
  grpc::Status status = Start("cereal_box", &search);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(search.state(), avs::v1::SEARCH_STATE_RUNNING);
  const std::vector<avs::v1::SearchEvent> events = Watch(search.search_id(), std::chrono::seconds(600));
  const std::string transcript = Transcript(events);
  const avs::v1::Search done = Get(search.search_id());
  Report(done, events);
  ASSERT_EQ(done.state(), avs::v1::SEARCH_STATE_FOUND)
      << transcript << "server:\n" << server_->Stderr() << "onboard:\n" << onboard_->Stderr();
  const std::array<double, 2> box = BoxInMap();
  EXPECT_LT(std::hypot(done.found().position().x() - box[0], done.found().position().y() - box[1]), 0.5)
      << done.found().DebugString();
  EXPECT_EQ(done.found().label(), "cereal_box");
  EXPECT_GT(done.views(), 0u);
  EXPECT_GT(done.trajectory_m(), 4.0) << "the kitchen is some metres from the start";
  // Every decision says why: a plan with its assumptions, or what the session concluded.
  int plans = 0;
  bool searched = false;
  for (const auto& e : events) {
    if (!e.has_decision()) continue;
    EXPECT_FALSE(e.decision().trigger().empty());
    if (e.decision().plan().steps_size() > 0) ++plans;
    searched |= e.decision().trigger().find("contingent session") != std::string::npos;
  }
  EXPECT_GT(plans, 0) << transcript;
  EXPECT_TRUE(searched) << "the box was found by a room search's PROCESSVIEW\n" << transcript;

  // The place map carries the robot's path for the Fig. 11 picture: as long as the
  // distance the search reports, from the start to where the box was seen.
  avs::v1::GetPlaceMapRequest map_request;
  map_request.set_robot_id("avs-robot-1");
  avs::v1::GetPlaceMapResponse map;
  ASSERT_TRUE(search_->GetPlaceMap(Context().get(), map_request, &map).ok());
  const auto& path = map.place_map().robot_path();
  ASSERT_GE(path.size(), 20);
  double length = 0;
  for (int i = 1; i < path.size(); ++i) {
    length += std::hypot(path[i].x() - path[i - 1].x(), path[i].y() - path[i - 1].y());
  }
  EXPECT_NEAR(length, done.trajectory_m(), 0.2 * done.trajectory_m());
  EXPECT_LT(std::hypot(path[0].x(), path[0].y()), 0.5) << "the map frame is the odometry frame at the start";
  EXPECT_LT(std::hypot(path[path.size() - 1].x() - box[0], path[path.size() - 1].y() - box[1]), 2.5);
}

TEST_F(SearchScenarioTest, CancellingStopsTheSearchAndBadRequestsAreRefused) {
  StartRobot({1.0, 5.0, 0.0});
  avs::v1::Search search;
  EXPECT_EQ(Start("unicorn", &search).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(Start("cereal_box", &search, avs::v1::MAP_MODE_KNOWN).error_code(), grpc::StatusCode::INVALID_ARGUMENT)
      << "a known-map search names its map and start pose";
  ASSERT_TRUE(Start("cereal_box", &search).ok());
  // Let it decide and start driving, then cancel.
  ASSERT_TRUE(WaitFor([&] { return Get(search.search_id()).decisions() > 0; }, std::chrono::seconds(30)))
      << server_->Stderr();
  avs::v1::CancelSearchRequest cancel;
  cancel.set_search_id(search.search_id());
  avs::v1::CancelSearchResponse cancelled;
  ASSERT_TRUE(search_->CancelSearch(Context().get(), cancel, &cancelled).ok());
  EXPECT_EQ(cancelled.search().state(), avs::v1::SEARCH_STATE_CANCELLED);
  // The executive lets go of the robot and stops it: within a few seconds its odometry stands
  // still, and a new search can start.
  auto pose = [&] {
    avs::v1::ListRobotsResponse r;
    EXPECT_TRUE(search_->ListRobots(Context().get(), {}, &r).ok());
    return r.robots_size() > 0 ? r.robots(0).pose_odom() : avs::v1::Pose2D();
  };
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const avs::v1::Pose2D a = pose();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const avs::v1::Pose2D b = pose();
  EXPECT_LT(std::hypot(b.x() - a.x(), b.y() - a.y()), 0.02) << "the robot still drives after the cancel";
  EXPECT_LT(std::abs(std::remainder(b.yaw() - a.yaw(), 2 * M_PI)), 0.02) << "the robot still turns after the cancel";
  EXPECT_EQ(Get(search.search_id()).state(), avs::v1::SEARCH_STATE_CANCELLED);
  avs::v1::Search again;
  EXPECT_TRUE(WaitFor([&] { return Start("mug", &again).ok(); }, std::chrono::seconds(10)));
}

// Drives the robot along `route` (map-frame points from the map origin, where it starts),
// one FollowPath per leg. A leg has ended when the robot drove its length (to within
// 0.6 m: goal tolerance and odometry scale) and stands still; its odometry drifts from the
// map frame, so the distance driven is compared, not the position (as
// tools/record/record_three_rooms.sh does). False (and why) if a leg does not end in 90 s.
::testing::AssertionResult DriveRoute(avs::v1::SearchService::Stub* search, const std::string& robot,
                                      const std::vector<std::array<double, 2>>& route) {
  auto pose = [&] {
    avs::v1::ListRobotsResponse r;
    (void)search->ListRobots(Context().get(), {}, &r);
    return r.robots_size() > 0 ? r.robots(0).pose_odom() : avs::v1::Pose2D();
  };
  std::array<double, 2> from{0.0, 0.0};
  for (const auto& to : route) {
    avs::v1::SendCommandRequest request;
    request.set_robot_id(robot);
    auto* follow = request.mutable_command()->mutable_follow_path();
    follow->set_max_speed_mps(0.4);
    auto* w = follow->add_waypoints();
    w->set_x(to[0]);
    w->set_y(to[1]);
    avs::v1::SendCommandResponse response;
    grpc::Status s = search->SendCommand(Context().get(), request, &response);
    if (!s.ok() || response.ack().status() != avs::v1::ACK_STATUS_ACCEPTED) {
      return ::testing::AssertionFailure() << "leg to (" << to[0] << ", " << to[1] << "): " << s.error_message()
                                           << " " << response.ShortDebugString();
    }
    const double length = std::hypot(to[0] - from[0], to[1] - from[1]);
    avs::v1::Pose2D last = pose();
    double driven = 0;
    const bool ended = WaitFor(
        [&] {
          std::this_thread::sleep_for(std::chrono::milliseconds(400));
          const avs::v1::Pose2D now = pose();
          const double step = std::hypot(now.x() - last.x(), now.y() - last.y());
          driven += step;
          last = now;
          return step < 0.005 && driven > length - 0.6;
        },
        std::chrono::seconds(90));
    if (!ended) {
      return ::testing::AssertionFailure() << "leg to (" << to[0] << ", " << to[1] << ") did not end: " << driven
                                           << " m of " << length << " m driven";
    }
    from = to;
  }
  return ::testing::AssertionSuccess();
}

// The paper's known-map condition (§VIII-B): a first run maps the floor and its map is saved;
// later — a new server, a new robot process at another start — a search starts on the saved
// map. The rooms are known from the start (their categories are not: the beliefs start from
// the priors), and the robot finds the box, reported in the saved map's frame.
TEST_F(SearchScenarioTest, OnTheMapOfAnEarlierRunTheRobotFindsTheCerealBox) {
  // Run 1: no box; along the corridor and into every room (tools/record/record_three_rooms.sh's
  // route), in the map frame = the odometry frame at the world start (1, 5, 0).
  StartRobot({1.0, 5.0, 0.0}, /*with_box=*/false);
  ASSERT_TRUE(DriveRoute(search_.get(), "avs-robot-1",
                         {{1.5, 0.0}, {1.5, 3.0}, {1.5, 0.0}, {6.5, 0.0}, {6.5, -2.8}, {6.5, 0.0}, {10.2, 0.0},
                          {12.8, 0.0}}))
      << onboard_->Stderr();
  avs::v1::SaveMapRequest save;
  save.set_robot_id("avs-robot-1");
  save.set_name("three_rooms_run1");
  avs::v1::SaveMapResponse saved;
  grpc::Status status = search_->SaveMap(Context().get(), save, &saved);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_GE(saved.rooms(), 3u) << "the corridor and the rooms off it";
  EXPECT_GE(saved.doors(), 2u);
  EXPECT_GT(saved.octomap_leaves(), 0u);
  StopRobot();
  StopServer();

  // Run 2: a new server on the same maps, the robot in the corridor east of the kitchen door,
  // facing west, the box on the kitchen table.
  StartServer();
  avs::v1::ListMapsResponse maps;
  ASSERT_TRUE(search_->ListMaps(Context().get(), {}, &maps).ok());
  ASSERT_EQ(maps.maps_size(), 1);
  EXPECT_EQ(maps.maps(0).name(), "three_rooms_run1");
  StartRobot({9.0, 5.0, M_PI});
  avs::v1::StartSearchRequest known;
  known.set_known_map("three_rooms_run1");
  known.mutable_start_pose_map()->set_x(9.0 - 1.0);
  known.mutable_start_pose_map()->set_y(5.0 - 5.0);
  known.mutable_start_pose_map()->set_yaw(M_PI);
  avs::v1::Search search;
  status = Start("cereal_box", &search, avs::v1::MAP_MODE_KNOWN, avs::v1::SEARCH_METHOD_INFORMED, known);
  ASSERT_TRUE(status.ok()) << status.error_message() << server_->Stderr();
  EXPECT_EQ(search.known_map(), "three_rooms_run1");
  const std::vector<avs::v1::SearchEvent> events = Watch(search.search_id(), std::chrono::seconds(600));
  const std::string transcript = Transcript(events);
  const avs::v1::Search done = Get(search.search_id());
  Report(done, events);
  ASSERT_EQ(done.state(), avs::v1::SEARCH_STATE_FOUND)
      << transcript << "server:\n" << server_->Stderr() << "onboard:\n" << onboard_->Stderr();
  // The box in the saved map's frame: world minus run 1's start.
  EXPECT_LT(std::hypot(done.found().position().x() - (kBoxWorld[0] - 1.0), done.found().position().y() - (kBoxWorld[1] - 5.0)),
            0.5)
      << done.found().DebugString();
  // The first beliefs the search reports, before the robot moved: the saved map's rooms.
  const auto first = std::find_if(events.begin(), events.end(), [](const auto& e) { return e.has_beliefs(); });
  ASSERT_NE(first, events.end());
  EXPECT_EQ(first->beliefs().rooms_size(), static_cast<int>(saved.rooms())) << transcript;
  EXPECT_THAT(server_->Stderr(), ::testing::HasSubstr("world model replaced by saved map 'three_rooms_run1'"));
}

}  // namespace
}  // namespace avs::testing
