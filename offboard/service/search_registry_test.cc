#include "offboard/service/search_registry.h"

#include <gtest/gtest.h>

namespace avs::offboard::service {
namespace {

google::protobuf::Timestamp At(int64_t s) {
  google::protobuf::Timestamp t;
  t.set_seconds(s);
  return t;
}

avs::v1::StartSearchRequest Request(const std::string& robot, double timeout_s = 0) {
  avs::v1::StartSearchRequest r;
  r.set_robot_id(robot);
  r.set_target_label("cereal_box");
  r.set_timeout_s(timeout_s);
  return r;
}

TEST(SearchRegistryTest, OneRunningSearchPerRobot) {
  SearchRegistry registry;
  auto s = registry.Start(Request("r1"), At(0));
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->state(), avs::v1::SEARCH_STATE_RUNNING);
  EXPECT_EQ(s->method(), avs::v1::SEARCH_METHOD_INFORMED);
  EXPECT_EQ(registry.Start(Request("r1"), At(1)).status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_TRUE(registry.Start(Request("r2"), At(1)).ok());
  ASSERT_TRUE(registry.Cancel(s->search_id(), At(2)).ok());
  EXPECT_TRUE(registry.Start(Request("r1"), At(3)).ok());
}

TEST(SearchRegistryTest, WatchReplaysHistoryAndEnds) {
  SearchRegistry registry;
  auto s = registry.Start(Request("r1"), At(0));
  avs::v1::SearchEvent decision;
  decision.mutable_decision()->set_trigger("start");
  ASSERT_TRUE(registry.Append(s->search_id(), decision, At(1)).ok());
  auto batch = registry.Wait(s->search_id(), 1, std::chrono::steady_clock::now());
  ASSERT_TRUE(batch.ok());
  ASSERT_EQ(batch->events.size(), 2u);
  EXPECT_FALSE(batch->ended);
  EXPECT_EQ(batch->events[1].sequence(), 2u);
  EXPECT_EQ(registry.Get(s->search_id())->decisions(), 1u);

  ASSERT_TRUE(registry.Finish(s->search_id(), avs::v1::SEARCH_STATE_FOUND, At(5)).ok());
  batch = registry.Wait(s->search_id(), 3, std::chrono::steady_clock::now());
  ASSERT_EQ(batch->events.size(), 1u);
  EXPECT_EQ(batch->events[0].state(), avs::v1::SEARCH_STATE_FOUND);
  EXPECT_TRUE(batch->ended);
  EXPECT_FALSE(registry.Append(s->search_id(), decision, At(6)).ok());
  // Cancelling an ended search changes nothing.
  EXPECT_EQ(registry.Cancel(s->search_id(), At(7))->state(), avs::v1::SEARCH_STATE_FOUND);
}

TEST(SearchRegistryTest, TimeoutsExpire) {
  SearchRegistry registry;
  auto s = registry.Start(Request("r1", 10), At(0));
  EXPECT_TRUE(registry.ExpireTimeouts(At(9)).empty());
  EXPECT_EQ(registry.ExpireTimeouts(At(10)).size(), 1u);
  EXPECT_EQ(registry.Get(s->search_id())->state(), avs::v1::SEARCH_STATE_TIMED_OUT);
}

TEST(SearchRegistryTest, ProgressIsRecordedUntilTheEndAndTheFindStays) {
  SearchRegistry registry;
  auto s = registry.Start(Request("r1"), At(0));
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(registry.SetProgress(s->search_id(), 12.5, 3, 7).ok());
  auto got = registry.Get(s->search_id());
  EXPECT_DOUBLE_EQ(got->trajectory_m(), 12.5);
  EXPECT_EQ(got->views(), 3u);
  EXPECT_EQ(got->decisions(), 7u);
  ASSERT_TRUE(registry.Finish(s->search_id(), avs::v1::SEARCH_STATE_FOUND, At(5)).ok());
  avs::v1::Detection found;
  found.set_label("cereal_box");
  ASSERT_TRUE(registry.SetProgress(s->search_id(), 99, 9, 9, &found).ok());
  got = registry.Get(s->search_id());
  EXPECT_DOUBLE_EQ(got->trajectory_m(), 12.5) << "figures freeze when the search ends";
  EXPECT_EQ(got->found().label(), "cereal_box");
  EXPECT_EQ(registry.SetProgress("search-99", 0, 0, 0).code(), absl::StatusCode::kNotFound);
}

TEST(SearchRegistryTest, UnknownIdIsNotFound) {
  SearchRegistry registry;
  EXPECT_EQ(registry.Get("nope").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(registry.Cancel("nope", At(0)).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(registry.Wait("nope", 1, std::chrono::steady_clock::now()).status().code(),
            absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace avs::offboard::service
