// The robot's cameras as avs-onboard models them (robot config `cameras:`): the
// RGB camera on the pan-tilt unit and the fixed depth camera as poses of their
// camera_optical frames in base_link, the planar odometry pose lifted to 3-D,
// and the conversion of a camera pose into avs.v1.Pose3D.
//
// These are the geometry the robot believes (what a real robot's URDF would
// say); the simulator renders from its own models of the same mounts. Frames
// follow REP-103/105 and onboard/perception/camera_geometry.h (X_a_b is frame b
// in frame a). Pan turns left (counter-clockwise seen from above) about the
// mount's z axis, then tilt turns about the panned y axis, POSITIVE UP
// (command.proto) — the simulator's render camera counts tilt positive down, and
// the sim backend converts at its boundary. Pure functions, thread-safe.
#pragma once

#include "avs/v1/common.pb.h"
#include "onboard/app/robot_config.h"
#include "onboard/control/control_types.h"
#include "onboard/perception/camera_geometry.h"

namespace avs::onboard::app {

// camera_optical of the RGB camera in base_link with the unit at (pan, tilt).
perception::Rigid3 X_base_rgb_optical(const PanTiltConfig& unit, double pan_rad, double tilt_rad);
// camera_optical of the depth camera in base_link.
perception::Rigid3 X_base_depth_optical(const DepthCameraConfig& depth);
// A planar pose (e.g. base_link in odom, or odom in map) as a 3-D transform.
perception::Rigid3 Lift(const control::Pose2& X_parent_child);

perception::CameraIntrinsics RgbIntrinsics(const RgbCameraConfig& rgb);
perception::CameraIntrinsics DepthIntrinsics(const DepthCameraConfig& depth);

avs::v1::Pose3D ToPose3D(const perception::Rigid3& X);

}  // namespace avs::onboard::app
