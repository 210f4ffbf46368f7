// Heartbeat producer and consumer timing (CiA 301 §7.2.8.3.2.2, objects 0x1017
// producer heartbeat time and 0x1016 consumer heartbeat time). Used by the
// drive master (producer for its own node, consumer per drive) and by the
// simulated drives (producer, consumer of the master).
//
// Time is an argument (monotonic or simulated nanoseconds): no clock is read.
// A consumer is armed by the first heartbeat it receives, as CiA 301
// specifies, and reports a timeout once per loss; the next heartbeat re-arms
// it. It also knows since when heartbeats have come without a gap beyond the
// timeout (SteadyFor: "the heartbeat is back, and has stayed back for a
// while", what an automatic fault reset waits for). All methods are noexcept,
// allocation-free and RT-safe.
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
    // A new run after a loss (reported or not yet checked for).
    if (!armed_ || now - last_ > timeout_) run_since_ = now;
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

  // True when heartbeats have come without a gap beyond the timeout from at
  // least `hold` before `now` until now, the last one within the timeout.
  // Always false with a timeout <= 0 (no supervision, no runs).
  bool SteadyFor(std::chrono::nanoseconds now, std::chrono::nanoseconds hold) const noexcept {
    return armed_ && timeout_.count() > 0 && now - last_ <= timeout_ && now - run_since_ >= hold;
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
  std::chrono::nanoseconds run_since_{0};  // first heartbeat of the current run
};

}  // namespace avs::onboard::drivers::canopen
