#include "onboard/perception/camera_geometry.h"

#include <cmath>
#include <limits>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace avs::onboard::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;

cv::Matx33d RotZ(double a) { return {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1}; }
cv::Matx33d RotX(double a) { return {1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)}; }

TEST(CameraIntrinsicsTest, FromHorizontalFovMatchesThePinholeModel) {
  const CameraIntrinsics K = CameraIntrinsics::FromHorizontalFov(640, 480, 45.0 * kPi / 180.0);
  EXPECT_NEAR(K.fx, 320.0 / std::tan(22.5 * kPi / 180.0), 1e-9);
  EXPECT_DOUBLE_EQ(K.fy, K.fx);
  EXPECT_DOUBLE_EQ(K.cx, 319.5);
  EXPECT_DOUBLE_EQ(K.cy, 239.5);
  EXPECT_TRUE(K.Validate().ok());
  // The image's left edge (u = −0.5) is 22.5° off the axis.
  const cv::Vec3d edge = BackProject(K, {-0.5, K.cy}, 1.0);
  EXPECT_NEAR(std::atan2(-edge[0], edge[2]), 22.5 * kPi / 180.0, 1e-12);
}

TEST(CameraIntrinsicsTest, ValidateRejectsNonsense) {
  CameraIntrinsics K = CameraIntrinsics::FromHorizontalFov(640, 480, 1.0);
  CameraIntrinsics bad = K;
  bad.width_px = 0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = K;
  bad.fx = -1.0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = K;
  bad.fy = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(bad.Validate().ok());
  bad = K;
  bad.cy = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(bad.Validate().ok());
}

TEST(CameraGeometryTest, ProjectInvertsBackProject) {
  const CameraIntrinsics K = CameraIntrinsics::FromHorizontalFov(640, 480, 1.0);
  for (const cv::Point2d uv : {cv::Point2d(0, 0), cv::Point2d(319.5, 239.5), cv::Point2d(600.25, 17.75)}) {
    for (double z : {0.5, 2.0, 7.5}) {
      const cv::Vec3d p = BackProject(K, uv, z);
      EXPECT_DOUBLE_EQ(p[2], z);
      const std::optional<cv::Point2d> back = Project(K, p);
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR(back->x, uv.x, 1e-9);
      EXPECT_NEAR(back->y, uv.y, 1e-9);
    }
  }
  EXPECT_FALSE(Project(K, {0.0, 0.0, -1.0}).has_value());
  EXPECT_FALSE(Project(K, {0.0, 0.0, 0.0}).has_value());
}

TEST(Rigid3Test, ComposesInvertsAndMapsPoints) {
  const Rigid3 X_a_b{RotZ(0.7), {1.0, -2.0, 0.5}};
  const Rigid3 X_b_c{RotX(-0.3), {0.2, 0.0, 1.4}};
  const cv::Vec3d p_c(0.3, 0.4, 2.0);
  const cv::Vec3d direct = X_a_b * (X_b_c * p_c);
  const cv::Vec3d composed = (X_a_b * X_b_c) * p_c;
  EXPECT_LT(cv::norm(direct - composed), 1e-12);
  EXPECT_LT(cv::norm(X_a_b.Inverse() * (X_a_b * p_c) - p_c), 1e-12);
  EXPECT_LT(cv::norm(PointInMap(X_a_b, p_c) - X_a_b * p_c), 1e-15);
  // A 90° turn about z maps x onto y.
  const Rigid3 quarter{RotZ(kPi / 2), {0, 0, 0}};
  const cv::Vec3d y = quarter * cv::Vec3d(1, 0, 0);
  EXPECT_NEAR(y[0], 0.0, 1e-12);
  EXPECT_NEAR(y[1], 1.0, 1e-12);
}

TEST(Rigid3Test, ValidateRigidRejectsNonRotations) {
  EXPECT_TRUE(ValidateRigid({RotZ(1.0) * RotX(0.5), {1, 2, 3}}).ok());
  EXPECT_FALSE(ValidateRigid({cv::Matx33d(2, 0, 0, 0, 1, 0, 0, 0, 1), {0, 0, 0}}).ok());
  EXPECT_THAT(std::string(ValidateRigid({cv::Matx33d(-1, 0, 0, 0, 1, 0, 0, 0, 1), {0, 0, 0}}).message()),
              ::testing::HasSubstr("reflection"));
  EXPECT_FALSE(ValidateRigid({cv::Matx33d::eye(), {0, std::numeric_limits<double>::quiet_NaN(), 0}}).ok());
  cv::Matx33d nan_r = cv::Matx33d::eye();
  nan_r(1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(ValidateRigid({nan_r, {0, 0, 0}}).ok());
}

TEST(RegisterDepthPointsTest, PointsFromAnotherSensorLandWhereTheCameraSeesThem) {
  CameraIntrinsics K = CameraIntrinsics::FromHorizontalFov(64, 48, 1.0);
  K.cx = 32.0;  // the axis through a pixel centre, away from rounding ties
  K.cy = 24.0;
  // The source sensor sits 0.1 m to the camera's right (optical +x), same
  // orientation: X_optical_source translates by +0.1 in x.
  const Rigid3 X_optical_source{cv::Matx33d::eye(), {0.1, 0.0, 0.0}};
  // A point 2 m ahead of the camera's axis is at x = −0.1 in the source.
  const cv::Vec3d ahead(-0.1, 0.0, 2.0);
  const cv::Vec3d nearer(-0.1, 0.0, 1.0);  // the same pixel as `ahead`, closer
  const cv::Vec3d aside(0.5, 0.0, 3.0);    // another pixel
  std::vector<float> xyz;
  for (const cv::Vec3d& p : {ahead, aside}) {
    for (int i = 0; i < 3; ++i) xyz.push_back(static_cast<float>(p[i]));
  }
  absl::StatusOr<cv::Mat> depth = RegisterDepthPoints(xyz, X_optical_source, K);
  ASSERT_TRUE(depth.ok()) << depth.status();
  ASSERT_EQ(depth->type(), CV_32FC1);
  ASSERT_EQ(depth->size(), cv::Size(64, 48));
  const cv::Point2d centre = *Project(K, {0.0, 0.0, 2.0});
  EXPECT_FLOAT_EQ(depth->at<float>(cvRound(centre.y), cvRound(centre.x)), 2.0F);
  int valid = 0;
  for (int r = 0; r < depth->rows; ++r) {
    for (int c = 0; c < depth->cols; ++c) valid += std::isnan(depth->at<float>(r, c)) ? 0 : 1;
  }
  EXPECT_EQ(valid, 2);

  // The nearest point wins a pixel; splatting fills the neighbourhood.
  for (int i = 0; i < 3; ++i) xyz.push_back(static_cast<float>(nearer[i]));
  depth = RegisterDepthPoints(xyz, X_optical_source, K, /*splat_px=*/1);
  ASSERT_TRUE(depth.ok());
  EXPECT_FLOAT_EQ(depth->at<float>(cvRound(centre.y), cvRound(centre.x)), 1.0F);
  EXPECT_FLOAT_EQ(depth->at<float>(cvRound(centre.y) + 1, cvRound(centre.x) - 1), 1.0F);
  EXPECT_TRUE(std::isnan(depth->at<float>(cvRound(centre.y) + 2, cvRound(centre.x))));
}

TEST(RegisterDepthPointsTest, BadInputsAreErrors) {
  const CameraIntrinsics K = CameraIntrinsics::FromHorizontalFov(64, 48, 1.0);
  const Rigid3 I;
  EXPECT_FALSE(RegisterDepthPoints({1.0F, 2.0F}, I, K).ok());
  EXPECT_FALSE(RegisterDepthPoints({}, I, K, -1).ok());
  EXPECT_FALSE(RegisterDepthPoints({}, I, K, 17).ok());
  EXPECT_FALSE(RegisterDepthPoints({}, {cv::Matx33d(2, 0, 0, 0, 1, 0, 0, 0, 1), {}}, K).ok());
  CameraIntrinsics bad = K;
  bad.height_px = -3;
  EXPECT_FALSE(RegisterDepthPoints({}, I, bad).ok());
  // Non-finite and behind-the-camera points are skipped, not errors.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  absl::StatusOr<cv::Mat> depth = RegisterDepthPoints({nan, 0.0F, 1.0F, 0.0F, 0.0F, -2.0F}, I, K);
  ASSERT_TRUE(depth.ok());
  EXPECT_EQ(cv::countNonZero(*depth == *depth), 0);  // all NaN
}

}  // namespace
}  // namespace avs::onboard::perception
