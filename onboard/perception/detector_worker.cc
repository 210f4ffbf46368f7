#include "onboard/perception/detector_worker.h"

#include <chrono>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"

namespace avs::onboard::perception {

absl::Status DetectorWorkerOptions::Validate() const {
  if (queue_capacity < 1 || queue_capacity > 1024) {
    return absl::InvalidArgumentError(absl::StrCat("queue_capacity must be in [1, 1024], got ", queue_capacity));
  }
  if (!std::isfinite(all_labels_min_period_s) || all_labels_min_period_s < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("all_labels_min_period_s must be finite and >= 0, got ", all_labels_min_period_s));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<DetectorWorker>> DetectorWorker::Start(std::shared_ptr<const ObjectDetector> detector,
                                                                      const DetectorWorkerOptions& options,
                                                                      ResultCallback on_result) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (!detector) return absl::InvalidArgumentError("detector worker needs a detector");
  if (!on_result) return absl::InvalidArgumentError("detector worker needs a result callback");
  std::unique_ptr<DetectorWorker> worker(new DetectorWorker(std::move(detector), options, std::move(on_result)));
  worker->thread_ = std::thread([w = worker.get()] { w->Run(); });
  return worker;
}

DetectorWorker::DetectorWorker(std::shared_ptr<const ObjectDetector> detector, const DetectorWorkerOptions& options,
                               ResultCallback on_result)
    : detector_(std::move(detector)), options_(options), on_result_(std::move(on_result)) {}

DetectorWorker::~DetectorWorker() { Stop(); }

SubmitOutcome DetectorWorker::Submit(DetectionFrame frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.submitted;
  if (stopping_) {
    ++stats_.rejected_stopped;
    return SubmitOutcome::kStopped;
  }
  if (frame.labels.all && options_.all_labels_min_period_s > 0.0) {
    const int64_t period_ns = static_cast<int64_t>(std::llround(options_.all_labels_min_period_s * 1e9));
    if (last_all_labels_stamp_ns_ && frame.stamp_ns >= *last_all_labels_stamp_ns_ &&
        frame.stamp_ns - *last_all_labels_stamp_ns_ < period_ns) {
      ++stats_.rate_limited;
      return SubmitOutcome::kRateLimited;
    }
    last_all_labels_stamp_ns_ = frame.stamp_ns;
  }
  SubmitOutcome outcome = SubmitOutcome::kQueued;
  if (static_cast<int>(queue_.size()) >= options_.queue_capacity) {
    queue_.pop_front();
    ++stats_.dropped;
    outcome = SubmitOutcome::kQueuedDroppedOldest;
  }
  queue_.push_back(std::move(frame));
  wake_.notify_one();
  return outcome;
}

bool DetectorWorker::WaitIdle(double timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  return idle_.wait_for(lock, std::chrono::duration<double>(timeout_s), [this] { return queue_.empty() && !busy_; });
}

void DetectorWorker::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!stopping_) {
      stopping_ = true;
      stats_.dropped += queue_.size();
      queue_.clear();
    }
    wake_.notify_all();
  }
  std::lock_guard<std::mutex> join_lock(join_mutex_);
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

DetectorWorkerStats DetectorWorker::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

DetectionResult DetectorWorker::Process(const DetectionFrame& frame) const {
  DetectionResult result;
  result.view_id = frame.view_id;
  result.request_id = frame.request_id;
  result.stamp_ns = frame.stamp_ns;
  result.frame_id = frame.frame_id;
  const auto start = std::chrono::steady_clock::now();
  if (absl::Status s = ValidateRigid(frame.X_frame_optical); !s.ok()) {
    result.status = absl::InvalidArgumentError(absl::StrCat("camera pose: ", s.message()));
    return result;
  }
  absl::StatusOr<std::vector<Detection>> detections =
      detector_->Detect(frame.image, frame.depth, frame.intrinsics, frame.labels, &result.stats);
  result.processing_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!detections.ok()) {
    result.status = detections.status();
    return result;
  }
  result.detections = *std::move(detections);
  LocateInFrame(frame.X_frame_optical, &result.detections);
  return result;
}

void DetectorWorker::Run() {
  for (;;) {
    DetectionFrame frame;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (stopping_) break;
      frame = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
    }
    DetectionResult result = Process(frame);
    const bool failed = !result.status.ok();
    const size_t count = result.detections.size();
    on_result_(std::move(result));
    {
      std::lock_guard<std::mutex> lock(mutex_);
      busy_ = false;
      ++stats_.processed;
      if (failed) ++stats_.failed;
      stats_.detections += count;
      if (queue_.empty()) idle_.notify_all();
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  busy_ = false;
  idle_.notify_all();
}

}  // namespace avs::onboard::perception
