#include "onboard/perception/object_models.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "onboard/perception/perception_testing.h"
#include "opencv2/imgcodecs.hpp"
#include "tools/sim/render/model_images.h"

namespace avs::onboard::perception {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class ModelsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / absl::StrCat("avs_perception_models_", getpid(), "_",
                                                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  void WriteImage(const std::string& name, int width, int height) const {
    cv::Mat image(height, width, CV_8UC3);
    cv::randu(image, 0, 255);
    ASSERT_TRUE(cv::imwrite((dir_ / name).string(), image));
  }
  absl::Status LoadError(const std::string& yaml) const {
    return LoadModelLibrary(Write("models.yaml", yaml)).status();
  }

  fs::path dir_;
};

constexpr char kGoodIndex[] = R"(format: 1
labels:
  box_a:
    size_m: [0.2, 0.1, 0.3]
    target: true
    views:
      - face: front
        size_m: [0.2, 0.3]
        images:
          - {file: a_front.png, width_px: 40, height_px: 60}
      - face: left
        size_m: [0.1, 0.3]
        images:
          - {file: a_left.png}
  box_b:
    size_m: [0.5, 0.4, 0.3]
    views:
      - face: top
        size_m: [0.5, 0.4]
        images:
          - {file: b_top.png, width_px: 50, height_px: 40}
)";

TEST_F(ModelsTest, LoadsAHandWrittenIndex) {
  WriteImage("a_front.png", 40, 60);
  WriteImage("a_left.png", 20, 60);
  WriteImage("b_top.png", 50, 40);
  absl::StatusOr<ModelLibrary> library = LoadModelLibrary(Write("models.yaml", kGoodIndex));
  ASSERT_TRUE(library.ok()) << library.status();
  ASSERT_EQ(library->objects.size(), 2U);
  const ObjectModel* a = library->Find("box_a");
  ASSERT_NE(a, nullptr);
  EXPECT_TRUE(a->target);
  EXPECT_EQ(a->size_m, (std::array<double, 3>{0.2, 0.1, 0.3}));
  ASSERT_EQ(a->views.size(), 2U);
  EXPECT_EQ(a->views[1].face, "left");
  EXPECT_DOUBLE_EQ(a->views[1].width_m, 0.1);
  EXPECT_EQ(a->views[1].images[0].image.size(), cv::Size(20, 60));
  EXPECT_EQ(a->views[1].images[0].source, (dir_ / "a_left.png").string());
  EXPECT_DOUBLE_EQ(a->ThicknessBehind("front"), 0.1);
  EXPECT_DOUBLE_EQ(a->ThicknessBehind("left"), 0.2);
  EXPECT_DOUBLE_EQ(a->ThicknessBehind("top"), 0.3);
  EXPECT_DOUBLE_EQ(a->ThicknessBehind("label"), 0.0);
  const ObjectModel* b = library->Find("box_b");
  ASSERT_NE(b, nullptr);
  EXPECT_FALSE(b->target);
  EXPECT_EQ(library->Find("box_c"), nullptr);
}

TEST_F(ModelsTest, LoadsTheSimulatorsModelSetAsWritten) {
  ASSERT_TRUE(sim::render::WriteModelSet(dir_.string()).ok());
  absl::StatusOr<ModelLibrary> library = LoadModelLibrary((dir_ / "models.yaml").string());
  ASSERT_TRUE(library.ok()) << library.status();
  const ModelLibrary expected = testing::SimModels();
  ASSERT_EQ(library->objects.size(), expected.objects.size());
  for (size_t i = 0; i < expected.objects.size(); ++i) {
    const ObjectModel& got = library->objects[i];
    const ObjectModel& want = expected.objects[i];
    EXPECT_EQ(got.label, want.label);
    EXPECT_EQ(got.size_m, want.size_m);
    EXPECT_EQ(got.target, want.target) << got.label;
    ASSERT_EQ(got.views.size(), want.views.size());
    for (size_t v = 0; v < want.views.size(); ++v) {
      EXPECT_EQ(got.views[v].face, want.views[v].face);
      EXPECT_DOUBLE_EQ(got.views[v].width_m, want.views[v].width_m);
      ASSERT_EQ(got.views[v].images.size(), want.views[v].images.size());
      for (size_t k = 0; k < want.views[v].images.size(); ++k) {
        // PNG is lossless: the loaded pixels are the generated ones.
        EXPECT_EQ(cv::norm(got.views[v].images[k].image, want.views[v].images[k].image, cv::NORM_INF), 0.0)
            << got.views[v].images[k].source;
      }
    }
  }
  EXPECT_TRUE(library->Find("cereal_box")->target);
  EXPECT_FALSE(library->Find("monitor")->target);
}

TEST_F(ModelsTest, TheCommittedModelSetLoadsIfPresent) {
  const std::string path = "firmware_config/models/models.yaml";
  if (!fs::exists(path)) GTEST_SKIP() << path << " is not generated yet (avs-modelgen --out firmware_config/models)";
  absl::StatusOr<ModelLibrary> library = LoadModelLibrary(path);
  ASSERT_TRUE(library.ok()) << library.status();
  EXPECT_NE(library->Find("cereal_box"), nullptr);
}

TEST_F(ModelsTest, AMissingImageNamesFileLineAndKey) {
  WriteImage("a_front.png", 40, 60);
  WriteImage("b_top.png", 50, 40);
  const absl::Status s = LoadError(kGoodIndex);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()),
              MatchesRegex(".*models.yaml:14:20: labels.box_a.views\\[1\\].images\\[0\\].file: cannot read image "
                           "'.*a_left.png' \\(no such file\\)"));
}

TEST_F(ModelsTest, ANonImageFileIsNamed) {
  WriteImage("a_front.png", 40, 60);
  Write("a_left.png", "this is not a PNG");
  WriteImage("b_top.png", 50, 40);
  EXPECT_THAT(std::string(LoadError(kGoodIndex).message()), HasSubstr("not a supported image file"));
}

TEST_F(ModelsTest, ASizeMismatchNamesTheKey) {
  WriteImage("a_front.png", 41, 60);
  WriteImage("a_left.png", 20, 60);
  WriteImage("b_top.png", 50, 40);
  const absl::Status s = LoadError(kGoodIndex);
  EXPECT_THAT(std::string(s.message()), HasSubstr("models.yaml:10:43: labels.box_a.views[0].images[0].width_px"));
  EXPECT_THAT(std::string(s.message()), HasSubstr("41 pixels wide"));
}

TEST_F(ModelsTest, MalformedIndexesAreErrorsWithLocations) {
  WriteImage("a.png", 40, 60);
  const std::string view =
      "    views:\n      - face: front\n        size_m: [0.2, 0.3]\n        images: [{file: a.png}]\n";
  struct Case {
    std::string yaml;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"format: 1\nlabels: {a: {size_m: [0.1, 0.1, 0.1]\n", "YAML syntax error"},
      {"labels:\n  a:\n    size_m: [1, 1, 1]\n" + view, "models.yaml:1:1: format: missing required key"},
      {"format: 2\nlabels:\n  a:\n    size_m: [1, 1, 1]\n" + view, "models.yaml:1:9: format: unsupported"},
      {"format: 1\n", "labels: missing required key"},
      {"format: 1\nlabels: [a, b]\n", "models.yaml:2:9: labels: expected a mapping"},
      {"format: 1\nlabels:\n  a: 3\n", "models.yaml:3:6: labels.a: expected a mapping"},
      {"format: 1\nlabels:\n  a:\n    size_m: [1, 1]\n" + view,
       "models.yaml:4:13: labels.a.size_m: expected a list of 3"},
      {"format: 1\nlabels:\n  a:\n    size_m: [1, -1, 1]\n" + view, "labels.a.size_m: expected three positive"},
      {"format: 1\nlabels:\n  a:\n    size_m: [1, 1, 1]\n    colour: red\n" + view,
       "models.yaml:5:5: labels.a.colour: unknown key"},
      {"format: 1\nlabels:\n  a:\n    size_m: [1, 1, 1]\n    views: []\n",
       "labels.a.views: expected at least one view"},
      {"format: 1\nlabels:\n  a:\n    size_m: [1, 1, 1]\n    views:\n      - face: front\n        size_m: [0.2, 0.3]\n"
       "        images: []\n",
       "labels.a.views[0].images: expected at least one image"},
      {"format: 1\nlabels:\n  a:\n    size_m: [1, 1, 1]\n    views:\n      - size_m: [0.2, 0.3]\n"
       "        images: [{file: a.png}]\n",
       "labels.a.views[0].face: missing required key"},
      {"format: 1\nlabels:\n  a:\n    size_m: [1, 1, 1]\n    views:\n      - face: front\n        size_m: [0.2, .nan]\n"
       "        images: [{file: a.png}]\n",
       "labels.a.views[0].size_m: expected a finite number"},
      {"format: 1\nlabels:\n  a:\n    size_m: [1, 1, 1]\n    target: maybe\n" + view,
       "labels.a.target: expected true or false"},
      {"format: 1\nlabels:\n  a:\n    size_m: [1, 1, 1]\n    views:\n      - face: front\n        size_m: [0.2, 0.3]\n"
       "        images: [{file: a.png, width_px: 0}]\n",
       "images[0].width_px: expected a number in [1, 16384]"},
      {"format: 1\nlabels:\n  a:\n    size_m: [1, 1, 1]\n" + view + "  a:\n    size_m: [1, 1, 1]\n" + view,
       "labels.a: duplicate label"},
      {"format: 1\nlabels:\n  \"big box\":\n    size_m: [1, 1, 1]\n" + view, "'big box' is not a valid label"},
      {"format: 1\nlabels:\n  a:\n    size_m: [1, 1, 1]\n" + view + "extra: 1\n", "extra: unknown key"},
  };
  for (const Case& c : cases) {
    const absl::Status s = LoadError(c.yaml);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.yaml;
    EXPECT_THAT(std::string(s.message()), HasSubstr(c.message)) << c.yaml;
  }
  // The same view with a valid object loads (so the cases above fail for
  // their own reason).
  EXPECT_TRUE(LoadModelLibrary(Write("models.yaml", "format: 1\nlabels:\n  a:\n    size_m: [1, 1, 1]\n" + view)).ok());
}

TEST_F(ModelsTest, AMissingIndexIsNotFound) {
  EXPECT_EQ(LoadModelLibrary((dir_ / "nope.yaml").string()).status().code(), absl::StatusCode::kNotFound);
}

TEST(ModelLibraryTest, ValidateNamesTheFault) {
  const cv::Mat image(32, 32, CV_8UC3, cv::Scalar(1, 2, 3));
  auto object = [&](std::string label) {
    return ObjectModel{std::move(label), {0.1, 0.1, 0.1}, false, {{"front", 0.1, 0.1, {{"mem", image}}}}};
  };
  ModelLibrary library;
  library.objects = {object("a"), object("b")};
  EXPECT_TRUE(library.Validate().ok());

  ModelLibrary dup = library;
  dup.objects[1].label = "a";
  EXPECT_THAT(std::string(dup.Validate().message()), HasSubstr("duplicate label"));
  ModelLibrary bad_image = library;
  bad_image.objects[1].views[0].images[0].image = cv::Mat(8, 8, CV_32FC1);
  EXPECT_THAT(std::string(bad_image.Validate().message()), HasSubstr("object 1 ('b') view 0 ('front') image 0"));
  ModelLibrary empty_image = library;
  empty_image.objects[0].views[0].images[0].image = cv::Mat();
  EXPECT_THAT(std::string(empty_image.Validate().message()), HasSubstr("image is empty"));
  ModelLibrary no_views = library;
  no_views.objects[0].views.clear();
  EXPECT_THAT(std::string(no_views.Validate().message()), HasSubstr("no views"));
  ModelLibrary bad_size = library;
  bad_size.objects[0].views[0].height_m = 0.0;
  EXPECT_THAT(std::string(bad_size.Validate().message()), HasSubstr("size must be positive"));
  ModelLibrary space = library;
  space.objects[0].label = "a b";
  EXPECT_THAT(std::string(space.Validate().message()), HasSubstr("without whitespace"));
  EXPECT_FALSE(ModelLibrary().Validate().ok());
}

}  // namespace
}  // namespace avs::onboard::perception
