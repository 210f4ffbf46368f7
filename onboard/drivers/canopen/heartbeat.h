// Heartbeat producer and consumer timing (CiA 301 §7.2.8.3.2.2, objects 0x1017
// producer heartbeat time and 0x1016 consumer heartbeat time). Used by the
// drive master (producer for its own node, consumer per drive) and by the
// simulated drives (producer, consumer of the master).
//
// Time is an argument (monotonic or simulated nanoseconds): no clock is read.
// A consumer is armed by the first heartbeat it receives, as CiA 301
// specifies, and reports a timeout once per loss; the next heartbeat re-arms
// it. All methods are noexcept, allocation-free and RT-safe.
#pragma once

#include <chrono>

namespace avs::onboard::drivers::canopen {

class HeartbeatProducer {
 public:
  explicit HeartbeatProducer(std::chrono::nanoseconds period) : period_(period) {}

  // Restarts the schedule: the next Due() is true immediately.
  void Reset() noexcept { started_ = false; }
  // True when a heartbeat should be sent at `now` (the first call after Reset()
  // and then every period; a late call does not send a burst).
  bool Due(std::chrono::nanoseconds now) noexcept {
    if (period_.count() <= 0) return false;
    if (!started_ || now >= next_) {
      next_ = started_ && now < next_ + period_ ? next_ + period_ : now + period_;
      started_ = true;
      return true;
    }
    return false;
  }
  std::chrono::nanoseconds period() const noexcept { return period_; }

 private:
  std::chrono::nanoseconds period_;
  bool started_ = false;
  std::chrono::nanoseconds next_{0};
};

class HeartbeatConsumer {
 public:
  explicit HeartbeatConsumer(std::chrono::nanoseconds timeout) : timeout_(timeout) {}

  void Reset() noexcept {
    armed_ = false;
    ever_ = false;
  }
  void OnHeartbeat(std::chrono::nanoseconds now) noexcept {
    armed_ = true;
    ever_ = true;
    last_ = now;
  }
  // True exactly once when an armed consumer has heard nothing for longer than
  // the timeout; it is then disarmed until the next heartbeat.
  bool CheckTimeout(std::chrono::nanoseconds now) noexcept {
    if (!armed_ || timeout_.count() <= 0 || now - last_ <= timeout_) return false;
    armed_ = false;
    return true;
  }

  bool alive() const noexcept { return armed_; }
  bool ever_heard() const noexcept { return ever_; }
  std::chrono::nanoseconds last_heartbeat() const noexcept { return last_; }
  std::chrono::nanoseconds timeout() const noexcept { return timeout_; }

 private:
  std::chrono::nanoseconds timeout_;
  bool armed_ = false;
  bool ever_ = false;
  std::chrono::nanoseconds last_{0};
};

}  // namespace avs::onboard::drivers::canopen
