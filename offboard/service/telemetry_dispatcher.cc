#include "offboard/service/telemetry_dispatcher.h"

#include <utility>
#include <vector>

namespace avs::offboard::service {

TelemetryDispatcher::TelemetryDispatcher(Sink sink, size_t capacity_per_robot)
    : sink_(std::move(sink)), capacity_(capacity_per_robot < 1 ? 1 : capacity_per_robot) {}

TelemetryDispatcher::~TelemetryDispatcher() { Shutdown(); }

void TelemetryDispatcher::Dispatch(const std::string& robot_id, avs::v1::Telemetry telemetry) {
  std::unique_lock<std::mutex> lock(mu_);
  if (stopping_) {
    lock.unlock();
    if (sink_) sink_(robot_id, telemetry);
    return;
  }
  std::unique_ptr<Lane>& slot = lanes_[robot_id];
  if (slot == nullptr) {
    slot = std::make_unique<Lane>();
    Lane* lane = slot.get();
    lane->worker = std::thread([this, robot_id, lane] { Work(robot_id, lane); });
  }
  Lane* lane = slot.get();
  // Lanes are never erased before Shutdown, which waits for no producer, so `lane`
  // stays valid across the wait.
  lane->drained.wait(lock, [&] { return stopping_ || lane->queue.size() < capacity_; });
  if (stopping_) {
    // Shutting down while this waited: hand it over after the older ones, in order.
    lane->drained.wait(lock, [&] { return lane->queue.empty() && !lane->busy; });
    lock.unlock();
    if (sink_) sink_(robot_id, telemetry);
    return;
  }
  lane->queue.push_back(std::move(telemetry));
  lane->wake.notify_one();
}

void TelemetryDispatcher::Work(const std::string& robot_id, Lane* lane) {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    lane->wake.wait(lock, [&] { return stopping_ || !lane->queue.empty(); });
    if (lane->queue.empty()) return;  // stopping and drained
    avs::v1::Telemetry telemetry = std::move(lane->queue.front());
    lane->queue.pop_front();
    lane->busy = true;
    lane->drained.notify_all();
    lock.unlock();
    if (sink_) sink_(robot_id, telemetry);
    lock.lock();
    lane->busy = false;
    ++handled_;
    lane->drained.notify_all();
  }
}

void TelemetryDispatcher::Flush() {
  std::unique_lock<std::mutex> lock(mu_);
  for (auto& [id, lane] : lanes_) {
    Lane* l = lane.get();
    l->drained.wait(lock, [&] { return l->queue.empty() && !l->busy; });
  }
}

void TelemetryDispatcher::Shutdown() {
  std::vector<std::thread> workers;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_) return;
    stopping_ = true;
    for (auto& [id, lane] : lanes_) {
      lane->wake.notify_all();
      lane->drained.notify_all();
    }
  }
  // Workers drain their queues before they return (Work exits only when empty).
  for (auto& [id, lane] : lanes_) {
    if (lane->worker.joinable()) lane->worker.join();
  }
}

size_t TelemetryDispatcher::Backlog(const std::string& robot_id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = lanes_.find(robot_id);
  if (it == lanes_.end()) return 0;
  return it->second->queue.size() + (it->second->busy ? 1 : 0);
}

uint64_t TelemetryDispatcher::handled() const {
  std::lock_guard<std::mutex> lock(mu_);
  return handled_;
}

}  // namespace avs::offboard::service
