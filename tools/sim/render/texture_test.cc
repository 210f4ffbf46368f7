// Deterministic randomness, mip chains, and the object label textures: exact
// reproducibility, face aspect ratios, distinctness between labels, and enough
// detector features (ORB, SIFT) on every model-sized face.
#include "tools/sim/render/texture.h"

#include <cmath>
#include <set>
#include <string>

#include "gtest/gtest.h"
#include "opencv2/features2d.hpp"
#include "opencv2/imgproc.hpp"
#include "tools/sim/render/label_texture.h"
#include "tools/sim/render/model_images.h"

namespace avs::sim::render {
namespace {

TEST(SimRenderTextureTest, HashAndRngFollowTheirReferenceDefinitions) {
  // FNV-1a 64 reference values.
  EXPECT_EQ(SeedFromName(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(SeedFromName("a"), 0xaf63dc4c8601ec8cull);
  // SplitMix64 from seed 0 (Vigna's reference implementation).
  Rng rng(0);
  EXPECT_EQ(rng.Next(), 0xe220a8397b1dcdafull);
  EXPECT_EQ(rng.Next(), 0x6e789e6aa1b965f4ull);
  Rng a(42), b(42);
  for (int i = 0; i < 100; ++i) {
    const double u = a.Uniform();
    EXPECT_EQ(u, b.Uniform());
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    const int k = a.Int(-3, 3);
    EXPECT_EQ(k, b.Int(-3, 3));
    EXPECT_GE(k, -3);
    EXPECT_LE(k, 3);
  }
  // Pick never returns a zero-weight index.
  Rng c(7);
  for (int i = 0; i < 200; ++i) EXPECT_NE(c.Pick({0.5, 0.0, 0.5}), 1);
}

TEST(SimRenderTextureTest, MipChainIsExactBoxAverages) {
  cv::Mat img(4, 6, CV_8UC3);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) img.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 40, y * 60, (x + y) % 2 ? 255 : 0);
  }
  const Texture t(img);
  ASSERT_EQ(t.num_levels(), 3);  // 6x4, 3x2, 1x1
  EXPECT_EQ(t.level(1).width, 3);
  EXPECT_EQ(t.level(1).height, 2);
  EXPECT_EQ(t.level(2).width, 1);
  const cv::Mat l0 = t.LevelBgr(0);
  EXPECT_EQ(cv::norm(l0, img, cv::NORM_INF), 0.0);
  const cv::Mat l1 = t.LevelBgr(1);
  // Texel (0,0) of level 1 averages pixels (0,0), (1,0), (0,1), (1,1): b = (0+40+0+40)/4, g = (0+0+60+60)/4,
  // r = (0+255+255+0)/4 rounded.
  EXPECT_EQ(l1.at<cv::Vec3b>(0, 0), cv::Vec3b(20, 30, 128));
  EXPECT_EQ(cv::norm(l1, HalveBgr(img), cv::NORM_INF), 0.0);
  EXPECT_FALSE(t.power_of_two());
  EXPECT_TRUE(Texture(cv::Mat(8, 16, CV_8UC3, cv::Scalar(1, 2, 3))).power_of_two());
}

TEST(SimRenderTextureTest, LabelTexturesAreReproducibleAndShapedLikeTheirFaces) {
  for (const sim::ObjectLabelInfo& info : sim::AllObjectLabels()) {
    for (ObjectFace face : kAllObjectFaces) {
      const cv::Mat a = LabelFaceTexture(info.label, face);
      const cv::Mat b = LabelFaceTexture(info.label, face);
      ASSERT_EQ(a.type(), CV_8UC3);
      EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << info.name << " " << Name(face);
      const auto [w_m, h_m] = FaceSizeM(info.label, face);
      const auto [w_px, h_px] = FaceTextureSizePx(info.label, face);
      EXPECT_EQ(a.cols, w_px);
      EXPECT_EQ(a.rows, h_px);
      const int long_px = face == ObjectFace::kBottom ? kBottomTextureLongSidePx : kLabelTextureLongSidePx;
      EXPECT_EQ(std::max(w_px, h_px), long_px);
      EXPECT_EQ(std::min(w_px, h_px) % 4, 0);
      // Aspect ratio of the face, up to rounding the short side to 4 px (or the 8 px minimum).
      const double expected_short = long_px * std::min(w_m, h_m) / std::max(w_m, h_m);
      EXPECT_LE(std::fabs(std::min(w_px, h_px) - std::max(8.0, expected_short)), 2.0) << info.name << " " << Name(face);
      EXPECT_EQ(w_m >= h_m, w_px >= h_px);
    }
  }
}

// Mean absolute difference of two images after resizing both to 128×128.
double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat ra, rb, d;
  cv::resize(a, ra, {128, 128}, 0, 0, cv::INTER_AREA);
  cv::resize(b, rb, {128, 128}, 0, 0, cv::INTER_AREA);
  cv::absdiff(ra, rb, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3.0;
}

TEST(SimRenderTextureTest, LabelsLookDifferentFromEachOther) {
  const auto labels = sim::AllObjectLabels();
  for (size_t i = 0; i < labels.size(); ++i) {
    const cv::Mat a = LabelFaceTexture(labels[i].label, ObjectFace::kFront);
    for (size_t j = i + 1; j < labels.size(); ++j) {
      const cv::Mat b = LabelFaceTexture(labels[j].label, ObjectFace::kFront);
      EXPECT_GT(MeanAbsDiff(a, b), 25.0) << labels[i].name << " vs " << labels[j].name;
    }
    // The faces of one label differ too (not one image on every side).
    EXPECT_GT(MeanAbsDiff(a, LabelFaceTexture(labels[i].label, ObjectFace::kBack)), 15.0) << labels[i].name;
  }
}

TEST(SimRenderTextureTest, ModelImagesAreRichInOrbAndSiftFeatures) {
  cv::Ptr<cv::ORB> orb = cv::ORB::create(1000);
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  int checked = 0;
  for (const sim::ObjectLabelInfo& info : sim::AllObjectLabels()) {
    for (ObjectFace face : kModelFaces) {
      const absl::StatusOr<cv::Mat> image = ModelImage(info.label, face, 256);
      ASSERT_TRUE(image.ok()) << image.status();
      // Faces at least 64 px across at the 256 scale are usable by a detector;
      // thinner ones (a keyboard's front edge, a book's spine) still get some.
      // ORB ignores a 31 px border (its patch size), so it is held to faces of
      // 96 px and more; a detector should pad narrower model images for ORB.
      const int short_side = std::min(image->cols, image->rows);
      cv::Mat gray;
      cv::cvtColor(*image, gray, cv::COLOR_BGR2GRAY);
      std::vector<cv::KeyPoint> orb_kp, sift_kp;
      orb->detect(gray, orb_kp);
      sift->detect(gray, sift_kp);
      // Keypoints per 10 000 px² of image, so small faces are judged fairly.
      const double area = static_cast<double>(gray.cols) * gray.rows;
      if (short_side >= 64) {
        ++checked;
        if (short_side >= 96) {
          EXPECT_GE(orb_kp.size(), 60u) << info.name << " " << Name(face) << " " << gray.cols << "x" << gray.rows;
        }
        EXPECT_GE(sift_kp.size(), 40u) << info.name << " " << Name(face) << " " << gray.cols << "x" << gray.rows;
        EXPECT_GE(1e4 * static_cast<double>(sift_kp.size()) / area, 4.0) << info.name << " " << Name(face);
      } else if (short_side >= 16) {
        EXPECT_GE(sift_kp.size(), 5u) << info.name << " " << Name(face) << " " << gray.cols << "x" << gray.rows;
      }
    }
  }
  EXPECT_GE(checked, 60);  // most faces are model-sized
}

}  // namespace
}  // namespace avs::sim::render
