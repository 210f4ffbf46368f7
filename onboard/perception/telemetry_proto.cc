#include "onboard/perception/telemetry_proto.h"

#include <algorithm>

namespace avs::onboard::perception {

void SetStamp(int64_t stamp_ns, google::protobuf::Timestamp* out) {
  const int64_t ns = std::max<int64_t>(stamp_ns, 0);
  out->set_seconds(ns / 1000000000LL);
  out->set_nanos(static_cast<int32_t>(ns % 1000000000LL));
}

std::vector<avs::v1::Detection> DetectionsToProto(const DetectionResult& result) {
  std::vector<avs::v1::Detection> out;
  if (!result.status.ok()) return out;
  for (const Detection& d : result.detections) {
    if (!d.p_frame_m) continue;
    avs::v1::Detection& msg = out.emplace_back();
    SetStamp(result.stamp_ns, msg.mutable_header()->mutable_stamp());
    msg.mutable_header()->set_frame_id(result.frame_id);
    msg.set_label(d.label);
    msg.set_confidence(d.confidence);
    msg.mutable_position()->set_x((*d.p_frame_m)[0]);
    msg.mutable_position()->set_y((*d.p_frame_m)[1]);
    msg.mutable_position()->set_z((*d.p_frame_m)[2]);
    msg.set_view_id(result.view_id);
    msg.set_inliers(static_cast<uint32_t>(std::max(0, d.inliers)));
  }
  return out;
}

avs::v1::AppearanceDescriptor AppearanceToProto(const AppearanceDescriptor& descriptor, int64_t stamp_ns,
                                                const avs::v1::Pose2D& robot_pose_odom) {
  avs::v1::AppearanceDescriptor msg;
  SetStamp(stamp_ns, msg.mutable_header()->mutable_stamp());
  msg.mutable_header()->set_frame_id("camera_optical");
  msg.set_kind(kAppearanceDescriptorKind);
  msg.mutable_values()->Add(descriptor.begin(), descriptor.end());
  *msg.mutable_robot_pose_odom() = robot_pose_odom;
  return msg;
}

avs::v1::Image ImageToProto(const EncodedImage& image, double pan_rad, double tilt_rad) {
  avs::v1::Image msg;
  SetStamp(image.stamp_ns, msg.mutable_header()->mutable_stamp());
  msg.mutable_header()->set_frame_id("camera_optical");
  msg.set_width(static_cast<uint32_t>(image.width_px));
  msg.set_height(static_cast<uint32_t>(image.height_px));
  msg.set_jpeg(image.jpeg);
  msg.set_pan_rad(pan_rad);
  msg.set_tilt_rad(tilt_rad);
  return msg;
}

}  // namespace avs::onboard::perception
