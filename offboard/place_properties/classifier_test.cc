// The classifiers on synthetic data with known structure: training, calibrated outputs with
// the floor, save → load round trip, and every kind of bad model directory.
#include "offboard/place_properties/classifier.h"

#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "offboard/place_properties/trainer.h"

namespace avs::offboard::place_properties {
namespace {

namespace fs = std::filesystem;
using knowledge::Property;
using ::testing::HasSubstr;

const std::vector<std::string> kShape = {"elongated", "rectangular", "square", "irregular"};
const std::vector<std::string> kSize = {"small", "medium", "large", "very_large"};
const std::vector<std::string> kAppearance = {"corridor_like", "office_like",   "kitchen_like", "meeting_room_like",
                                              "printer_room_like", "restroom_like", "storage_like"};
const PropertyClassNames kNames = {kShape, kSize, kAppearance};

double Uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
double Normal(std::mt19937_64& rng) {
  const double u = 1.0 - Uniform01(rng), v = Uniform01(rng);
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * 3.14159265358979323846 * v);
}

// Scan-like samples: class k is a Gaussian blob around 2.5 e_k in 17 dimensions. Class k has
// counts[k] samples, spread over 6 groups.
LabelledSamples ScanBlobs(const std::vector<int>& counts, uint64_t seed) {
  std::mt19937_64 rng(seed);
  LabelledSamples s;
  for (size_t k = 0; k < counts.size(); ++k) {
    for (int i = 0; i < counts[k]; ++i) {
      std::vector<double> x(kNumScanFeatures);
      for (double& v : x) v = Normal(rng);
      x[k] += 2.5;
      s.Add(x, static_cast<int>(k), i % 6);
    }
  }
  return s;
}

// A valid descriptor of class k: colour mass on colour bin 3k, the other blocks random.
AppearanceDescriptor SyntheticDescriptor(int k, std::mt19937_64& rng) {
  AppearanceDescriptor d{};
  auto fill = [&](int begin, int end, int peak) {
    for (int i = begin; i < end; ++i) d[i] = static_cast<float>(0.2 * Uniform01(rng));
    if (peak >= 0) d[peak] += 1.0F;
    float total = 0.0F;
    for (int i = begin; i < end; ++i) total += d[i];
    for (int i = begin; i < end; ++i) d[i] /= total;
  };
  fill(0, 24, 3 * k);
  fill(24, 56, -1);
  fill(56, 64, -1);
  return d;
}

LabelledSamples AppearanceBlobs(int per_class, uint64_t seed) {
  std::mt19937_64 rng(seed);
  LabelledSamples s;
  for (int k = 0; k < 7; ++k) {
    for (int i = 0; i < per_class; ++i) {
      const AppearanceDescriptor d = SyntheticDescriptor(k, rng);
      s.Add(std::vector<double>(d.begin(), d.end()), k, i % 6);
    }
  }
  return s;
}

TrainOptions Quick(SvmKernel kernel) {
  TrainOptions o = DefaultTrainOptions(kernel);
  o.c_grid = {1.0, 10.0};
  o.gamma_grid = {kernel == SvmKernel::kRbf ? 0.05 : 0.3};
  o.cv_folds = 2;
  o.min_class_samples = 5;
  return o;
}

// Shape: class 3 (irregular) has only 3 samples, too few to train.
PlaceClassifiers TrainSynthetic() {
  auto shape = TrainPropertyClassifier("shape", kShape, PropertyClassifier::Input::kScan, ScanBlobs({40, 40, 40, 3}, 1),
                                       ScanBlobs({20, 20, 20, 2}, 2), Quick(SvmKernel::kRbf));
  auto size = TrainPropertyClassifier("size", kSize, PropertyClassifier::Input::kScan, ScanBlobs({40, 40, 40, 40}, 3),
                                      ScanBlobs({20, 20, 20, 20}, 4), Quick(SvmKernel::kRbf));
  auto appearance = TrainPropertyClassifier("appearance", kAppearance, PropertyClassifier::Input::kAppearance,
                                            AppearanceBlobs(30, 5), AppearanceBlobs(15, 6), Quick(SvmKernel::kChi2));
  EXPECT_TRUE(shape.ok()) << shape.status();
  EXPECT_TRUE(size.ok()) << size.status();
  EXPECT_TRUE(appearance.ok()) << appearance.status();
  PlaceClassifiers c(*shape, *size, *appearance);
  c.generated_by = "classifier_test \"synthetic\"";
  c.training_first_seed = 1;
  c.training_worlds = 6;
  return c;
}

const PlaceClassifiers& Synthetic() {
  static const PlaceClassifiers* c = new PlaceClassifiers(TrainSynthetic());
  return *c;
}

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("place_classifier_test_" + name);
  fs::remove_all(dir);
  return dir.string();
}

// The synthetic models saved in a fresh directory.
std::string Saved(const std::string& name) {
  const std::string dir = FreshDir(name);
  const absl::Status st = SavePlaceClassifiers(Synthetic(), dir);
  EXPECT_TRUE(st.ok()) << st;
  return dir;
}

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void Write(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

void Replace(const std::string& path, const std::string& from, const std::string& to) {
  std::string text = Read(path);
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << path;
  text.replace(at, from.size(), to);
  Write(path, text);
}

std::string Index(const std::string& dir) { return (fs::path(dir) / kIndexFileName).string(); }

TEST(PlaceClassifierTest, LearnsSyntheticClassesWithCalibratedFlooredOutputs) {
  const PlaceClassifiers& c = Synthetic();
  const PropertyClassifier& size = c.size();
  const Evaluation e = Evaluate(size, ScanBlobs({50, 50, 50, 50}, 99));
  EXPECT_GT(e.accuracy, 0.8);
  EXPECT_LT(e.log_loss, 0.6);  // uniform: ln 4 = 1.39
  EXPECT_NEAR(e.uniform_log_loss, std::log(4.0), 1e-12);
  const Evaluation a = Evaluate(c.appearance(), AppearanceBlobs(20, 98));
  EXPECT_GT(a.accuracy, 0.8);
  EXPECT_LT(a.log_loss, 0.8);  // uniform: ln 7 = 1.95
  // Every output is a distribution with no entry below the floor.
  for (const auto& x : ScanBlobs({5, 5, 5, 5}, 97).x) {
    const std::vector<double> p = size.Probabilities(x);
    EXPECT_NEAR(std::accumulate(p.begin(), p.end(), 0.0), 1.0, 1e-12);
    for (double v : p) EXPECT_GE(v, kDefaultProbabilityFloor - 1e-15);
  }
}

TEST(PlaceClassifierTest, AClassTooRareToTrainGetsTheFloor) {
  const PropertyClassifier& shape = Synthetic().shape();
  EXPECT_FALSE(shape.one_vs_rest[3].trained);
  EXPECT_EQ(shape.one_vs_rest[3].positives, 3);
  EXPECT_TRUE(shape.one_vs_rest[0].trained);
  for (const auto& x : ScanBlobs({3, 3, 3, 3}, 96).x) {
    EXPECT_DOUBLE_EQ(shape.Probabilities(x)[3], kDefaultProbabilityFloor);
  }
}

TEST(PlaceClassifierTest, TrainingIsDeterministic) {
  auto a = TrainPropertyClassifier("size", kSize, PropertyClassifier::Input::kScan, ScanBlobs({30, 30, 30, 30}, 3),
                                   ScanBlobs({10, 10, 10, 10}, 4), Quick(SvmKernel::kRbf));
  auto b = TrainPropertyClassifier("size", kSize, PropertyClassifier::Input::kScan, ScanBlobs({30, 30, 30, 30}, 3),
                                   ScanBlobs({10, 10, 10, 10}, 4), Quick(SvmKernel::kRbf));
  ASSERT_TRUE(a.ok() && b.ok());
  for (const auto& x : ScanBlobs({3, 3, 3, 3}, 95).x) EXPECT_EQ(a->Probabilities(x), b->Probabilities(x));
}

TEST(PlaceClassifierTest, TrainingRejectsBadSamples) {
  const LabelledSamples ok = ScanBlobs({10, 10, 10, 10}, 1);
  LabelledSamples label = ok;
  label.y[4] = 7;
  EXPECT_THAT(TrainPropertyClassifier("size", kSize, PropertyClassifier::Input::kScan, label, ok, Quick(SvmKernel::kRbf))
                  .status()
                  .message(),
              HasSubstr("label 7 out of range"));
  LabelledSamples ragged = ok;
  ragged.x[2].pop_back();
  EXPECT_THAT(TrainPropertyClassifier("size", kSize, PropertyClassifier::Input::kScan, ragged, ok, Quick(SvmKernel::kRbf))
                  .status()
                  .message(),
              HasSubstr("16 features, expected 17"));
  // χ² needs non-negative features.
  EXPECT_THAT(TrainPropertyClassifier("size", kSize, PropertyClassifier::Input::kScan, ok, ok, Quick(SvmKernel::kChi2))
                  .status()
                  .message(),
              HasSubstr("χ² needs finite values >= 0"));
  LabelledSamples one_group = ok;
  for (int& g : one_group.group) g = 0;
  EXPECT_THAT(
      TrainPropertyClassifier("size", kSize, PropertyClassifier::Input::kScan, one_group, ok, Quick(SvmKernel::kRbf))
          .status()
          .message(),
      HasSubstr("1 groups for 2 folds"));
  TrainOptions empty = Quick(SvmKernel::kRbf);
  empty.c_grid.clear();
  EXPECT_EQ(TrainPropertyClassifier("size", kSize, PropertyClassifier::Input::kScan, ok, ok, empty).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(PlaceClassifierTest, SaveLoadRoundTripGivesTheSameProbabilities) {
  const std::string dir = Saved("round_trip");
  absl::StatusOr<PlaceClassifiers> loaded = LoadPlaceClassifiers(dir, kNames);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->generated_by, "classifier_test \"synthetic\"");
  EXPECT_EQ(loaded->training_first_seed, 1u);
  EXPECT_EQ(loaded->training_worlds, 6);
  for (Property p : {Property::kShape, Property::kSize}) {
    for (const auto& x : ScanBlobs({4, 4, 4, 4}, 94).x) {
      const std::vector<double> want = Synthetic().property(p).Probabilities(x);
      const std::vector<double> got = loaded->property(p).Probabilities(x);
      ASSERT_EQ(want.size(), got.size());
      for (size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(got[k], want[k], 1e-9);
    }
  }
  for (const auto& x : AppearanceBlobs(3, 93).x) {
    EXPECT_EQ(loaded->appearance().Probabilities(x), Synthetic().appearance().Probabilities(x));
  }
}

TEST(PlaceClassifierTest, ClassifyFillsWhatWasObserved) {
  const PlaceClassifiers& c = Synthetic();
  absl::StatusOr<PlacePropertyProbabilities> none = c.Classify({}, {});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->shape.empty() && none->size.empty() && none->appearance.empty());

  std::mt19937_64 rng(3);
  const std::vector<AppearanceDescriptor> views = {SyntheticDescriptor(2, rng), SyntheticDescriptor(2, rng)};
  absl::StatusOr<PlacePropertyProbabilities> app = c.Classify({}, views);
  ASSERT_TRUE(app.ok()) << app.status();
  EXPECT_TRUE(app->shape.empty());
  ASSERT_EQ(app->appearance.size(), 7u);
  for (const auto& [name, p] : app->appearance) {
    if (name != "kitchen_like") {
      EXPECT_GT(app->appearance.at("kitchen_like"), p) << name;
    }
  }

  // A 360° scan of a 4 m square room.
  mapping::LaserScanSample s;
  s.angle_min_rad = -3.14159265358979;
  s.angle_increment_rad = 2.0 * 3.14159265358979 / 720;
  s.angle_max_rad = s.angle_min_rad + 719 * s.angle_increment_rad;
  s.range_min_m = 0.02;
  s.range_max_m = 5.6;
  for (int i = 0; i < 720; ++i) {
    const double a = s.angle_min_rad + i * s.angle_increment_rad;
    s.ranges_m.push_back(static_cast<float>(2.0 / std::max(std::fabs(std::cos(a)), std::fabs(std::sin(a)))));
  }
  absl::StatusOr<PlacePropertyProbabilities> both = c.Classify({{PlaceScan{{}, s}}}, views);
  ASSERT_TRUE(both.ok()) << both.status();
  EXPECT_EQ(both->shape.size(), 4u);
  EXPECT_EQ(both->size.size(), 4u);
  double sum = 0.0;
  for (const auto& [name, p] : both->size) sum += p;
  EXPECT_NEAR(sum, 1.0, 1e-12);

  avs::v1::PlaceProperties msg;
  (*msg.mutable_shape())["stale"] = 1.0;
  FillPlaceProperties(*both, &msg);
  EXPECT_EQ(msg.shape_size(), 4);
  EXPECT_FALSE(msg.shape().contains("stale"));
  EXPECT_DOUBLE_EQ(msg.appearance().at("kitchen_like"), both->appearance.at("kitchen_like"));

  absl::StatusOr<std::vector<double>> ordered = InClassOrder(both->size, kSize);
  ASSERT_TRUE(ordered.ok());
  EXPECT_DOUBLE_EQ((*ordered)[3], both->size.at("very_large"));
  EXPECT_TRUE(InClassOrder({}, kSize)->empty());
  EXPECT_THAT(InClassOrder(both->size, kShape).status().message(), HasSubstr("no probability for class 'elongated'"));

  std::vector<AppearanceDescriptor> bad = views;
  bad[1][5] = -1.0F;
  EXPECT_THAT(c.Classify({}, bad).status().message(), HasSubstr("descriptors[1]: values[5]"));
  mapping::LaserScanSample nan = s;
  nan.ranges_m[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THAT(c.Classify({{PlaceScan{{}, nan}}}, views).status().message(), HasSubstr("NaN"));
}

TEST(PlaceClassifierTest, MissingFilesAreNotFound) {
  const absl::Status none = LoadPlaceClassifiers(FreshDir("missing"), kNames).status();
  EXPECT_EQ(none.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(none.message(), HasSubstr("place_classifiers.yaml: no such file"));

  const std::string dir = Saved("missing_svm");
  fs::remove(fs::path(dir) / "size_svm.yml.gz");
  const absl::Status svm = LoadPlaceClassifiers(dir, kNames).status();
  EXPECT_EQ(svm.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(svm.message(), HasSubstr("size_svm.yml.gz: no such file"));
}

TEST(PlaceClassifierTest, ClassNamesMustBeTheKnowledges) {
  const std::string dir = Saved("names");
  PropertyClassNames other = kNames;
  other[2].back() = "closet_like";
  const absl::Status st = LoadPlaceClassifiers(dir, other).status();
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(st.message(), HasSubstr(Index(dir) + ":"));
  EXPECT_THAT(st.message(), HasSubstr("properties.appearance.classes: the classes [corridor_like"));
  EXPECT_THAT(st.message(), HasSubstr("differ from the knowledge's"));
  EXPECT_THAT(st.message(), HasSubstr("closet_like"));

  // Reordered in the file.
  Replace(Index(dir), "classes: [small, medium, large, very_large]", "classes: [medium, small, large, very_large]");
  EXPECT_THAT(LoadPlaceClassifiers(dir, kNames).status().message(), HasSubstr("properties.size.classes"));
}

struct Corruption {
  std::string name;
  std::string from;
  std::string to;
  std::string message;
};

void PrintTo(const Corruption& c, std::ostream* os) { *os << c.name; }

class PlaceClassifierCorruptIndexTest : public ::testing::TestWithParam<Corruption> {};

TEST_P(PlaceClassifierCorruptIndexTest, NamesFileLineAndKey) {
  const Corruption& c = GetParam();
  const std::string dir = Saved("corrupt_" + c.name);
  Replace(Index(dir), c.from, c.to);
  const absl::Status st = LoadPlaceClassifiers(dir, kNames).status();
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(st.message(), HasSubstr(Index(dir) + ":"));
  EXPECT_THAT(st.message(), HasSubstr(c.message));
}

INSTANTIATE_TEST_SUITE_P(
    All, PlaceClassifierCorruptIndexTest,
    ::testing::Values(
        Corruption{"syntax", "properties:\n", "properties: [\n", ""},
        Corruption{"format", "format: avs_place_classifiers_v1", "format: v0", "format: expected 'avs_place_classifiers_v1'"},
        Corruption{"unknown_key", "probability_floor:", "colour: blue\nprobability_floor:", "colour: unknown key"},
        Corruption{"floor", "probability_floor: 0.01", "probability_floor: 0.5",
                   "probability_floor: expected a number in [0, 0.1]"},
        Corruption{"kernel", "kernel: chi2", "kernel: linear", "properties.appearance.kernel: expected one of {rbf, chi2}"},
        Corruption{"feature_names", "coverage_fraction, open_fraction", "open_fraction, coverage_fraction",
                   "properties.shape.feature_names: the model was trained on other features"},
        Corruption{"feature_kind", "feature_kind: hsv_grad_hist_v1", "feature_kind: scan_features_v1",
                   "properties.appearance.feature_kind: expected 'hsv_grad_hist_v1'"},
        Corruption{"missing_platt", ", platt_a:", ", platt_x:",
                   "properties.shape.one_vs_rest.elongated.platt_a: missing required key"},
        Corruption{"orientation", "orientation: ", "orientation: 0.5, x: ", "orientation: expected 1 or -1"},
        Corruption{"missing_class", "      irregular: {trained: false, positives: 3}\n", "",
                   "properties.shape.one_vs_rest.irregular: missing required key"},
        Corruption{"svm_path", "svm_file: size_svm.yml.gz", "svm_file: ../size_svm.yml.gz",
                   "properties.size.svm_file: expected a file name in the model directory"},
        Corruption{"gamma", "gamma: 0.3", "gamma: -1", "properties.appearance.gamma: expected a number in"}),
    [](const ::testing::TestParamInfo<Corruption>& info) { return info.param.name; });

TEST(PlaceClassifierTest, FeatureScaleMustBePositive) {
  const std::string dir = Saved("scale");
  const std::string text = Read(Index(dir));
  const size_t at = text.find("feature_scale: [");
  ASSERT_NE(at, std::string::npos);
  std::string edited = text;
  edited.replace(at, std::string("feature_scale: [").size(), "feature_scale: [0, ");
  const size_t comma = edited.find(',', at + std::string("feature_scale: [0, ").size());
  edited.erase(at + std::string("feature_scale: [0, ").size(), comma + 2 - (at + std::string("feature_scale: [0, ").size()));
  Write(Index(dir), edited);
  EXPECT_THAT(LoadPlaceClassifiers(dir, kNames).status().message(),
              HasSubstr("properties.shape.feature_scale: feature_scale[0] (coverage_fraction) = 0 must be > 0"));
}

TEST(PlaceClassifierTest, BadSvmFilesNameTheFileAndNode) {
  const std::string dir = Saved("bad_svm");
  const std::string shape_svm = (fs::path(dir) / "shape_svm.yml.gz").string();
  Write(shape_svm, "this is not an OpenCV file\n");
  absl::Status st = LoadPlaceClassifiers(dir, kNames).status();
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(st.message(), HasSubstr(shape_svm));

  // The shape SVMs where the appearance SVMs should be: no node for the appearance classes.
  const std::string dir2 = Saved("swapped_svm");
  fs::copy_file(fs::path(dir2) / "shape_svm.yml.gz", fs::path(dir2) / "appearance_svm.yml.gz",
                fs::copy_options::overwrite_existing);
  st = LoadPlaceClassifiers(dir2, kNames).status();
  EXPECT_THAT(st.message(), HasSubstr("appearance_svm.yml.gz: node 'corridor_like': missing"));

  // The shape entry pointing at the size SVMs: nodes small .. very_large, none for the shape classes.
  const std::string dir3 = Saved("wrong_nodes");
  Replace(Index(dir3), "svm_file: shape_svm.yml.gz", "svm_file: size_svm.yml.gz");
  EXPECT_THAT(LoadPlaceClassifiers(dir3, kNames).status().message(),
              HasSubstr("size_svm.yml.gz: node 'elongated': missing"));

  // The index says RBF where the appearance SVMs are χ².
  const std::string dir4 = Saved("kernel");
  Replace(Index(dir4), "kernel: chi2", "kernel: rbf");
  EXPECT_THAT(LoadPlaceClassifiers(dir4, kNames).status().message(),
              HasSubstr("appearance_svm.yml.gz: node 'corridor_like': kernel"));
}

}  // namespace
}  // namespace avs::offboard::place_properties
