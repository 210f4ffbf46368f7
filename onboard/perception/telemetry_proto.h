// Perception results as wire messages (DESIGN.md §4, protos/avs/v1/telemetry.proto):
// detections, appearance descriptors and JPEG images, ready for the telemetry
// stream and the recorder. Stamps are nanoseconds of the robot clock. Pure
// functions, thread-safe.
#pragma once

#include <cstdint>
#include <vector>

#include "avs/v1/common.pb.h"
#include "avs/v1/telemetry.pb.h"
#include "onboard/perception/appearance.h"
#include "onboard/perception/detector_worker.h"

namespace avs::onboard::perception {

// google.protobuf.Timestamp of a stamp in nanoseconds (negative stamps are
// clamped to 0).
void SetStamp(int64_t stamp_ns, google::protobuf::Timestamp* out);

// One avs.v1.Detection per detection of an OK result that has a position in
// the result's frame (p_frame_m): header = (stamp, frame_id), the object
// centre as position, the view id and inlier count.
std::vector<avs::v1::Detection> DetectionsToProto(const DetectionResult& result);

// An avs.v1.AppearanceDescriptor (kind kAppearanceDescriptorKind) with frame
// "camera_optical" and the robot's pose in odom when the image was taken.
avs::v1::AppearanceDescriptor AppearanceToProto(const AppearanceDescriptor& descriptor, int64_t stamp_ns,
                                                const avs::v1::Pose2D& robot_pose_odom);

// An avs.v1.Image (frame "camera_optical") with the pan-tilt angles at capture.
avs::v1::Image ImageToProto(const EncodedImage& image, double pan_rad, double tilt_rad);

}  // namespace avs::onboard::perception
