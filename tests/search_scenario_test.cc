// Whole searches with the real processes (issue 7 item 8; paper §VIII-C, Fig. 11): avs-server
// with the default knowledge and avs-onboard on the simulated robot in three_rooms, a cereal
// box on the kitchen table, on loopback, the simulation at a few times wall-clock speed. A user
// starts a search with SearchService.StartSearch and watches it; the test asserts what that user
// would check: the search ends FOUND with the box where it really is, the decisions say why the
// robot went where it went, and cancelling stops the robot.
#include <gtest/gtest.h>
#include <signal.h>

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
    const std::string port_file = dir_ + "/server.port";
    server_ = std::make_unique<Process>(
        std::vector<std::string>{BinPath("avs-server"), "--listen", "127.0.0.1:0", "--port-file", port_file}, dir_,
        "server");
    ASSERT_TRUE(WaitFor([&] { return !ReadFile(port_file).empty(); }, std::chrono::seconds(10))) << server_->Stderr();
    address_ = "127.0.0.1:" + ReadFile(port_file);
    while (!address_.empty() && (address_.back() == '\n' || address_.back() == ' ')) address_.pop_back();
    search_ = avs::v1::SearchService::NewStub(grpc::CreateChannel(address_, grpc::InsecureChannelCredentials()));
  }
  void TearDown() override {
    if (onboard_) {
      onboard_->Signal(SIGINT);
      onboard_->Wait(std::chrono::seconds(10));
    }
    server_->Signal(SIGTERM);
    EXPECT_EQ(server_->Wait(std::chrono::seconds(15)), std::optional<int>(0)) << server_->Stderr();
    std::filesystem::remove_all(dir_);
  }

  // The robot at `start` (world frame) in three_rooms with the box on the kitchen table.
  void StartRobot(std::array<double, 3> start) {
    start_ = start;
    const std::string pose = std::to_string(start[0]) + "," + std::to_string(start[1]) + "," + std::to_string(start[2]);
    onboard_ = std::make_unique<Process>(
        std::vector<std::string>{BinPath("avs-onboard"), "--config", "firmware_config/robot.yaml", "--server", address_,
                                 "--no-record", "--world", "tools/sim/worlds/three_rooms.yaml", "--place-object", kBox,
                                 "--start", pose, "--time-scale", std::to_string(kTimeScale)},
        dir_, "onboard");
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
                     avs::v1::SearchMethod method = avs::v1::SEARCH_METHOD_INFORMED) {
    avs::v1::StartSearchRequest request;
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
  EXPECT_EQ(Start("cereal_box", &search, avs::v1::MAP_MODE_KNOWN).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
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

}  // namespace
}  // namespace avs::testing
