#include "onboard/control/loop_clock.h"

#include <time.h>

#include <cerrno>
#include <cmath>

namespace avs::onboard::control {
namespace {

double Seconds(const timespec& ts) { return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9; }

}  // namespace

LoopClock::LoopClock(double time_scale) noexcept
    : scale_(std::isfinite(time_scale) && time_scale > 0 ? time_scale : 1.0),
      origin_s_(MonotonicNow()),
      robot_offset_s_(RealtimeNow() - origin_s_) {}

double LoopClock::MonotonicNow() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return Seconds(ts);
}

double LoopClock::RealtimeNow() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return Seconds(ts);
}

void LoopClock::SleepUntil(double loop_s) const noexcept {
  const double wall = WallAt(loop_s);
  if (!(wall > MonotonicNow())) return;
  timespec until{};
  until.tv_sec = static_cast<time_t>(std::floor(wall));
  until.tv_nsec = static_cast<long>((wall - std::floor(wall)) * 1e9);
  if (until.tv_nsec >= 1000000000L) {
    until.tv_nsec -= 1000000000L;
    ++until.tv_sec;
  }
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &until, nullptr) == EINTR) {
  }
}

}  // namespace avs::onboard::control
