// The detector's own thread (DESIGN.md §5: perception runs off the RT thread;
// §1: "detector thread (OpenCV)"). Camera code Submit()s frames — image, depth,
// intrinsics, camera pose at capture time, labels — into a bounded queue; one
// worker thread runs ObjectDetector::Detect on each and hands the result,
// with positions transformed into the frame's world frame (map or odom), to a
// callback.
//
// Queue policy: Submit never blocks on detection. When the queue is full the
// OLDEST waiting frame is dropped (a fresh view is worth more than a stale one)
// and counted. "All labels" frames (the low-rate landmark mode) are accepted at
// most once per all_labels_min_period_s of frame stamps (robot or simulated
// time, never the wall clock); the others are refused and counted. A stamp
// earlier than the last accepted one (a replay restarted) resets the limit.
//
// Threading: Submit, stats and Stop may be called from any non-RT thread
// (they take a mutex, so never from the control loop: hand frames over with an
// SPSC queue there). The callback runs on the worker thread, one result at a
// time, in submission order; it must not call Stop or destroy the worker.
// Frames are held by value: cv::Mat shares pixels, so a camera that reuses its
// buffer must submit a clone.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "onboard/perception/camera_geometry.h"
#include "onboard/perception/object_detector.h"
#include "opencv2/core.hpp"

namespace avs::onboard::perception {

struct DetectionFrame {
  uint64_t view_id = 0;  // ProcessView.view_id, 0 for opportunistic frames
  uint64_t request_id = 0;  // the submitter's own tag (e.g. the command id), echoed in the result
  int64_t stamp_ns = 0;  // capture time (robot clock)
  cv::Mat image;         // CV_8UC3 BGR or CV_8UC1
  cv::Mat depth;         // optional, registered to `image` (object_detector.h)
  CameraIntrinsics intrinsics;
  // Camera pose at capture time in `frame_id` (e.g. robot pose ∘ pan-tilt).
  Rigid3 X_frame_optical;
  std::string frame_id = "map";
  LabelSelection labels;
};

struct DetectionResult {
  uint64_t view_id = 0;
  uint64_t request_id = 0;
  int64_t stamp_ns = 0;
  std::string frame_id;
  // OK, or why the frame could not be processed (bad image, unknown label,
  // invalid pose); `detections` is then empty.
  absl::Status status;
  std::vector<Detection> detections;  // p_frame_m set for every detection
  DetectStats stats;
  double processing_s = 0.0;  // wall time spent in Detect (monitoring only)
};

struct DetectorWorkerOptions {
  int queue_capacity = 2;                // frames waiting, >= 1
  double all_labels_min_period_s = 5.0;  // >= 0; 0 = no limit
  absl::Status Validate() const;
};

struct DetectorWorkerStats {
  uint64_t submitted = 0;         // every Submit call
  uint64_t processed = 0;         // results delivered (including failed frames)
  uint64_t failed = 0;            // results with a non-OK status
  uint64_t dropped = 0;           // oldest frames pushed out of a full queue, or discarded by Stop
  uint64_t rate_limited = 0;      // "all labels" frames refused by the rate limit
  uint64_t rejected_stopped = 0;  // submitted after Stop
  uint64_t detections = 0;        // total detections delivered
};

enum class SubmitOutcome : uint8_t {
  kQueued,
  kQueuedDroppedOldest,  // queued; the oldest waiting frame was dropped
  kRateLimited,          // an "all labels" frame inside the rate limit: not queued
  kStopped,              // the worker is stopped: not queued
};

class DetectorWorker {
 public:
  using ResultCallback = std::function<void(DetectionResult)>;

  // Starts the thread. InvalidArgument for invalid options, a null detector
  // or an empty callback.
  static absl::StatusOr<std::unique_ptr<DetectorWorker>> Start(std::shared_ptr<const ObjectDetector> detector,
                                                               const DetectorWorkerOptions& options,
                                                               ResultCallback on_result);
  // Stops (see Stop) and joins.
  ~DetectorWorker();
  DetectorWorker(const DetectorWorker&) = delete;
  DetectorWorker& operator=(const DetectorWorker&) = delete;

  SubmitOutcome Submit(DetectionFrame frame);
  // Blocks until the queue is empty and no frame is being processed, or
  // `timeout_s` of wall time passes; true if idle.
  bool WaitIdle(double timeout_s);
  // Lets the frame in progress finish, discards waiting frames (counted as
  // dropped) and joins the thread. Idempotent.
  void Stop();
  DetectorWorkerStats stats() const;

 private:
  DetectorWorker(std::shared_ptr<const ObjectDetector> detector, const DetectorWorkerOptions& options,
                 ResultCallback on_result);
  void Run();
  DetectionResult Process(const DetectionFrame& frame) const;

  const std::shared_ptr<const ObjectDetector> detector_;
  const DetectorWorkerOptions options_;
  const ResultCallback on_result_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;  // a frame arrived, or stop
  std::condition_variable idle_;  // the queue drained
  std::deque<DetectionFrame> queue_;
  bool busy_ = false;
  bool stopping_ = false;
  std::optional<int64_t> last_all_labels_stamp_ns_;
  DetectorWorkerStats stats_;
  std::mutex join_mutex_;  // Stop() from two threads joins once
  std::thread thread_;
};

}  // namespace avs::onboard::perception
