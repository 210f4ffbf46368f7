// Camera models: intrinsics from fields of view, projection and
// back-projection, the pan-tilt unit's geometry and limits, fixed mounts.
#include "tools/sim/render/camera.h"

#include <cmath>
#include <limits>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/sim/render/rgb_camera.h"

namespace avs::sim::render {
namespace {

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(SimRenderCameraTest, DefaultIntrinsicsMatchTheDesign) {
  const CameraIntrinsics rgb = DefaultRgbIntrinsics();
  EXPECT_EQ(rgb.width_px, 640);
  EXPECT_EQ(rgb.height_px, 480);
  EXPECT_NEAR(rgb.HorizontalFovRad(), 45.0 * kDegToRad, 1e-12);
  EXPECT_DOUBLE_EQ(rgb.fx, rgb.fy);  // square pixels
  EXPECT_NEAR(rgb.fx, 320.0 / std::tan(22.5 * kDegToRad), 1e-9);
  EXPECT_DOUBLE_EQ(rgb.cx, 319.5);
  EXPECT_DOUBLE_EQ(rgb.cy, 239.5);

  const CameraIntrinsics depth = DefaultDepthIntrinsics();
  EXPECT_NEAR(depth.HorizontalFovRad(), 57.0 * kDegToRad, 1e-12);
  EXPECT_NEAR(depth.VerticalFovRad(), 43.0 * kDegToRad, 1e-12);
  EXPECT_TRUE(rgb.Validate().ok());
  EXPECT_TRUE(depth.Validate().ok());
}

TEST(SimRenderCameraTest, InvalidIntrinsicsAreRejected) {
  CameraIntrinsics K = DefaultRgbIntrinsics();
  K.width_px = 0;
  EXPECT_EQ(K.Validate().code(), absl::StatusCode::kInvalidArgument);
  K = DefaultRgbIntrinsics();
  K.fx = kNaN;
  EXPECT_EQ(K.Validate().code(), absl::StatusCode::kInvalidArgument);
  K = DefaultRgbIntrinsics();
  K.fy = -1;
  EXPECT_EQ(K.Validate().code(), absl::StatusCode::kInvalidArgument);
  RgbCameraOptions options;
  options.intrinsics.cx = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(RgbCamera::Create(options).ok());
}

TEST(SimRenderCameraTest, PanTiltCameraLooksAlongTheRobotHeadingAt1p4m) {
  const Pose2 X_map_base{{1.0, 2.0}, 0.3};
  const absl::StatusOr<Rigid3> X = PanTiltCameraPose(X_map_base, 0.0, 0.0, PanTiltUnit{});
  ASSERT_TRUE(X.ok()) << X.status();
  EXPECT_NEAR(X->t.x, 1.0, 1e-12);
  EXPECT_NEAR(X->t.y, 2.0, 1e-12);
  EXPECT_NEAR(X->t.z, 1.4, 1e-12);
  // Optical z (forward) along the heading, optical x to the robot's right, y down.
  const Vec3 z = X->R.Col(2), x = X->R.Col(0), y = X->R.Col(1);
  EXPECT_NEAR(z.x, std::cos(0.3), 1e-12);
  EXPECT_NEAR(z.y, std::sin(0.3), 1e-12);
  EXPECT_NEAR(z.z, 0.0, 1e-12);
  EXPECT_NEAR(x.x, std::sin(0.3), 1e-12);
  EXPECT_NEAR(x.y, -std::cos(0.3), 1e-12);
  EXPECT_NEAR(y.z, -1.0, 1e-12);

  const PinholeCamera camera(DefaultRgbIntrinsics(), *X);
  const Vec3 ahead{1.0 + 3 * std::cos(0.3), 2.0 + 3 * std::sin(0.3), 1.4};
  const std::optional<Pixel> px = camera.Project(ahead);
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->u, 319.5, 1e-9);
  EXPECT_NEAR(px->v, 239.5, 1e-9);
  EXPECT_NEAR(px->depth_m, 3.0, 1e-12);
  EXPECT_TRUE(camera.InImage(*px));

  // Left of the heading appears left in the image, higher appears higher.
  const Vec3 left = ahead + Vec3{-std::sin(0.3), std::cos(0.3), 0.0};
  EXPECT_LT(camera.Project(left)->u, 319.5);
  EXPECT_LT(camera.Project(ahead + Vec3{0, 0, 0.5})->v, 239.5);
  // Behind the camera: no projection.
  EXPECT_FALSE(camera.Project(Vec3{1.0 - std::cos(0.3), 2.0 - std::sin(0.3), 1.4}).has_value());
}

TEST(SimRenderCameraTest, PanMovesTheImageRightAndTiltDownMovesItUp) {
  const Pose2 X_map_base{{0.0, 0.0}, 0.0};
  const Vec3 ahead{4.0, 0.0, 1.4};
  const double delta = 5.0 * kDegToRad;
  const CameraIntrinsics K = DefaultRgbIntrinsics();
  const PinholeCamera panned(K, *PanTiltCameraPose(X_map_base, delta, 0.0, PanTiltUnit{}));
  const PinholeCamera tilted(K, *PanTiltCameraPose(X_map_base, 0.0, delta, PanTiltUnit{}));
  // Turning the camera left by δ moves what was on the axis right by fx·tan δ.
  EXPECT_NEAR(panned.Project(ahead)->u, K.cx + K.fx * std::tan(delta), 1e-9);
  EXPECT_NEAR(panned.Project(ahead)->v, K.cy, 1e-9);
  // Tilting down moves it up.
  EXPECT_NEAR(tilted.Project(ahead)->v, K.cy - K.fy * std::tan(delta), 1e-9);
  EXPECT_NEAR(tilted.Project(ahead)->u, K.cx, 1e-9);
  // A point straight below the axis at the tilt angle lands on the centre.
  const Vec3 below{4.0, 0.0, 1.4 - 4.0 * std::tan(delta)};
  EXPECT_NEAR(tilted.Project(below)->u, K.cx, 1e-9);
  EXPECT_NEAR(tilted.Project(below)->v, K.cy, 1e-9);
}

TEST(SimRenderCameraTest, UnprojectInvertsProject) {
  const PinholeCamera camera(DefaultRgbIntrinsics(), *PanTiltCameraPose({{3.0, -1.0}, 2.0}, 0.4, 0.3, PanTiltUnit{}));
  for (const Vec3 p : {Vec3{1.0, 0.5, 0.7}, Vec3{2.5, 1.0, 1.0}, Vec3{0.0, 2.0, 2.0}}) {
    const std::optional<Pixel> px = camera.Project(p);
    ASSERT_TRUE(px.has_value());
    const Vec3 back = camera.Unproject(px->u, px->v, px->depth_m);
    EXPECT_NEAR(Norm(back - p), 0.0, 1e-9);
    const Vec3 ray = camera.RayMap(px->u, px->v);
    EXPECT_NEAR(Norm(Normalized(p - camera.position_map()) - ray), 0.0, 1e-9);
  }
}

TEST(SimRenderCameraTest, SubsampledCameraSeesEveryFactorthPixel) {
  const CameraIntrinsics K = DefaultDepthIntrinsics();
  const CameraIntrinsics k8 = K.Subsampled(8);
  EXPECT_EQ(k8.width_px, 80);
  EXPECT_EQ(k8.height_px, 60);
  const Rigid3 X = *FixedCameraPose({{0, 0}, 0}, FixedMount{{0, 0, 1}, 0, 0});
  const PinholeCamera full(K, X), coarse(k8, X);
  const Vec3 p{3.0, 0.7, 0.4};
  EXPECT_NEAR(full.Project(p)->u, 8 * coarse.Project(p)->u, 1e-9);
  EXPECT_NEAR(full.Project(p)->v, 8 * coarse.Project(p)->v, 1e-9);
}

TEST(SimRenderCameraTest, FixedMountPitchesDown) {
  const Rigid3 X = *FixedCameraPose({{1, 1}, 0}, FixedMount{{0.1, 0.0, 1.0}, 0.0, 20.0 * kDegToRad});
  EXPECT_NEAR(X.t.x, 1.1, 1e-12);
  EXPECT_NEAR(X.t.z, 1.0, 1e-12);
  EXPECT_NEAR(X.R.Col(2).z, -std::sin(20.0 * kDegToRad), 1e-12);
  EXPECT_NEAR(X.R.Col(2).x, std::cos(20.0 * kDegToRad), 1e-12);
  EXPECT_TRUE(ValidatePose(X).ok());
}

TEST(SimRenderCameraTest, BadPosesAndAnglesAreErrorsNotCrashes) {
  const PanTiltUnit unit;
  auto code = [](const absl::StatusOr<Rigid3>& s) { return s.status().code(); };
  EXPECT_EQ(code(PanTiltCameraPose({{kNaN, 0}, 0}, 0, 0, unit)), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(PanTiltCameraPose({{0, 0}, kNaN}, 0, 0, unit)), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(PanTiltCameraPose({{0, 0}, 0}, kNaN, 0, unit)), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(PanTiltCameraPose({{0, 0}, 0}, 0, std::numeric_limits<double>::infinity(), unit)),
            absl::StatusCode::kInvalidArgument);
  const absl::StatusOr<Rigid3> too_low = PanTiltCameraPose({{0, 0}, 0}, 0, unit.tilt_max_rad + 0.01, unit);
  EXPECT_EQ(too_low.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(too_low.status().message()), HasSubstr("tilt"));
  EXPECT_FALSE(PanTiltCameraPose({{0, 0}, 0}, 0, unit.tilt_min_rad - 0.01, unit).ok());
  const absl::StatusOr<Rigid3> too_far = PanTiltCameraPose({{0, 0}, 0}, unit.pan_max_rad + 0.01, 0, unit);
  EXPECT_THAT(std::string(too_far.status().message()), HasSubstr("pan"));
  // The limits themselves are allowed.
  EXPECT_TRUE(PanTiltCameraPose({{0, 0}, 0}, unit.pan_min_rad, unit.tilt_max_rad, unit).ok());
  EXPECT_FALSE(FixedCameraPose({{0, 0}, 0}, FixedMount{{0, kNaN, 1}, 0, 0}).ok());

  Rigid3 bad = *FixedCameraPose({{0, 0}, 0}, FixedMount{});
  bad.R.m[0] = 2.0;
  EXPECT_EQ(ValidatePose(bad).code(), absl::StatusCode::kInvalidArgument);
  bad = *FixedCameraPose({{0, 0}, 0}, FixedMount{});
  bad.R = Mat3::FromColumns(-bad.R.Col(0), bad.R.Col(1), bad.R.Col(2));  // a mirror
  EXPECT_EQ(ValidatePose(bad).code(), absl::StatusCode::kInvalidArgument);

  const absl::StatusOr<RgbCamera> camera = RgbCamera::Create();
  ASSERT_TRUE(camera.ok());
  EXPECT_FALSE(camera->At({{0, 0}, 0}, 0, 2.0).ok());
}

}  // namespace
}  // namespace avs::sim::render
