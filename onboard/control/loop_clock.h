// The robot's loop clock: the time base of the control loop, its hardware and
// everything they stamp (DESIGN.md §6 "Time": simulated; at a time scale × wall
// clock for the multi-process demo, issue 3 item 5).
//
// Loop time is CLOCK_MONOTONIC seconds at time scale 1 (so a clock made at any
// moment reads the same as ControlLoop::Now()); at scale X it runs X times as
// fast as the wall clock from the moment the clock was made. The robot clock
// (what message headers carry: CLOCK_REALTIME on a real robot, simulated time
// in simulation) is loop time plus a fixed offset taken at construction, so it
// starts at the wall-clock date and advances at the loop's rate.
//
// Durations that belong to the outside world (the server link: heartbeats,
// silence timeouts, command ages) stay wall-clock seconds; WallSeconds()
// converts a span of loop time into them.
//
// Thread-safety: immutable after construction; every method is RT-safe
// (no allocation, no locks) and may be called from any thread.
#pragma once

namespace avs::onboard::control {

class LoopClock {
 public:
  // `time_scale` loop seconds per wall second; values <= 0 or non-finite mean 1.
  explicit LoopClock(double time_scale = 1.0) noexcept;

  double Now() const noexcept { return LoopAt(MonotonicNow()); }
  double time_scale() const noexcept { return scale_; }

  // Loop time at monotonic wall time `wall_s`, and back.
  double LoopAt(double wall_s) const noexcept { return origin_s_ + scale_ * (wall_s - origin_s_); }
  double WallAt(double loop_s) const noexcept { return origin_s_ + (loop_s - origin_s_) / scale_; }
  // Wall seconds a span of loop time takes.
  double WallSeconds(double loop_span_s) const noexcept { return loop_span_s / scale_; }
  // Robot clock (seconds since the epoch) of a loop time.
  double RobotTime(double loop_s) const noexcept { return loop_s + robot_offset_s_; }

  // Sleeps until the loop clock reads `loop_s` (returns at once if it has).
  void SleepUntil(double loop_s) const noexcept;

  static double MonotonicNow() noexcept;
  static double RealtimeNow() noexcept;

 private:
  double scale_;
  double origin_s_;        // monotonic wall seconds at construction (= loop time then)
  double robot_offset_s_;  // robot clock minus loop time
};

}  // namespace avs::onboard::control
