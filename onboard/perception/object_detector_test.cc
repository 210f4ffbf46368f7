#include "onboard/perception/object_detector.h"

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "onboard/common/config.h"
#include "onboard/perception/perception_testing.h"

namespace avs::onboard::perception {
namespace {

using testing::Clutter;
using testing::FaceRotation;
using testing::FaceTexture;
using ::testing::HasSubstr;
using testing::PlacedFace;
using testing::PlaceFace;
using testing::RgbIntrinsics;
using testing::SimModels;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

class DetectorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<std::unique_ptr<ObjectDetector>> d = ObjectDetector::Create(SimModels());
    ASSERT_TRUE(d.ok()) << d.status();
    detector_ = d->release();
  }
  static void TearDownTestSuite() {
    delete detector_;
    detector_ = nullptr;
  }

  // A cluttered scene with `label`'s `face` at (distance ahead, lateral
  // offsets) turned by the given angles; depth 4 m behind everything.
  struct Scene {
    cv::Mat image;
    cv::Mat depth;
    PlacedFace truth;
  };
  static Scene MakeScene(const std::string& label, const std::string& face, double distance_m, double yaw_deg,
                         double pitch_deg = 0, double roll_deg = 0, double x_m = 0, double y_m = 0, uint64_t seed = 1) {
    const ObjectModel* model = models().Find(label);
    const ModelView* view = nullptr;
    for (const ModelView& v : model->views) {
      if (v.face == face) view = &v;
    }
    Scene s;
    s.image = Clutter({640, 480}, seed);
    s.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(4.0F));
    s.truth = PlaceFace(FaceTexture(label, face), view->width_m, view->height_m,
                        FaceRotation(yaw_deg * kDeg, pitch_deg * kDeg, roll_deg * kDeg), {x_m, y_m, distance_m},
                        RgbIntrinsics(), &s.image, &s.depth);
    return s;
  }

  // `label` in `s` by a detector of that label alone with `options`.
  static std::vector<Detection> DetectWith(const DetectorOptions& options, const std::string& label, const Scene& s,
                                           DetectStats* stats) {
    absl::StatusOr<std::unique_ptr<ObjectDetector>> detector = ObjectDetector::Create(SimModels({label}), options);
    EXPECT_TRUE(detector.ok()) << detector.status();
    if (!detector.ok()) return {};
    absl::StatusOr<std::vector<Detection>> found =
        (*detector)->Detect(s.image, s.depth, RgbIntrinsics(), LabelSelection::Of({label}), stats);
    EXPECT_TRUE(found.ok()) << found.status();
    return found.ok() ? *std::move(found) : std::vector<Detection>{};
  }

  static const ModelLibrary& models() {
    static const ModelLibrary* const library = new ModelLibrary(SimModels());
    return *library;
  }

  static ObjectDetector* detector_;
};

ObjectDetector* DetectorTest::detector_ = nullptr;

double MaxCornerError(const Detection& d, const PlacedFace& truth) {
  double worst = 0.0;
  for (size_t i = 0; i < 4; ++i) {
    worst = std::max(worst, std::hypot(d.quad_px[i].x - truth.quad_px[i].x, d.quad_px[i].y - truth.quad_px[i].y));
  }
  return worst;
}

struct PoseCase {
  std::string label;
  std::string face;
  double distance_m;
  double yaw_deg;
  double pitch_deg;
  double roll_deg;
  double x_m;
  double y_m;
};

void PrintTo(const PoseCase& c, std::ostream* os) {
  *os << c.label << " " << c.face << " at " << c.distance_m << " m, yaw " << c.yaw_deg << "°, pitch " << c.pitch_deg
      << "°, roll " << c.roll_deg << "°, offset (" << c.x_m << ", " << c.y_m << ")";
}

class DetectorPoseTest : public DetectorTest, public ::testing::WithParamInterface<PoseCase> {};

TEST_P(DetectorPoseTest, FindsTheFaceWithTheRightLabelQuadAndPosition) {
  const PoseCase& c = GetParam();
  const Scene s = MakeScene(c.label, c.face, c.distance_m, c.yaw_deg, c.pitch_deg, c.roll_deg, c.x_m, c.y_m);
  DetectStats stats;
  absl::StatusOr<std::vector<Detection>> found =
      detector_->Detect(s.image, s.depth, RgbIntrinsics(), LabelSelection::Of({c.label}), &stats);
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->size(), 1U) << "keypoints " << stats.image_keypoints << ", matches " << stats.ratio_matches
                               << ", hypotheses " << stats.hypotheses << ", rejected geometry "
                               << stats.rejected_geometry << ", scale " << stats.rejected_scale;
  const Detection& d = found->front();
  EXPECT_EQ(d.label, c.label);
  EXPECT_EQ(d.face, c.face);
  EXPECT_GE(d.inliers, detector_->options().min_inliers);
  EXPECT_GE(d.confidence, 0.5F);  // what the search executive acts on
  EXPECT_LE(d.confidence, 1.0F);
  // The quad: within 4 % of the face's image size (at least 3 px).
  const double diagonal =
      std::hypot(s.truth.quad_px[2].x - s.truth.quad_px[0].x, s.truth.quad_px[2].y - s.truth.quad_px[0].y);
  EXPECT_LT(MaxCornerError(d, s.truth), std::max(3.0, 0.04 * diagonal));
  EXPECT_NEAR(d.center_px.x, s.truth.center_px.x, 2.0);
  EXPECT_NEAR(d.center_px.y, s.truth.center_px.y, 2.0);
  // Position from the depth image: the face centre within 1 cm + 1 %.
  EXPECT_EQ(d.position_source, PositionSource::kDepth);
  const double tolerance_m = 0.01 + 0.01 * c.distance_m;
  EXPECT_LT(cv::norm(d.p_optical_face_m - s.truth.p_optical_face_m), tolerance_m)
      << "found " << d.p_optical_face_m << " true " << s.truth.p_optical_face_m;
  // The object centre lies half its thickness behind the face.
  const double thickness = models().Find(c.label)->ThicknessBehind(c.face);
  const cv::Vec3d centre = s.truth.p_optical_face_m + s.truth.R_optical_face * cv::Vec3d(0, 0, 0.5 * thickness);
  EXPECT_LT(cv::norm(d.p_optical_m - centre), tolerance_m + 0.01);
  // The face normal from PnP points into the object, away from the camera;
  // its precision falls with the face's image size.
  const cv::Vec3d normal = d.R_optical_face * cv::Vec3d(0, 0, 1);
  const cv::Vec3d true_normal = s.truth.R_optical_face * cv::Vec3d(0, 0, 1);
  EXPECT_GT(normal.dot(true_normal), std::cos((diagonal >= 150 ? 10 : 15) * kDeg));
}

INSTANTIATE_TEST_SUITE_P(ScalesRotationsPerspectives, DetectorPoseTest,
                         ::testing::Values(PoseCase{"cereal_box", "front", 0.6, 0, 0, 0, 0.0, 0.0},
                                           PoseCase{"cereal_box", "front", 1.0, 0, 0, 0, 0.15, -0.05},
                                           PoseCase{"cereal_box", "front", 2.0, 0, 0, 0, -0.3, 0.1},
                                           PoseCase{"cereal_box", "front", 2.6, 0, 0, 0, 0.0, 0.0},
                                           PoseCase{"cereal_box", "front", 1.2, 0, 0, 35, 0.0, 0.0},
                                           PoseCase{"cereal_box", "front", 1.2, 0, 0, -90, 0.0, 0.0},
                                           PoseCase{"cereal_box", "front", 1.5, 40, 0, 0, 0.1, 0.0},
                                           PoseCase{"cereal_box", "front", 1.0, -50, 0, 0, 0.0, 0.0},
                                           PoseCase{"cereal_box", "front", 1.5, 25, 30, 10, 0.0, 0.1},
                                           PoseCase{"cereal_box", "top", 1.0, 0, -40, 0, 0.0, 0.1},
                                           PoseCase{"coffee_machine", "front", 1.8, 20, 10, 0, 0.2, 0.0},
                                           PoseCase{"monitor", "front", 2.5, -30, 0, 0, 0.0, -0.1},
                                           PoseCase{"mug", "front", 0.7, 15, 0, 0, 0.0, 0.0}),
                         [](const ::testing::TestParamInfo<PoseCase>& info) {
                           const PoseCase& c = info.param;
                           return absl::StrCat(c.label, "_", c.face, "_", static_cast<int>(c.distance_m * 10), "dm_",
                                               info.index);
                         });

TEST_F(DetectorTest, WithoutDepthThePositionComesFromTheModelSize) {
  const Scene s = MakeScene("cereal_box", "front", 1.5, 20, 0, 0, 0.1, 0.0);
  absl::StatusOr<std::vector<Detection>> found =
      detector_->Detect(s.image, cv::Mat(), RgbIntrinsics(), LabelSelection::Of({"cereal_box"}));
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->size(), 1U);
  EXPECT_EQ(found->front().position_source, PositionSource::kModelSize);
  EXPECT_LT(cv::norm(found->front().p_optical_face_m - s.truth.p_optical_face_m), 0.05);
}

TEST_F(DetectorTest, DepthReadingsOutsideTheFaceFallBackToTheModelSize) {
  Scene s = MakeScene("cereal_box", "front", 1.5, 0);
  s.depth.setTo(cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  absl::StatusOr<std::vector<Detection>> found =
      detector_->Detect(s.image, s.depth, RgbIntrinsics(), LabelSelection::Of({"cereal_box"}));
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->size(), 1U);
  EXPECT_EQ(found->front().position_source, PositionSource::kModelSize);
}

TEST_F(DetectorTest, MillimetreDepthImagesWork) {
  const Scene s = MakeScene("cereal_box", "front", 1.3, 10);
  cv::Mat depth_mm;
  s.depth.convertTo(depth_mm, CV_16UC1, 1000.0);
  absl::StatusOr<std::vector<Detection>> found =
      detector_->Detect(s.image, depth_mm, RgbIntrinsics(), LabelSelection::Of({"cereal_box"}));
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->size(), 1U);
  EXPECT_EQ(found->front().position_source, PositionSource::kDepth);
  EXPECT_NEAR(found->front().depth_m, s.truth.p_optical_face_m[2], 0.01);
}

TEST_F(DetectorTest, ADepthThatContradictsTheApparentSizeIsRejected) {
  // The face looks 1.2 m away, but the depth camera says 2.4 m: a face of the
  // model's size would look half as big there, so this is not the object.
  // Its matches already disagree with the depth in scale, and are dropped.
  Scene s = MakeScene("cereal_box", "front", 1.2, 0);
  absl::StatusOr<std::vector<Detection>> found =
      detector_->Detect(s.image, s.depth, RgbIntrinsics(), LabelSelection::Of({"cereal_box"}));
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->size(), 1U);
  const int inliers = found->front().inliers;
  s.depth.setTo(cv::Scalar(2.4F));
  DetectStats stats;
  found = detector_->Detect(s.image, s.depth, RgbIntrinsics(), LabelSelection::Of({"cereal_box"}), &stats);
  ASSERT_TRUE(found.ok());
  EXPECT_TRUE(found->empty());
  EXPECT_GE(stats.depth_gated, inliers / 2);  // the face's own pairs among them
  // Without depth the gate has nothing to compare with.
  found = detector_->Detect(s.image, cv::Mat(), RgbIntrinsics(), LabelSelection::Of({"cereal_box"}), &stats);
  ASSERT_TRUE(found.ok());
  EXPECT_EQ(found->size(), 1U);
  EXPECT_EQ(stats.depth_gated, 0);
  // Without the gate, the pose's distance check rejects it.
  DetectorOptions options;
  options.match_depth_tolerance = 100.0;
  EXPECT_TRUE(DetectWith(options, "cereal_box", s, &stats).empty());
  EXPECT_EQ(stats.depth_gated, 0);
  EXPECT_GE(stats.rejected_scale, 1);
}

// Faces a few tens of pixels across — a stapler or a mug 1.75–2 m away, as a
// search's views see them — are found: the image pyramid's upsampled level
// gives them keypoints whose patches lie inside them.
TEST_F(DetectorTest, SmallDistantFacesAreFound) {
  struct Case {
    std::string label;
    double distance_m;
    double yaw_deg;
    double x_m;
  };
  DetectorOptions options;
  options.scene_upsample = 1.0;
  absl::StatusOr<std::unique_ptr<ObjectDetector>> native_or = ObjectDetector::Create(SimModels(), options);
  ASSERT_TRUE(native_or.ok()) << native_or.status();
  const std::unique_ptr<ObjectDetector> native = *std::move(native_or);
  int found_natively = 0;
  uint64_t seed = 20;
  for (const Case& c : {Case{"stapler", 2.0, 0, 0.1}, Case{"stapler", 1.75, 25, -0.2}, Case{"mug", 2.0, -20, 0.0},
                        Case{"mug", 1.8, 10, 0.25}}) {
    SCOPED_TRACE(absl::StrCat(c.label, " at ", c.distance_m, " m, yaw ", c.yaw_deg));
    // A room-like background: a few shapes, not the dense clutter of the
    // other tests (in which 1200 keypoints barely reach so small a face).
    Scene s;
    s.image = Clutter({640, 480}, ++seed, 0.3);
    s.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(4.0F));
    const ModelView& view = models().Find(c.label)->views[0];
    ASSERT_EQ(view.face, "front");
    s.truth = PlaceFace(FaceTexture(c.label, "front"), view.width_m, view.height_m, FaceRotation(c.yaw_deg * kDeg),
                        {c.x_m, 0.05, c.distance_m}, RgbIntrinsics(), &s.image, &s.depth);
    const double width_px =
        std::hypot(s.truth.quad_px[1].x - s.truth.quad_px[0].x, s.truth.quad_px[1].y - s.truth.quad_px[0].y);
    ASSERT_LT(width_px, 70.0);  // the case is about small faces
    DetectStats stats;
    absl::StatusOr<std::vector<Detection>> found = detector_->Detect(
        s.image, s.depth, RgbIntrinsics(), LabelSelection::Of({"cereal_box", "stapler", "mug"}), &stats);
    ASSERT_TRUE(found.ok()) << found.status();
    ASSERT_EQ(found->size(), 1U) << "keypoints " << stats.image_keypoints << ", matches " << stats.ratio_matches
                                 << ", hypotheses " << stats.hypotheses << ", rejected geometry "
                                 << stats.rejected_geometry << ", scale " << stats.rejected_scale << ", support "
                                 << stats.rejected_support << ", appearance " << stats.rejected_appearance;
    const Detection& d = found->front();
    EXPECT_EQ(d.label, c.label);
    EXPECT_EQ(d.face, "front");
    EXPECT_LT(cv::norm(d.p_optical_face_m - s.truth.p_optical_face_m), 0.03);
    EXPECT_GE(d.confidence, 0.5F);
    const std::vector<std::string> labels{"cereal_box", "stapler", "mug"};
    found = native->Detect(s.image, s.depth, RgbIntrinsics(), LabelSelection::Of(labels));
    ASSERT_TRUE(found.ok());
    found_natively += found->size() == 1U && found->front().label == c.label;
  }
  // The pyramid's upsampled level is what finds them: starting at the
  // image's own resolution misses some.
  EXPECT_LT(found_natively, 4);
}

TEST_F(DetectorTest, TheAppearanceCheckComparesTheImageWithTheModel) {
  const Scene s = MakeScene("cereal_box", "front", 1.2, 15);
  absl::StatusOr<std::vector<Detection>> found =
      detector_->Detect(s.image, s.depth, RgbIntrinsics(), LabelSelection::Of({"cereal_box"}));
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->size(), 1U);
  // The face as drawn is the model image resampled: they correlate well.
  EXPECT_GT(found->front().appearance_ncc, 0.8F);
  EXPECT_LE(found->front().appearance_ncc, 1.0F);
  // A threshold no resampled image reaches rejects it, and the stats say why.
  DetectorOptions options;
  options.min_appearance_ncc = 0.999;
  DetectStats stats;
  EXPECT_TRUE(DetectWith(options, "cereal_box", s, &stats).empty());
  EXPECT_GE(stats.rejected_appearance, 1);
}

TEST_F(DetectorTest, FacesSeenNearlyEdgeOnAreRejected) {
  const Scene s = MakeScene("cereal_box", "front", 1.0, 55);
  absl::StatusOr<std::vector<Detection>> found =
      detector_->Detect(s.image, s.depth, RgbIntrinsics(), LabelSelection::Of({"cereal_box"}));
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->size(), 1U);
  DetectorOptions options;
  options.max_view_angle_deg = 45.0;
  DetectStats stats;
  EXPECT_TRUE(DetectWith(options, "cereal_box", s, &stats).empty());
  EXPECT_GE(stats.rejected_geometry, 1);
}

TEST_F(DetectorTest, UnrelatedScenesGiveNoDetections) {
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const cv::Mat image = Clutter({640, 480}, 100 + seed);
    absl::StatusOr<std::vector<Detection>> found =
        detector_->Detect(image, cv::Mat(), RgbIntrinsics(), LabelSelection::All());
    ASSERT_TRUE(found.ok()) << found.status();
    EXPECT_TRUE(found->empty()) << "seed " << seed << ": " << found->front().label << " with " << found->front().inliers
                                << " inliers";
  }
}

TEST_F(DetectorTest, TheWrongLabelSetIsNotReported) {
  const Scene s = MakeScene("cereal_box", "front", 1.0, 10);
  absl::StatusOr<std::vector<Detection>> found =
      detector_->Detect(s.image, s.depth, RgbIntrinsics(), LabelSelection::Of({"mug", "stapler", "monitor"}));
  ASSERT_TRUE(found.ok()) << found.status();
  EXPECT_TRUE(found->empty());
  found = detector_->Detect(s.image, s.depth, RgbIntrinsics(), LabelSelection::Of({"mug", "cereal_box"}));
  ASSERT_TRUE(found.ok());
  ASSERT_EQ(found->size(), 1U);
  EXPECT_EQ(found->front().label, "cereal_box");
}

TEST_F(DetectorTest, AllLabelsModeFindsEveryObjectInView) {
  Scene s = MakeScene("cereal_box", "front", 1.2, 0, 0, 0, -0.25, 0.0);
  const ModelView& monitor = models().Find("monitor")->views[0];
  ASSERT_EQ(monitor.face, "front");
  const PlacedFace second =
      PlaceFace(FaceTexture("monitor", "front"), monitor.width_m, monitor.height_m, FaceRotation(-20 * kDeg),
                {0.45, -0.05, 2.0}, RgbIntrinsics(), &s.image, &s.depth);
  absl::StatusOr<std::vector<Detection>> found =
      detector_->Detect(s.image, s.depth, RgbIntrinsics(), LabelSelection::All());
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->size(), 2U);
  std::vector<std::string> labels{(*found)[0].label, (*found)[1].label};
  EXPECT_THAT(labels, ::testing::UnorderedElementsAre("cereal_box", "monitor"));
  for (const Detection& d : *found) {
    const cv::Point2d truth = d.label == "monitor" ? second.center_px : s.truth.center_px;
    EXPECT_NEAR(d.center_px.x, truth.x, 3.0) << d.label;
    EXPECT_NEAR(d.center_px.y, truth.y, 3.0) << d.label;
  }
}

TEST_F(DetectorTest, TwoInstancesOfALabelAreTwoDetections) {
  Scene s = MakeScene("cereal_box", "front", 1.4, 15, 0, 0, -0.3, 0.0);
  const ModelView& front = models().Find("cereal_box")->views[0];
  const PlacedFace second = PlaceFace(FaceTexture("cereal_box", "front"), front.width_m, front.height_m,
                                      FaceRotation(-15 * kDeg), {0.3, 0.0, 1.6}, RgbIntrinsics(), &s.image, &s.depth);
  absl::StatusOr<std::vector<Detection>> found =
      detector_->Detect(s.image, s.depth, RgbIntrinsics(), LabelSelection::Of({"cereal_box"}));
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->size(), 2U);
  const double x0 = (*found)[0].p_optical_face_m[0];
  const double x1 = (*found)[1].p_optical_face_m[0];
  EXPECT_NEAR(std::min(x0, x1), -0.3, 0.03);
  EXPECT_NEAR(std::max(x0, x1), second.p_optical_face_m[0], 0.03);
}

TEST_F(DetectorTest, GreyImagesWork) {
  const Scene s = MakeScene("cereal_box", "front", 1.0, 0);
  cv::Mat grey;
  cv::cvtColor(s.image, grey, cv::COLOR_BGR2GRAY);
  absl::StatusOr<std::vector<Detection>> found =
      detector_->Detect(grey, s.depth, RgbIntrinsics(), LabelSelection::Of({"cereal_box"}));
  ASSERT_TRUE(found.ok()) << found.status();
  EXPECT_EQ(found->size(), 1U);
}

TEST_F(DetectorTest, LocateInFrameAppliesTheCameraPose) {
  const Scene s = MakeScene("cereal_box", "front", 1.0, 0);
  absl::StatusOr<std::vector<Detection>> found =
      detector_->Detect(s.image, s.depth, RgbIntrinsics(), LabelSelection::Of({"cereal_box"}));
  ASSERT_TRUE(found.ok() && found->size() == 1U);
  // Camera 1.4 m up at (2, 3) looking along map +y: optical z = map y,
  // optical x = map x, optical y = −map z.
  const Rigid3 X_map_optical{cv::Matx33d(1, 0, 0, 0, 0, 1, 0, -1, 0), cv::Vec3d(2.0, 3.0, 1.4)};
  LocateInFrame(X_map_optical, &*found);
  const Detection& d = found->front();
  ASSERT_TRUE(d.p_frame_m.has_value());
  EXPECT_NEAR((*d.p_frame_m)[0], 2.0 + d.p_optical_m[0], 1e-9);
  EXPECT_NEAR((*d.p_frame_m)[1], 3.0 + d.p_optical_m[2], 1e-9);
  EXPECT_NEAR((*d.p_frame_m)[2], 1.4 - d.p_optical_m[1], 1e-9);
}

TEST_F(DetectorTest, BadInputsAreErrorsNotCrashes) {
  const CameraIntrinsics K = RgbIntrinsics();
  const LabelSelection cereal = LabelSelection::Of({"cereal_box"});
  const cv::Mat good(480, 640, CV_8UC3, cv::Scalar(100, 100, 100));
  auto code = [&](const cv::Mat& image, const cv::Mat& depth, const CameraIntrinsics& k, const LabelSelection& l) {
    return detector_->Detect(image, depth, k, l).status();
  };
  EXPECT_EQ(code(cv::Mat(), cv::Mat(), K, cereal).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(code(cv::Mat(480, 640, CV_32FC3), cv::Mat(), K, cereal).message(), HasSubstr("CV_8UC3"));
  EXPECT_EQ(code(cv::Mat(480, 640, CV_8UC4), cv::Mat(), K, cereal).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(code(cv::Mat(240, 320, CV_8UC3), cv::Mat(), K, cereal).message(), HasSubstr("intrinsics"));
  EXPECT_THAT(code(good, cv::Mat(480, 640, CV_64FC1), K, cereal).message(), HasSubstr("depth"));
  EXPECT_THAT(code(good, cv::Mat(240, 320, CV_32FC1), K, cereal).message(), HasSubstr("register"));
  CameraIntrinsics bad = K;
  bad.fx = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(code(good, cv::Mat(), bad, cereal).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(good, cv::Mat(), K, LabelSelection::Of({})).code(), absl::StatusCode::kInvalidArgument);
  const absl::Status unknown = code(good, cv::Mat(), K, LabelSelection::Of({"cereal_box", "unicorn"}));
  EXPECT_EQ(unknown.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(unknown.message(), HasSubstr("'unicorn'"));
  // A featureless image is simply empty.
  absl::StatusOr<std::vector<Detection>> none = detector_->Detect(good, cv::Mat(), K, cereal);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

TEST(DetectorCreateTest, RejectsBadLibrariesAndOptions) {
  ModelLibrary library = SimModels({"cereal_box"});
  DetectorOptions options;
  options.ratio = 1.5;
  absl::StatusOr<std::unique_ptr<ObjectDetector>> d = ObjectDetector::Create(library, options);
  EXPECT_EQ(d.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(d.status().message(), HasSubstr("ratio"));
  options = DetectorOptions();
  options.min_range_m = 5.0;
  options.max_range_m = 2.0;
  EXPECT_FALSE(ObjectDetector::Create(library, options).ok());

  // A label whose only model image is blank can never be detected.
  ModelLibrary blank;
  blank.objects.push_back({"blank_box",
                           {0.1, 0.1, 0.1},
                           false,
                           {{"front", 0.1, 0.1, {{"blank.png", cv::Mat(128, 128, CV_8UC3, cv::Scalar(90, 90, 90))}}}}});
  d = ObjectDetector::Create(blank);
  EXPECT_EQ(d.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(d.status().message(), HasSubstr("blank_box"));

  ModelLibrary empty;
  EXPECT_EQ(ObjectDetector::Create(empty).status().code(), absl::StatusCode::kInvalidArgument);

  d = ObjectDetector::Create(library);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ((*d)->labels(), std::vector<std::string>{"cereal_box"});
  ASSERT_EQ((*d)->model_images().size(), 5U);  // one per view
  for (const ObjectDetector::ModelImageInfo& info : (*d)->model_images()) EXPECT_GT(info.keypoints, 50) << info.source;
}

TEST(DetectorOptionsTest, ParsesYamlAndNamesBadKeys) {
  absl::StatusOr<common::ConfigDocument> doc = common::ParseConfigString(
      "ratio: 0.7\nmin_inliers: 15\nscene_max_features: 1000\nscene_upsample: 1.5\n"
      "match_depth_tolerance: 1.4\nmin_appearance_ncc: 0.3\n",
      "perception.yaml");
  ASSERT_TRUE(doc.ok());
  DetectorOptions options;
  common::ConfigReader r(*doc);
  ParseDetectorOptions(r, &options);
  ASSERT_TRUE(r.Finish().ok()) << r.Finish();
  EXPECT_DOUBLE_EQ(options.ratio, 0.7);
  EXPECT_EQ(options.min_inliers, 15);
  EXPECT_EQ(options.scene_max_features, 1000);
  EXPECT_DOUBLE_EQ(options.scene_upsample, 1.5);
  EXPECT_DOUBLE_EQ(options.match_depth_tolerance, 1.4);
  EXPECT_DOUBLE_EQ(options.min_appearance_ncc, 0.3);
  EXPECT_EQ(options.model_max_features, DetectorOptions().model_max_features);

  doc = common::ParseConfigString("ratio: 0.7\nmin_inliers: 2\n", "perception.yaml");
  ASSERT_TRUE(doc.ok());
  common::ConfigReader r2(*doc);
  ParseDetectorOptions(r2, &options);
  EXPECT_THAT(std::string(r2.Finish().message()), HasSubstr("perception.yaml:2:14: min_inliers"));

  doc = common::ParseConfigString("ratio: 0.7\nmin_inlers: 20\n", "perception.yaml");
  ASSERT_TRUE(doc.ok());
  common::ConfigReader r3(*doc);
  ParseDetectorOptions(r3, &options);
  EXPECT_THAT(std::string(r3.Finish().message()), HasSubstr("min_inlers: unknown key"));
}

}  // namespace
}  // namespace avs::onboard::perception
