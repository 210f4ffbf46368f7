// The `replay` hardware backend of avs-onboard (`--hardware replay:FILE.mcap`):
// a recording made by the recorder (onboard/recorder) drives the same pipeline
// as live hardware, for hardware-in-the-loop tests of the server and of the
// robot's own code. The recorded odometry becomes wheel-encoder feedback (the
// wheel angles that produce each recorded pose increment), so the control
// loop's odometry, watchdogs and telemetry run as on the robot; the recorded
// laser scans come out of a laser thread into the loop and the link at their
// recorded pace. Time starts at the first recorded message; `rate` scales it.
//
// A recording cannot be steered: the robot advertises no base capability, so
// motion commands are acknowledged REJECTED_UNSUPPORTED, and Write() only
// counts what the loop asked for. When the recording ends the base holds its
// last pose and the laser stops (the laser watchdog then stops the loop).
//
// Thread-safety: ReplayBase runs on the loop thread (Read/Write RT-safe: the
// recording is decoded into memory at Configure()); ReplayLaser has its own
// thread, like a laser driver.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "onboard/common/spsc_queue.h"
#include "onboard/control/control_loop.h"
#include "onboard/control/hardware_interface.h"

namespace avs::onboard::app {

// What a recording holds for replay, decoded from its /telemetry channel.
struct Recording {
  struct Odometry {
    double t_s = 0;  // since the first message of the recording
    double x = 0, y = 0, yaw = 0;
    double v = 0, w = 0;
  };
  struct Scan {
    double t_s = 0;
    control::LaserFrame frame;  // stamp_s is replaced when replayed
  };
  std::vector<Odometry> odometry;
  std::vector<Scan> scans;
  double duration_s = 0;
};

// Reads every /telemetry message of `path` (log-time order). Errors name the
// file and the byte offset of what is wrong; a recording without odometry is an
// error (nothing to replay).
absl::StatusOr<Recording> LoadRecording(const std::string& path);

// Replay time: seconds of recording since Start(), scaled by `rate`.
class ReplayClock {
 public:
  explicit ReplayClock(double rate = 1.0) : rate_(rate) {}
  void StartAt(double loop_s) { start_s_.store(loop_s); }
  bool started() const { return start_s_.load() >= 0; }
  double At(double loop_s) const { return started() ? (loop_s - start_s_.load()) * rate_ : 0.0; }

 private:
  double rate_;
  std::atomic<double> start_s_{-1.0};
};

class ReplayBase : public control::BaseInterface {
 public:
  // `recording` and `clock` must outlive the base.
  ReplayBase(const Recording* recording, ReplayClock* clock, double wheel_radius_m, double track_width_m);
  absl::Status Configure() override;
  absl::Status Activate() override { return absl::OkStatus(); }
  control::IoResult Read(double now_s, double period_s, control::WheelFeedback* out) noexcept override;
  control::IoResult Write(double now_s, double period_s, double left_radps, double right_radps,
                          bool quick_stop) noexcept override;
  void Deactivate() override {}

  bool finished() const { return finished_.load(); }
  uint64_t motion_requests() const { return motion_requests_.load(); }

 private:
  const Recording* recording_;
  ReplayClock* clock_;
  const double r_, b_;
  size_t next_ = 0;
  double left_rad_ = 0, right_rad_ = 0;
  double left_radps_ = 0, right_radps_ = 0;
  std::atomic<bool> finished_{false};
  std::atomic<uint64_t> motion_requests_{0};
};

class ReplayLaser : public control::LaserInterface {
 public:
  // `publish` receives every replayed scan (on the laser thread).
  ReplayLaser(const Recording* recording, ReplayClock* clock, std::function<void(const control::LaserFrame&)> publish);
  ~ReplayLaser() override;
  absl::Status Configure() override;
  absl::Status Activate() override;
  control::IoResult Read(double now_s, control::LaserFrame* out) noexcept override;
  void Deactivate() override;
  bool finished() const { return finished_.load(); }

 private:
  void Run();

  const Recording* recording_;
  ReplayClock* clock_;
  std::function<void(const control::LaserFrame&)> publish_;
  common::SpscQueue<control::LaserFrame> scans_{4};
  std::atomic<bool> running_{false};
  std::atomic<bool> finished_{false};
  std::thread thread_;
};

}  // namespace avs::onboard::app
