// Where one benchmark trial spends its wall time, and the clocks that measure
// it. A trial runs on one thread, so wall-time spans of its parts add up to the
// trial's wall time (the rest is bookkeeping); the planner's CPU time is the
// thread CPU time the executive spends outside the simulated environment.
//
// These clocks measure the benchmark itself. Nothing they read reaches the
// simulation: simulated time comes only from the stepped control loop.
#pragma once

#include <time.h>

#include <chrono>

namespace avs::bench {

struct TrialProfile {
  double setup_s = 0;        // world with the target, renderer, robot, world model
  double sim_s = 0;          // body, CAN drives (CiA 402 master and simulated drives), control loop
  double laser_s = 0;        // simulated laser scans
  double render_s = 0;       // depth frames streamed, RGB + depth captured at views
  double detector_s = 0;     // ORB detector on the captured views
  double world_model_s = 0;  // telemetry into the world model, costmaps and room OctoMaps for snapshots
  // ... of which: laser scans (scan matching, the grid, and every place-map,
  // room and belief refresh they trigger), depth frames (OctoMap), snapshots.
  double world_model_scans_s = 0;
  double world_model_depth_s = 0;
  double world_model_snapshots_s = 0;
  double executive_s = 0;    // planner, view planning, executive (outside the environment)
  double executive_cpu_s = 0;
  double total_s = 0;  // the whole trial, setup included

  TrialProfile& operator+=(const TrialProfile& o) {
    setup_s += o.setup_s;
    sim_s += o.sim_s;
    laser_s += o.laser_s;
    render_s += o.render_s;
    detector_s += o.detector_s;
    world_model_s += o.world_model_s;
    world_model_scans_s += o.world_model_scans_s;
    world_model_depth_s += o.world_model_depth_s;
    world_model_snapshots_s += o.world_model_snapshots_s;
    executive_s += o.executive_s;
    executive_cpu_s += o.executive_cpu_s;
    total_s += o.total_s;
    return *this;
  }
};

inline double WallNowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU time of the calling thread.
inline double ThreadCpuNowS() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Adds the wall time of its scope to `*sum_s`.
class ScopedWallTimer {
 public:
  explicit ScopedWallTimer(double* sum_s) : sum_s_(sum_s), start_s_(WallNowS()) {}
  ~ScopedWallTimer() { *sum_s_ += WallNowS() - start_s_; }
  ScopedWallTimer(const ScopedWallTimer&) = delete;
  ScopedWallTimer& operator=(const ScopedWallTimer&) = delete;

 private:
  double* sum_s_;
  double start_s_;
};

}  // namespace avs::bench
