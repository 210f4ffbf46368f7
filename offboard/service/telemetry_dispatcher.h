// Telemetry off the RobotLink reader thread: one ordered queue and one worker
// thread per robot.
//
// The reader of a robot's stream must stay responsive: command acks, results and
// heartbeats arrive on the same stream as telemetry, and a command waits for its
// ack with a deadline. Feeding a world model (scan matching, place-map refresh)
// can take tens of milliseconds, and anything else holding the robot's model
// (a search copying its OctoMap) delays it further. So the reader only queues
// telemetry here; the robot's worker feeds the sink in arrival order.
//
// Nothing is dropped: when a robot's queue holds `capacity` messages, Dispatch
// blocks until the worker takes one, which holds the stream back through gRPC's
// flow control. One robot's slow model never delays another robot.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "avs/v1/telemetry.pb.h"

namespace avs::offboard::service {

class TelemetryDispatcher {
 public:
  using Sink = std::function<void(const std::string& robot_id, const avs::v1::Telemetry&)>;

  // `sink` is called on the robot's worker thread, one message at a time per robot,
  // in the order Dispatch received them.
  explicit TelemetryDispatcher(Sink sink, size_t capacity_per_robot = 4096);
  // Handles what is queued, then joins the workers.
  ~TelemetryDispatcher();
  TelemetryDispatcher(const TelemetryDispatcher&) = delete;
  TelemetryDispatcher& operator=(const TelemetryDispatcher&) = delete;

  // Queues one message for `robot_id`, blocking while that robot's queue is full.
  // After Shutdown() the message is handed to the sink on the caller's thread.
  void Dispatch(const std::string& robot_id, avs::v1::Telemetry telemetry);
  // Waits until every message queued before the call has been handled.
  void Flush();
  // Handles what is queued and stops the workers. Idempotent.
  void Shutdown();

  // Messages queued and not yet handled for `robot_id`.
  size_t Backlog(const std::string& robot_id) const;
  // Messages handled so far, over all robots.
  uint64_t handled() const;

 private:
  struct Lane {
    std::deque<avs::v1::Telemetry> queue;
    bool busy = false;  // the worker is inside the sink
    std::condition_variable wake;     // worker: something queued or stopping
    std::condition_variable drained;  // producers and Flush: room or idle
    std::thread worker;
  };
  void Work(const std::string& robot_id, Lane* lane);

  const Sink sink_;
  const size_t capacity_;
  mutable std::mutex mu_;
  std::map<std::string, std::unique_ptr<Lane>> lanes_;
  bool stopping_ = false;
  uint64_t handled_ = 0;
};

}  // namespace avs::offboard::service
