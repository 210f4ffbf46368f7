#include "offboard/service/session_registry.h"

#include <gtest/gtest.h>

#include <thread>

namespace avs::offboard::service {
namespace {

avs::v1::Hello MakeHello(const std::string& id) {
  avs::v1::Hello hello;
  hello.set_robot_id(id);
  hello.mutable_stamp()->set_seconds(100);
  return hello;
}

TEST(SessionRegistryTest, SecondLiveConnectionIsAlreadyExistsAndReconnectResumes) {
  SessionRegistry registry;
  auto first = registry.Attach(MakeHello("r1"), {});
  ASSERT_TRUE(first.ok());
  EXPECT_FALSE(first->welcome.resumed());
  auto dup = registry.Attach(MakeHello("r1"), {});
  EXPECT_EQ(dup.status().code(), absl::StatusCode::kAlreadyExists);
  registry.Detach(*first->connection);
  EXPECT_FALSE(registry.IsConnected("r1"));
  auto again = registry.Attach(MakeHello("r1"), {});
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->welcome.resumed());
  EXPECT_EQ(again->welcome.session_id(), first->welcome.session_id());
  EXPECT_EQ(registry.GetRobot("r1")->connections(), 2u);
}

TEST(SessionRegistryTest, StaleConnectionCannotDetachTheNewOne) {
  SessionRegistry registry;
  auto first = registry.Attach(MakeHello("r1"), {});
  registry.Detach(*first->connection);
  auto second = registry.Attach(MakeHello("r1"), {});
  registry.Detach(*first->connection);  // late detach of the old stream
  EXPECT_TRUE(registry.IsConnected("r1"));
}

TEST(SessionRegistryTest, CommandWaitsForItsAck) {
  SessionRegistry registry;
  auto attached = registry.Attach(MakeHello("r1"), {});
  ASSERT_TRUE(attached.ok());
  std::thread robot([&] {
    auto message = attached->connection->outbox->Pop(std::chrono::steady_clock::now() + std::chrono::seconds(5));
    ASSERT_TRUE(message.has_value());
    ASSERT_TRUE(message->has_command());
    EXPECT_GT(message->command().header().stamp().seconds(), 99);  // stamped on the robot clock
    avs::v1::ConnectRequest ack;
    ack.mutable_command_ack()->set_command_id(message->command().id());
    ack.mutable_command_ack()->set_status(avs::v1::ACK_STATUS_ACCEPTED);
    registry.OnMessage(*attached->connection, ack, {});
  });
  avs::v1::Command stop;
  stop.mutable_stop();
  auto ack = registry.SendCommand("r1", stop, std::chrono::steady_clock::now() + std::chrono::seconds(5));
  robot.join();
  ASSERT_TRUE(ack.ok()) << ack.status();
  EXPECT_EQ(ack->status(), avs::v1::ACK_STATUS_ACCEPTED);
}

TEST(SessionRegistryTest, CommandResultsAreKeptAndAwaited) {
  SessionRegistry registry;
  auto attached = registry.Attach(MakeHello("r1"), {});
  ASSERT_TRUE(attached.ok());
  avs::v1::Command stop;
  stop.mutable_stop();
  auto id = registry.PostCommand("r1", stop);
  ASSERT_TRUE(id.ok());
  const auto soon = [] { return std::chrono::steady_clock::now() + std::chrono::milliseconds(50); };
  EXPECT_EQ(registry.WaitResult("r1", *id, soon()).status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_EQ(registry.WaitResult("nobody", *id, soon()).status().code(), absl::StatusCode::kNotFound);
  std::thread robot([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    avs::v1::ConnectRequest result;
    result.mutable_command_result()->set_command_id(*id);
    result.mutable_command_result()->set_outcome(avs::v1::COMMAND_OUTCOME_SUCCEEDED);
    registry.OnMessage(*attached->connection, result, {});
  });
  auto result = registry.WaitResult("r1", *id, std::chrono::steady_clock::now() + std::chrono::seconds(5));
  robot.join();
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->outcome(), avs::v1::COMMAND_OUTCOME_SUCCEEDED);
  // Still there for a second reader; only the newest kResultsKept are kept.
  EXPECT_TRUE(registry.WaitResult("r1", *id, soon()).ok());
  for (uint64_t k = 1; k <= SessionRegistry::kResultsKept; ++k) {
    avs::v1::ConnectRequest later;
    later.mutable_command_result()->set_command_id(*id + k);
    registry.OnMessage(*attached->connection, later, {});
  }
  EXPECT_FALSE(registry.WaitResult("r1", *id, soon()).ok());
  EXPECT_TRUE(registry.WaitResult("r1", *id + 1, soon()).ok());
}

TEST(SessionRegistryTest, CommandWithoutAckTimesOutAndUnknownRobotIsNotFound) {
  SessionRegistry registry;
  ASSERT_TRUE(registry.Attach(MakeHello("r1"), {}).ok());
  avs::v1::Command stop;
  stop.mutable_stop();
  auto ack = registry.SendCommand("r1", stop, std::chrono::steady_clock::now() + std::chrono::milliseconds(50));
  EXPECT_EQ(ack.status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_EQ(registry.SendCommand("nobody", stop, std::chrono::steady_clock::now()).status().code(),
            absl::StatusCode::kNotFound);
}

TEST(SessionRegistryTest, DisconnectFailsPendingCommand) {
  SessionRegistry registry;
  auto attached = registry.Attach(MakeHello("r1"), {});
  std::thread closer([&] {
    attached->connection->outbox->Pop(std::chrono::steady_clock::now() + std::chrono::seconds(5));
    registry.Detach(*attached->connection);
  });
  avs::v1::Command stop;
  stop.mutable_stop();
  auto ack = registry.SendCommand("r1", stop, std::chrono::steady_clock::now() + std::chrono::seconds(5));
  closer.join();
  EXPECT_EQ(ack.status().code(), absl::StatusCode::kUnavailable);
}

TEST(SessionRegistryTest, TelemetryCountsAndIgnoresResends) {
  SessionRegistry registry;
  auto attached = registry.Attach(MakeHello("r1"), {});
  int sunk = 0;
  registry.SetTelemetrySink([&](const std::string&, const avs::v1::Telemetry&) { ++sunk; });
  for (uint64_t seq : {1, 2, 2, 3, 1}) {
    avs::v1::ConnectRequest m;
    m.mutable_telemetry()->set_sequence(seq);
    m.mutable_telemetry()->mutable_odometry()->mutable_pose()->set_x(static_cast<double>(seq));
    registry.OnMessage(*attached->connection, m, {});
  }
  auto robot = registry.GetRobot("r1");
  EXPECT_EQ(robot->telemetry_received(), 3u);
  EXPECT_EQ(robot->last_sequence(), 3u);
  EXPECT_DOUBLE_EQ(robot->pose_odom().x(), 3.0);
  EXPECT_EQ(sunk, 3);
}

TEST(SessionRegistryTest, FullOutboxRejectsInsteadOfBlocking) {
  SessionRegistry registry(SessionOptions{.outbox_capacity = 2});
  ASSERT_TRUE(registry.Attach(MakeHello("r1"), {}).ok());
  avs::v1::Command stop;
  stop.mutable_stop();
  EXPECT_TRUE(registry.PostCommand("r1", stop).ok());
  EXPECT_TRUE(registry.PostCommand("r1", stop).ok());
  EXPECT_EQ(registry.PostCommand("r1", stop).status().code(), absl::StatusCode::kUnavailable);
}

}  // namespace
}  // namespace avs::offboard::service
