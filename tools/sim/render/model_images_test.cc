// The detector's model images: the committed set in firmware_config/models is
// exactly what the generator makes today (pixel-identical images, identical
// index), the index lists every file with its true size, and the images are
// the renderer's own object textures.
#include "tools/sim/render/model_images.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "tools/sim/render/label_texture.h"
#include "yaml-cpp/yaml.h"

namespace avs::sim::render {
namespace {

namespace fs = std::filesystem;

constexpr char kCommitted[] = "firmware_config/models";

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SimRenderModelImagesTest, CommittedModelsAreReproducedPixelForPixel) {
  const fs::path fresh = fs::path(::testing::TempDir()) / "avs_models_regen";
  fs::remove_all(fresh);
  ASSERT_TRUE(WriteModelSet(fresh.string()).ok());

  std::set<std::string> fresh_files, committed_files;
  for (const auto& e : fs::directory_iterator(fresh)) fresh_files.insert(e.path().filename().string());
  ASSERT_TRUE(fs::is_directory(kCommitted)) << kCommitted << " is missing: run avs-modelgen --out " << kCommitted;
  for (const auto& e : fs::directory_iterator(kCommitted)) committed_files.insert(e.path().filename().string());
  EXPECT_EQ(fresh_files, committed_files) << "regenerate with: avs-modelgen --out " << kCommitted;
  EXPECT_EQ(fresh_files.size(), sim::AllObjectLabels().size() * kModelFaces.size() * kModelLongSidesPx.size() + 1);

  for (const std::string& name : fresh_files) {
    if (name == kModelIndexFileName) continue;
    const cv::Mat a = cv::imread((fresh / name).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat b = cv::imread((fs::path(kCommitted) / name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(a.empty()) << name;
    ASSERT_FALSE(b.empty()) << name << " missing or unreadable in " << kCommitted;
    ASSERT_EQ(a.size(), b.size()) << name;
    ASSERT_EQ(a.type(), b.type()) << name;
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << name << " differs from the committed model image";
  }
  EXPECT_EQ(ReadFile(fresh / kModelIndexFileName), ReadFile(fs::path(kCommitted) / kModelIndexFileName));
  fs::remove_all(fresh);
}

TEST(SimRenderModelImagesTest, IndexListsEveryImageWithItsSizeAndFace) {
  const YAML::Node index = YAML::Load(ModelIndexYaml());
  ASSERT_EQ(index["format"].as<int>(), 1);
  const YAML::Node labels = index["labels"];
  ASSERT_EQ(labels.size(), sim::AllObjectLabels().size());
  for (const sim::ObjectLabelInfo& info : sim::AllObjectLabels()) {
    const YAML::Node entry = labels[std::string(info.name)];
    ASSERT_TRUE(entry.IsMap()) << info.name;
    EXPECT_EQ(entry["target"].as<bool>(), info.is_target);
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(entry["size_m"][k].as<double>(), info.size_m[static_cast<size_t>(k)]);
    ASSERT_EQ(entry["views"].size(), kModelFaces.size());
    for (size_t v = 0; v < kModelFaces.size(); ++v) {
      const YAML::Node view = entry["views"][v];
      const ObjectFace face = kModelFaces[v];
      EXPECT_EQ(view["face"].as<std::string>(), std::string(Name(face)));
      const auto [w_m, h_m] = FaceSizeM(info.label, face);
      EXPECT_DOUBLE_EQ(view["size_m"][0].as<double>(), w_m);
      EXPECT_DOUBLE_EQ(view["size_m"][1].as<double>(), h_m);
      ASSERT_EQ(view["images"].size(), kModelLongSidesPx.size());
      for (size_t s = 0; s < kModelLongSidesPx.size(); ++s) {
        const YAML::Node img = view["images"][s];
        EXPECT_EQ(img["file"].as<std::string>(), ModelImageFileName(info.label, face, kModelLongSidesPx[s]));
        const absl::StatusOr<cv::Mat> m = ModelImage(info.label, face, kModelLongSidesPx[s]);
        ASSERT_TRUE(m.ok());
        EXPECT_EQ(img["width_px"].as<int>(), m->cols);
        EXPECT_EQ(img["height_px"].as<int>(), m->rows);
        EXPECT_EQ(std::max(m->cols, m->rows), kModelLongSidesPx[s]);
        // The image has the face's aspect ratio, to within the texture's rounding of
        // its short side to a multiple of 4 px at 512 px (and flooring when halving).
        const double long_px = kModelLongSidesPx[s];
        const double short_m = std::min(w_m, h_m), long_m = std::max(w_m, h_m);
        EXPECT_NEAR(std::min(m->cols, m->rows), long_px * short_m / long_m, 2.0 * long_px / kLabelTextureLongSidePx + 1.0)
            << info.name << " " << Name(face);
        EXPECT_EQ(m->cols >= m->rows, w_m >= h_m);
      }
    }
  }
}

TEST(SimRenderModelImagesTest, ModelImagesAreTheRenderersTextureLevels) {
  for (sim::ObjectLabel label : {sim::ObjectLabel::kCerealBox, sim::ObjectLabel::kMug, sim::ObjectLabel::kFridge}) {
    const std::shared_ptr<const Texture> t = LabelFaceTextureShared(label, ObjectFace::kFront);
    EXPECT_EQ(cv::norm(*ModelImage(label, ObjectFace::kFront, 256), t->LevelBgr(1), cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(*ModelImage(label, ObjectFace::kFront, 128), t->LevelBgr(2), cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(*ModelImage(label, ObjectFace::kFront, 512), LabelFaceTexture(label, ObjectFace::kFront),
                       cv::NORM_INF),
              0.0);
  }
  EXPECT_EQ(ModelImage(sim::ObjectLabel::kMug, ObjectFace::kFront, 100).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ModelImage(sim::ObjectLabel::kMug, ObjectFace::kBottom, 256).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ModelImageFileName(sim::ObjectLabel::kCerealBox, ObjectFace::kTop, 128), "cereal_box_top_128.png");
}

TEST(SimRenderModelImagesTest, UnwritableDirectoryIsAnError) {
  const fs::path file = fs::path(::testing::TempDir()) / "avs_models_not_a_dir";
  std::ofstream(file) << "x";
  const absl::Status s = WriteModelSet((file / "sub").string());
  EXPECT_EQ(s.code(), absl::StatusCode::kInternal);
  EXPECT_NE(std::string(s.message()).find("avs_models_not_a_dir"), std::string::npos);
  fs::remove(file);
}

}  // namespace
}  // namespace avs::sim::render
