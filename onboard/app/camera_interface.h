// The robot's cameras as the perception side sees them (non-RT): an RGB camera
// on the pan-tilt unit and a depth camera, each streaming at its rate, and an
// on-demand capture of both for PROCESSVIEW. Backends implement it (the
// simulator: SimCameras); where they sit on the robot is the robot config's
// `cameras:` section (camera_rig.h), not part of the frames.
//
// Lifecycle as for every device (DESIGN.md §5): Configure() allocates and
// validates, Activate() starts streaming, Deactivate() stops it. Frames own
// their pixels and points (no buffer is reused behind a caller's back).
// Stamps are loop time (control/loop_clock.h).
//
// Thread-safety: the stream callbacks run on the camera's own thread, one at a
// time; Capture() may be called from one other thread and blocks until the
// frames are taken.
#pragma once

#include <functional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "onboard/perception/camera_geometry.h"
#include "opencv2/core.hpp"

namespace avs::onboard::app {

// A colour image from the camera on the pan-tilt unit.
struct RgbFrame {
  double stamp_s = 0;
  cv::Mat bgr;  // CV_8UC3
  perception::CameraIntrinsics intrinsics;
  double pan_rad = 0, tilt_rad = 0;  // the unit's angles when taken (tilt positive up)
};

// Points from the depth camera in its camera_optical frame, metres, packed
// x, y, z; only readings within its range.
struct DepthFrame {
  double stamp_s = 0;
  std::vector<float> xyz_optical_m;
  int point_stride_px = 1;  // one point per this many depth-image pixels, both ways
  float range_max_m = 0;
};

struct ViewCapture {
  RgbFrame rgb;
  DepthFrame depth;
};

class CameraInterface {
 public:
  virtual ~CameraInterface() = default;
  virtual absl::Status Configure() = 0;
  // Set the stream callbacks before Activate (either may be empty).
  virtual void SetStreams(std::function<void(const RgbFrame&)> on_rgb,
                          std::function<void(const DepthFrame&)> on_depth) = 0;
  virtual absl::Status Activate() = 0;
  // One RGB image and one depth frame taken now, the pan-tilt unit where it is.
  virtual absl::StatusOr<ViewCapture> Capture() = 0;
  virtual void Deactivate() = 0;
};

}  // namespace avs::onboard::app
