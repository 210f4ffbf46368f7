#include "onboard/perception/detector_worker.h"

#include <atomic>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "onboard/perception/perception_testing.h"
#include "onboard/perception/telemetry_proto.h"

namespace avs::onboard::perception {
namespace {

using ::testing::ElementsAre;

constexpr int64_t kSecond = 1000000000;

class WorkerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<std::unique_ptr<ObjectDetector>> d =
        ObjectDetector::Create(testing::SimModels({"cereal_box", "mug"}));
    ASSERT_TRUE(d.ok()) << d.status();
    detector_ = new std::shared_ptr<const ObjectDetector>(std::move(*d));
  }
  static void TearDownTestSuite() { delete detector_; }

  // A frame showing the cereal box's front 1.2 m ahead, camera at `X_map_optical`.
  static DetectionFrame CerealFrame(uint64_t view_id, int64_t stamp_ns, const Rigid3& X_map_optical = {}) {
    DetectionFrame f;
    f.view_id = view_id;
    f.stamp_ns = stamp_ns;
    f.intrinsics = testing::RgbIntrinsics();
    f.image = testing::Clutter({640, 480}, 11);
    f.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(4.0F));
    testing::PlaceFace(testing::FaceTexture("cereal_box", "front"), 0.19, 0.29, testing::FaceRotation(0.2),
                       {0.05, 0.0, 1.2}, f.intrinsics, &f.image, &f.depth);
    f.X_frame_optical = X_map_optical;
    f.labels = LabelSelection::Of({"cereal_box"});
    return f;
  }

  static std::shared_ptr<const ObjectDetector>* detector_;
};

std::shared_ptr<const ObjectDetector>* WorkerTest::detector_ = nullptr;

// Collects results; thread-safe.
struct Collector {
  std::mutex mutex;
  std::vector<DetectionResult> results;
  DetectorWorker::ResultCallback Callback() {
    return [this](DetectionResult r) {
      std::lock_guard<std::mutex> lock(mutex);
      results.push_back(std::move(r));
    };
  }
};

TEST_F(WorkerTest, DetectsOnItsThreadAndLocatesInTheFrame) {
  Collector collector;
  std::thread::id callback_thread;
  auto worker = DetectorWorker::Start(*detector_, {}, [&](DetectionResult r) {
    callback_thread = std::this_thread::get_id();
    collector.Callback()(std::move(r));
  });
  ASSERT_TRUE(worker.ok()) << worker.status();
  // Camera 1.4 m up at (2, 3), looking along map +y.
  const Rigid3 X_map_optical{cv::Matx33d(1, 0, 0, 0, 0, 1, 0, -1, 0), cv::Vec3d(2.0, 3.0, 1.4)};
  DetectionFrame frame = CerealFrame(42, 7 * kSecond, X_map_optical);
  frame.request_id = 9001;
  EXPECT_EQ((*worker)->Submit(std::move(frame)), SubmitOutcome::kQueued);
  ASSERT_TRUE((*worker)->WaitIdle(60.0));
  ASSERT_EQ(collector.results.size(), 1U);
  EXPECT_NE(callback_thread, std::this_thread::get_id());
  const DetectionResult& r = collector.results[0];
  ASSERT_TRUE(r.status.ok()) << r.status;
  EXPECT_EQ(r.view_id, 42U);
  EXPECT_EQ(r.request_id, 9001U) << "the submitter's tag comes back";
  EXPECT_EQ(r.stamp_ns, 7 * kSecond);
  EXPECT_EQ(r.frame_id, "map");
  EXPECT_GT(r.processing_s, 0.0);
  ASSERT_EQ(r.detections.size(), 1U);
  const Detection& d = r.detections[0];
  EXPECT_EQ(d.label, "cereal_box");
  ASSERT_TRUE(d.p_frame_m.has_value());
  // The box is 1.2 m ahead (map +y), 5 cm right (map +x), at camera height;
  // its centre 3.5 cm behind the face.
  EXPECT_NEAR((*d.p_frame_m)[0], 2.05 + 0.035 * std::sin(0.2), 0.03);
  EXPECT_NEAR((*d.p_frame_m)[1], 3.0 + 1.2 + 0.035 * std::cos(0.2), 0.03);
  EXPECT_NEAR((*d.p_frame_m)[2], 1.4, 0.03);

  // The wire message carries the same.
  const std::vector<avs::v1::Detection> msgs = DetectionsToProto(r);
  ASSERT_EQ(msgs.size(), 1U);
  EXPECT_EQ(msgs[0].label(), "cereal_box");
  EXPECT_EQ(msgs[0].view_id(), 42U);
  EXPECT_EQ(msgs[0].header().frame_id(), "map");
  EXPECT_EQ(msgs[0].header().stamp().seconds(), 7);
  EXPECT_EQ(msgs[0].inliers(), static_cast<uint32_t>(d.inliers));
  EXPECT_FLOAT_EQ(msgs[0].confidence(), d.confidence);
  EXPECT_DOUBLE_EQ(msgs[0].position().y(), (*d.p_frame_m)[1]);

  const DetectorWorkerStats stats = (*worker)->stats();
  EXPECT_EQ(stats.submitted, 1U);
  EXPECT_EQ(stats.processed, 1U);
  EXPECT_EQ(stats.detections, 1U);
  EXPECT_EQ(stats.dropped, 0U);
}

TEST_F(WorkerTest, AFullQueueDropsTheOldestFrames) {
  std::promise<void> entered;
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::atomic<bool> first{true};
  Collector collector;
  auto worker =
      DetectorWorker::Start(*detector_, {.queue_capacity = 2, .all_labels_min_period_s = 0.0}, [&](DetectionResult r) {
        if (first.exchange(false)) {
          entered.set_value();
          released.wait();  // hold the worker busy
        }
        collector.Callback()(std::move(r));
      });
  ASSERT_TRUE(worker.ok());
  DetectionFrame frame = CerealFrame(1, 0);
  EXPECT_EQ((*worker)->Submit(frame), SubmitOutcome::kQueued);
  entered.get_future().wait();  // frame 1 is being processed; the queue is empty
  std::vector<SubmitOutcome> outcomes;
  for (uint64_t id = 2; id <= 6; ++id) {
    frame.view_id = id;
    outcomes.push_back((*worker)->Submit(frame));
  }
  EXPECT_THAT(outcomes, ElementsAre(SubmitOutcome::kQueued, SubmitOutcome::kQueued, SubmitOutcome::kQueuedDroppedOldest,
                                    SubmitOutcome::kQueuedDroppedOldest, SubmitOutcome::kQueuedDroppedOldest));
  release.set_value();
  ASSERT_TRUE((*worker)->WaitIdle(60.0));
  std::vector<uint64_t> ids;
  for (const DetectionResult& r : collector.results) ids.push_back(r.view_id);
  EXPECT_THAT(ids, ElementsAre(1U, 5U, 6U));  // the newest two survived
  const DetectorWorkerStats stats = (*worker)->stats();
  EXPECT_EQ(stats.submitted, 6U);
  EXPECT_EQ(stats.dropped, 3U);
  EXPECT_EQ(stats.processed, 3U);
  EXPECT_EQ(stats.detections, 3U);
}

TEST_F(WorkerTest, AllLabelsFramesAreRateLimitedByStamp) {
  Collector collector;
  auto worker =
      DetectorWorker::Start(*detector_, {.queue_capacity = 8, .all_labels_min_period_s = 5.0}, collector.Callback());
  ASSERT_TRUE(worker.ok());
  auto all_at = [](int64_t stamp_ns) {
    DetectionFrame f = CerealFrame(0, stamp_ns);
    f.labels = LabelSelection::All();
    return f;
  };
  EXPECT_EQ((*worker)->Submit(all_at(10 * kSecond)), SubmitOutcome::kQueued);
  EXPECT_EQ((*worker)->Submit(all_at(12 * kSecond)), SubmitOutcome::kRateLimited);
  // Requested-label frames are never rate limited.
  EXPECT_EQ((*worker)->Submit(CerealFrame(3, 13 * kSecond)), SubmitOutcome::kQueued);
  EXPECT_EQ((*worker)->Submit(all_at(15 * kSecond)), SubmitOutcome::kQueued);
  EXPECT_EQ((*worker)->Submit(all_at(19 * kSecond)), SubmitOutcome::kRateLimited);
  ASSERT_TRUE((*worker)->WaitIdle(60.0));
  EXPECT_EQ(collector.results.size(), 3U);
  EXPECT_EQ((*worker)->stats().rate_limited, 2U);
  // All-labels mode found the box among every label of the library.
  ASSERT_TRUE(collector.results[0].status.ok());
  ASSERT_EQ(collector.results[0].detections.size(), 1U);
  EXPECT_EQ(collector.results[0].detections[0].label, "cereal_box");
  EXPECT_EQ(collector.results[0].stats.labels_searched, 2);
}

TEST_F(WorkerTest, BadFramesBecomeFailedResults) {
  Collector collector;
  auto worker = DetectorWorker::Start(*detector_, {.queue_capacity = 8}, collector.Callback());
  ASSERT_TRUE(worker.ok());
  DetectionFrame empty = CerealFrame(1, 0);
  empty.image = cv::Mat();
  DetectionFrame bad_pose = CerealFrame(2, 0);
  bad_pose.X_frame_optical.R = cv::Matx33d(2, 0, 0, 0, 1, 0, 0, 0, 1);
  DetectionFrame unknown = CerealFrame(3, 0);
  unknown.labels = LabelSelection::Of({"unicorn"});
  (*worker)->Submit(empty);
  (*worker)->Submit(bad_pose);
  (*worker)->Submit(unknown);
  (*worker)->Submit(CerealFrame(4, 0));
  ASSERT_TRUE((*worker)->WaitIdle(60.0));
  ASSERT_EQ(collector.results.size(), 4U);
  EXPECT_EQ(collector.results[0].status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(collector.results[1].status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(collector.results[2].status.code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(collector.results[3].status.ok());
  EXPECT_EQ(collector.results[3].detections.size(), 1U);
  EXPECT_TRUE(DetectionsToProto(collector.results[0]).empty());
  EXPECT_EQ((*worker)->stats().failed, 3U);
  EXPECT_EQ((*worker)->stats().processed, 4U);
}

TEST_F(WorkerTest, StopDiscardsWaitingFramesAndRefusesNewOnes) {
  std::promise<void> entered;
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::atomic<bool> first{true};
  std::atomic<int> delivered{0};
  auto worker = DetectorWorker::Start(*detector_, {.queue_capacity = 4}, [&](DetectionResult) {
    if (first.exchange(false)) {
      entered.set_value();
      released.wait();
    }
    ++delivered;
  });
  ASSERT_TRUE(worker.ok());
  (*worker)->Submit(CerealFrame(1, 0));
  entered.get_future().wait();
  (*worker)->Submit(CerealFrame(2, 0));
  (*worker)->Submit(CerealFrame(3, 0));
  std::thread stopper([&] { (*worker)->Stop(); });
  // Stop waits for the frame in progress; let it finish.
  while ((*worker)->Submit(CerealFrame(9, 0)) != SubmitOutcome::kStopped) std::this_thread::yield();
  release.set_value();
  stopper.join();
  (*worker)->Stop();  // idempotent
  EXPECT_EQ(delivered.load(), 1);
  const DetectorWorkerStats stats = (*worker)->stats();
  EXPECT_EQ(stats.processed, 1U);
  EXPECT_GE(stats.dropped, 2U);  // frames 2 and 3 (and any 9 queued before Stop)
  EXPECT_GE(stats.rejected_stopped, 1U);
  EXPECT_EQ((*worker)->Submit(CerealFrame(10, 0)), SubmitOutcome::kStopped);
}

TEST_F(WorkerTest, StartRejectsBadArguments) {
  auto noop = [](DetectionResult) {};
  EXPECT_FALSE(DetectorWorker::Start(nullptr, {}, noop).ok());
  EXPECT_FALSE(DetectorWorker::Start(*detector_, {}, nullptr).ok());
  EXPECT_FALSE(DetectorWorker::Start(*detector_, {.queue_capacity = 0}, noop).ok());
  EXPECT_FALSE(DetectorWorker::Start(*detector_, {.queue_capacity = 2, .all_labels_min_period_s = -1}, noop).ok());
}

TEST(TelemetryProtoTest, AppearanceAndImageMessages) {
  AppearanceDescriptor d{};
  for (size_t i = 0; i < d.size(); ++i) d[i] = static_cast<float>(i) / 64.0F;
  avs::v1::Pose2D pose;
  pose.set_x(1.5);
  pose.set_yaw(0.25);
  const avs::v1::AppearanceDescriptor msg = AppearanceToProto(d, 3 * kSecond + 250000000, pose);
  EXPECT_EQ(msg.kind(), "hsv_grad_hist_v1");
  ASSERT_EQ(msg.values_size(), 64);
  EXPECT_FLOAT_EQ(msg.values(63), 63.0F / 64.0F);
  EXPECT_EQ(msg.header().stamp().seconds(), 3);
  EXPECT_EQ(msg.header().stamp().nanos(), 250000000);
  EXPECT_EQ(msg.header().frame_id(), "camera_optical");
  EXPECT_DOUBLE_EQ(msg.robot_pose_odom().x(), 1.5);

  const avs::v1::Image image = ImageToProto({5 * kSecond, 320, 240, "jpegbytes"}, 0.5, -0.2);
  EXPECT_EQ(image.width(), 320U);
  EXPECT_EQ(image.height(), 240U);
  EXPECT_EQ(image.jpeg(), "jpegbytes");
  EXPECT_DOUBLE_EQ(image.pan_rad(), 0.5);
  EXPECT_DOUBLE_EQ(image.tilt_rad(), -0.2);
  EXPECT_EQ(image.header().stamp().seconds(), 5);
}

}  // namespace
}  // namespace avs::onboard::perception
