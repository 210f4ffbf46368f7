// Outcomes of processed views (PROCESSVIEW), handed from the perception thread
// to the link by command id: the perception Put()s a view's detections, or why
// it failed, before it tells the control loop the view is done, so when the
// loop's CommandDone reaches the link they are there to Take() into the
// CommandResult.
//
// Bounded: at most `capacity` views are held; the oldest entry goes first (a
// preempted view's detections are never taken). Thread-safe (a mutex; both
// sides are non-RT threads).
#pragma once

#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "avs/v1/telemetry.pb.h"

namespace avs::onboard::link {

struct ViewOutcome {
  std::vector<avs::v1::Detection> detections;  // what the detector found (possibly nothing)
  std::string error;                            // why the view failed; empty when it was processed
};

class ViewResults {
 public:
  explicit ViewResults(size_t capacity = 16) : capacity_(capacity < 1 ? 1 : capacity) {}

  void Put(uint64_t command_id, ViewOutcome outcome) {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (it->first == command_id) {
        entries_.erase(it);
        break;
      }
    }
    entries_.emplace_back(command_id, std::move(outcome));
    while (entries_.size() > capacity_) entries_.pop_front();
  }

  // The outcome of `command_id` (removed), or nullopt if none was put.
  std::optional<ViewOutcome> Take(uint64_t command_id) {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (it->first == command_id) {
        ViewOutcome out = std::move(it->second);
        entries_.erase(it);
        return out;
      }
    }
    return std::nullopt;
  }

  size_t size() const {
    std::lock_guard<std::mutex> lock(mu_);
    return entries_.size();
  }

 private:
  const size_t capacity_;
  mutable std::mutex mu_;
  std::deque<std::pair<uint64_t, ViewOutcome>> entries_;
};

}  // namespace avs::onboard::link
