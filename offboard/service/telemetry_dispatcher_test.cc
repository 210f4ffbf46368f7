#include "offboard/service/telemetry_dispatcher.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <future>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace avs::offboard::service {
namespace {

avs::v1::Telemetry WithSequence(uint64_t sequence) {
  avs::v1::Telemetry t;
  t.set_sequence(sequence);
  return t;
}

// A sink that records what it saw and can be held closed, like a world model
// whose lock a search holds.
class GatedSink {
 public:
  void operator()(const std::string& robot_id, const avs::v1::Telemetry& t) {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return open_.count(robot_id) == 0 || open_[robot_id]; });
    seen_[robot_id].push_back(t.sequence());
  }
  void Close(const std::string& robot_id) {
    std::lock_guard<std::mutex> lock(mu_);
    open_[robot_id] = false;
  }
  void Open(const std::string& robot_id) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      open_[robot_id] = true;
    }
    cv_.notify_all();
  }
  std::vector<uint64_t> Seen(const std::string& robot_id) {
    std::lock_guard<std::mutex> lock(mu_);
    return seen_[robot_id];
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::string, bool> open_;
  std::map<std::string, std::vector<uint64_t>> seen_;
};

TEST(TelemetryDispatcherTest, EveryMessageReachesTheSinkInOrder) {
  GatedSink sink;
  TelemetryDispatcher dispatcher([&](const std::string& id, const avs::v1::Telemetry& t) { sink(id, t); }, 8);
  for (uint64_t i = 1; i <= 500; ++i) dispatcher.Dispatch("r1", WithSequence(i));
  dispatcher.Flush();
  std::vector<uint64_t> expected;
  for (uint64_t i = 1; i <= 500; ++i) expected.push_back(i);
  EXPECT_EQ(sink.Seen("r1"), expected);
  EXPECT_EQ(dispatcher.handled(), 500u);
  EXPECT_EQ(dispatcher.Backlog("r1"), 0u);
}

TEST(TelemetryDispatcherTest, ABlockedSinkDoesNotBlockTheReaderUntilTheQueueIsFull) {
  GatedSink sink;
  sink.Close("r1");
  TelemetryDispatcher dispatcher([&](const std::string& id, const avs::v1::Telemetry& t) { sink(id, t); }, 4);
  // One message in the sink (held) plus four queued: the reader returns at once.
  for (uint64_t i = 1; i <= 5; ++i) dispatcher.Dispatch("r1", WithSequence(i));
  EXPECT_EQ(dispatcher.Backlog("r1"), 5u);
  // The sixth waits for room: backpressure, not a drop.
  std::future<void> sixth = std::async(std::launch::async, [&] { dispatcher.Dispatch("r1", WithSequence(6)); });
  EXPECT_EQ(sixth.wait_for(std::chrono::milliseconds(100)), std::future_status::timeout);
  sink.Open("r1");
  sixth.get();
  dispatcher.Flush();
  EXPECT_EQ(sink.Seen("r1"), (std::vector<uint64_t>{1, 2, 3, 4, 5, 6}));
}

TEST(TelemetryDispatcherTest, OneRobotsSlowSinkDoesNotDelayAnother) {
  GatedSink sink;
  sink.Close("slow");
  TelemetryDispatcher dispatcher([&](const std::string& id, const avs::v1::Telemetry& t) { sink(id, t); }, 2);
  for (uint64_t i = 1; i <= 3; ++i) dispatcher.Dispatch("slow", WithSequence(i));
  for (uint64_t i = 1; i <= 100; ++i) dispatcher.Dispatch("fast", WithSequence(i));
  // "fast" is handled completely while "slow" is still held.
  for (int spin = 0; spin < 2000 && sink.Seen("fast").size() < 100; ++spin) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(sink.Seen("fast").size(), 100u);
  EXPECT_TRUE(sink.Seen("slow").empty());
  sink.Open("slow");
  dispatcher.Flush();
  EXPECT_EQ(sink.Seen("slow"), (std::vector<uint64_t>{1, 2, 3}));
}

TEST(TelemetryDispatcherTest, ShutdownHandlesWhatIsQueuedAndLaterMessagesInline) {
  std::atomic<int> handled{0};
  std::vector<uint64_t> order;
  std::mutex mu;
  TelemetryDispatcher dispatcher(
      [&](const std::string&, const avs::v1::Telemetry& t) {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        std::lock_guard<std::mutex> lock(mu);
        order.push_back(t.sequence());
        handled++;
      },
      64);
  for (uint64_t i = 1; i <= 50; ++i) dispatcher.Dispatch("r1", WithSequence(i));
  dispatcher.Shutdown();
  EXPECT_EQ(handled.load(), 50);
  dispatcher.Dispatch("r1", WithSequence(51));
  EXPECT_EQ(handled.load(), 51);
  std::vector<uint64_t> expected;
  for (uint64_t i = 1; i <= 51; ++i) expected.push_back(i);
  EXPECT_EQ(order, expected);
  dispatcher.Shutdown();  // idempotent
}

TEST(TelemetryDispatcherTest, AProducerWaitingForRoomAtShutdownIsHandledAfterTheOlderOnes) {
  GatedSink sink;
  sink.Close("r1");
  TelemetryDispatcher dispatcher([&](const std::string& id, const avs::v1::Telemetry& t) { sink(id, t); }, 1);
  dispatcher.Dispatch("r1", WithSequence(1));  // in the sink
  dispatcher.Dispatch("r1", WithSequence(2));  // queued
  std::future<void> third = std::async(std::launch::async, [&] { dispatcher.Dispatch("r1", WithSequence(3)); });
  EXPECT_EQ(third.wait_for(std::chrono::milliseconds(50)), std::future_status::timeout);
  std::future<void> stop = std::async(std::launch::async, [&] { dispatcher.Shutdown(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  sink.Open("r1");
  stop.get();
  third.get();
  EXPECT_EQ(sink.Seen("r1"), (std::vector<uint64_t>{1, 2, 3}));
}

}  // namespace
}  // namespace avs::offboard::service
