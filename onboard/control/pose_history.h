// The control loop's recent odometry, for sensor threads that need the robot's
// pose in odom at the time of a measurement (a camera frame's sensor pose, a
// depth cloud's origin) without asking the RT thread.
//
// A fixed ring of the last kCapacity (stamp, pose) samples (2.56 s at 100 Hz).
// One writer — the control loop, once per cycle — and any number of readers.
// Each slot is a seqlock: Push() is wait-free, allocation-free and takes no
// lock (RT-safe); a reader retries a slot the writer is overwriting, so it
// never sees a torn pose. Stamps must not decrease (loop time).
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <optional>

#include "onboard/control/control_types.h"

namespace avs::onboard::control {

class PoseHistory {
 public:
  static constexpr int kCapacity = 256;

  struct Sample {
    double stamp_s = 0;
    Pose2 pose;
  };

  // Writer (one thread). RT-safe.
  void Push(double stamp_s, const Pose2& pose) noexcept {
    const uint64_t n = written_.load(std::memory_order_relaxed);
    Slot& s = slots_[n % kCapacity];
    const uint64_t seq = s.seq.load(std::memory_order_relaxed);
    s.seq.store(seq + 1, std::memory_order_relaxed);  // odd: being written
    std::atomic_thread_fence(std::memory_order_release);
    s.t.store(stamp_s, std::memory_order_relaxed);
    s.x.store(pose.x, std::memory_order_relaxed);
    s.y.store(pose.y, std::memory_order_relaxed);
    s.yaw.store(pose.yaw, std::memory_order_relaxed);
    s.seq.store(seq + 2, std::memory_order_release);
    written_.store(n + 1, std::memory_order_release);
  }

  // The newest sample, if any.
  std::optional<Sample> Latest() const noexcept {
    const uint64_t n = written_.load(std::memory_order_acquire);
    if (n == 0) return std::nullopt;
    return Read(n - 1);
  }

  // The pose at `stamp_s`: interpolated between the samples around it; the
  // newest one if `stamp_s` is at most `max_ahead_s` past it (a sensor thread
  // may stamp a frame a cycle before the loop has recorded that cycle's pose);
  // nullopt if the stamp is older than the ring or further ahead.
  std::optional<Pose2> At(double stamp_s, double max_ahead_s = 0.1) const noexcept {
    const uint64_t n = written_.load(std::memory_order_acquire);
    if (n == 0) return std::nullopt;
    std::optional<Sample> newer = Read(n - 1);
    if (!newer) return std::nullopt;
    if (stamp_s >= newer->stamp_s) {
      if (stamp_s - newer->stamp_s > max_ahead_s) return std::nullopt;
      return newer->pose;
    }
    const uint64_t oldest = n > kCapacity ? n - kCapacity + 1 : 0;  // the slot after the one being rewritten
    for (uint64_t i = n - 1; i-- > oldest;) {
      std::optional<Sample> older = Read(i);
      if (!older) return std::nullopt;  // overwritten while we looked: too old
      if (older->stamp_s <= stamp_s) return Interpolate(*older, *newer, stamp_s);
      newer = older;
    }
    return std::nullopt;
  }

 private:
  struct Slot {
    std::atomic<uint64_t> seq{0};
    std::atomic<double> t{0}, x{0}, y{0}, yaw{0};
  };

  // Sample number `i` (0-based), or nullopt if its slot no longer holds it.
  std::optional<Sample> Read(uint64_t i) const noexcept {
    const Slot& s = slots_[i % kCapacity];
    for (int attempt = 0; attempt < 64; ++attempt) {
      const uint64_t before = s.seq.load(std::memory_order_acquire);
      if (before & 1) continue;
      Sample out;
      out.stamp_s = s.t.load(std::memory_order_relaxed);
      out.pose = {s.x.load(std::memory_order_relaxed), s.y.load(std::memory_order_relaxed),
                  s.yaw.load(std::memory_order_relaxed)};
      std::atomic_thread_fence(std::memory_order_acquire);
      if (s.seq.load(std::memory_order_relaxed) != before) continue;
      // Each write adds 2 to the slot's sequence: the slot holds sample i iff
      // it has been written i / kCapacity + 1 times.
      if (before != 2 * (i / kCapacity + 1)) return std::nullopt;
      return out;
    }
    return std::nullopt;
  }

  static Pose2 Interpolate(const Sample& a, const Sample& b, double t) noexcept {
    const double span = b.stamp_s - a.stamp_s;
    const double f = span > 0 ? (t - a.stamp_s) / span : 0.0;
    const double dyaw = std::remainder(b.pose.yaw - a.pose.yaw, 2 * M_PI);
    return {a.pose.x + f * (b.pose.x - a.pose.x), a.pose.y + f * (b.pose.y - a.pose.y),
            std::remainder(a.pose.yaw + f * dyaw, 2 * M_PI)};
  }

  std::array<Slot, kCapacity> slots_{};
  std::atomic<uint64_t> written_{0};
};

}  // namespace avs::onboard::control
