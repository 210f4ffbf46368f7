// avs-train-place-classifiers as a program: --help, the exit-code contract (2 for bad
// usage, knowledge or model files, naming the flag or file), a small training run whose
// files load, and --evaluate on them.
#include <filesystem>
#include <fstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/place_properties/classifier.h"
#include "tests/support/process.h"

namespace avs::offboard::place_properties {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Result {
  int code = -1;
  std::string out, err;
};

Result RunTool(std::vector<std::string> args, std::chrono::seconds timeout = std::chrono::seconds(60)) {
  args.insert(args.begin(), avs::testing::BinPath("avs-train-place-classifiers"));
  const std::string dir = avs::testing::MakeTempDir();
  Result r;
  {
    avs::testing::Process p(args, dir, "train");
    r.code = p.Wait(timeout).value_or(-1);
    r.out = p.Stdout();
    r.err = p.Stderr();
  }
  fs::remove_all(dir);
  return r;
}

TEST(AvsTrainPlaceClassifiersTest, Help) {
  const Result r = RunTool({"--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("avs-train-place-classifiers (--out DIR | --evaluate DIR)"));
  EXPECT_THAT(r.out, HasSubstr("--eval-seed"));
  EXPECT_THAT(r.out, HasSubstr("--views-per-place"));
}

struct BadUsage {
  std::string name;
  std::vector<std::string> args;
  std::string message;
};

void PrintTo(const BadUsage& b, std::ostream* os) { *os << b.name; }

class AvsTrainPlaceClassifiersBadUsageTest : public ::testing::TestWithParam<BadUsage> {};

TEST_P(AvsTrainPlaceClassifiersBadUsageTest, ExitsTwoWithAMessage) {
  const Result r = RunTool(GetParam().args);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(GetParam().message));
}

INSTANTIATE_TEST_SUITE_P(
    All, AvsTrainPlaceClassifiersBadUsageTest,
    ::testing::Values(
        BadUsage{"NoMode", {}, "give exactly one of --out DIR and --evaluate DIR"},
        BadUsage{"BothModes", {"--out", "/tmp/x", "--evaluate", "/tmp/y"}, "give exactly one of"},
        BadUsage{"TooFewWorlds", {"--out", "/tmp/x", "--worlds", "1"}, "--worlds must be in [2, 1000]"},
        BadUsage{"WorldsNotANumber", {"--out", "/tmp/x", "--worlds", "many"}, "--worlds"},
        BadUsage{"AllCalibration", {"--out", "/tmp/x", "--worlds", "5", "--calibration-worlds", "5"}, "--calibration-worlds must be"},
        BadUsage{"TooManyFolds", {"--out", "/tmp/x", "--worlds", "5", "--calibration-worlds", "2", "--cv-folds", "4"}, "--cv-folds"},
        BadUsage{"OverlappingSeeds", {"--out", "/tmp/x", "--seed", "10", "--eval-seed", "30"}, "overlap the training seeds 10..49"},
        BadUsage{"FloorTooHigh", {"--out", "/tmp/x", "--floor", "0.5"}, "--floor must be in [0, 0.1]"},
        BadUsage{"NoPlaces", {"--out", "/tmp/x", "--places-per-room", "0"}, "--places-per-room"},
        BadUsage{"UnknownFlag", {"--out", "/tmp/x", "--no-such-flag"}, "no-such-flag"},
        BadUsage{"Positional", {"--out", "/tmp/x", "stray"}, "stray"},
        BadUsage{"BadKnowledge", {"--out", "/tmp/x", "--learned", "/nonexistent/learned.yaml"}, "/nonexistent/learned.yaml"},
        BadUsage{"MissingModels", {"--evaluate", "/nonexistent/models"}, "/nonexistent/models/place_classifiers.yaml: no such file"},
        // The committed models were trained on seeds 1..40.
        BadUsage{"EvaluateOnTrainingSeeds", {"--evaluate", kDefaultModelDir, "--eval-seed", "35"},
                 "overlap the seeds 1..40"}),
    [](const ::testing::TestParamInfo<BadUsage>& info) { return info.param.name; });

TEST(AvsTrainPlaceClassifiersTest, SmallRunWritesModelsThatLoadAndEvaluate) {
  const std::string tmp = avs::testing::MakeTempDir();
  const std::string dir = (fs::path(tmp) / "models").string();
  const Result train = RunTool({"--out", dir, "--worlds", "3", "--seed", "500", "--calibration-worlds", "1", "--cv-folds",
                            "2", "--eval-worlds", "1", "--eval-seed", "600", "--places-per-room", "2",
                            "--views-per-place", "1"},
                           std::chrono::seconds(300));
  ASSERT_EQ(train.code, 0) << train.err;
  EXPECT_THAT(train.out, HasSubstr("training: 3 worlds (seeds 500..502; 2 fit, 1 calibration)"));
  EXPECT_THAT(train.out, HasSubstr("held-out evaluation: 1 worlds (seeds 600..600"));
  EXPECT_THAT(train.out, HasSubstr("appearance: "));
  for (const char* f : {"place_classifiers.yaml", "shape_svm.yml.gz", "size_svm.yml.gz", "appearance_svm.yml.gz",
                        "training_report.txt"}) {
    EXPECT_TRUE(fs::exists(fs::path(dir) / f)) << f;
  }
  EXPECT_EQ(avs::testing::ReadFile((fs::path(dir) / "training_report.txt").string()), train.out);
  absl::StatusOr<knowledge::Knowledge> k = knowledge::LoadKnowledge();
  ASSERT_TRUE(k.ok()) << k.status();
  absl::StatusOr<PlaceClassifiers> loaded = LoadPlaceClassifiers(dir, *k);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->training_first_seed, 500u);
  EXPECT_EQ(loaded->training_worlds, 3);

  const Result eval = RunTool({"--evaluate", dir, "--eval-worlds", "1", "--eval-seed", "601", "--places-per-room", "1",
                           "--views-per-place", "1"},
                          std::chrono::seconds(120));
  EXPECT_EQ(eval.code, 0) << eval.err;
  EXPECT_THAT(eval.out, HasSubstr("held-out evaluation: 1 worlds (seeds 601..601"));
  EXPECT_THAT(eval.out, HasSubstr("balanced accuracy"));
  // Overlapping the seeds it was trained on is refused.
  const Result overlap = RunTool({"--evaluate", dir, "--eval-seed", "501", "--eval-worlds", "1"});
  EXPECT_EQ(overlap.code, 2);
  EXPECT_THAT(overlap.err, HasSubstr("overlap the seeds 500..502"));
  // A corrupted index is bad input (exit 2) naming the file.
  {
    std::ofstream out((fs::path(dir) / "place_classifiers.yaml").string(), std::ios::app);
    out << "surprise: 1\n";
  }
  const Result bad = RunTool({"--evaluate", dir});
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("place_classifiers.yaml:"));
  EXPECT_THAT(bad.err, HasSubstr("surprise: unknown key"));
  fs::remove_all(tmp);
}

}  // namespace
}  // namespace avs::offboard::place_properties
