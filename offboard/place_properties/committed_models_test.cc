// The committed models (offboard/place_properties/models) load against the shipped knowledge
// and classify places of generated worlds they were not trained on well above chance: the
// scans at corridor places say "elongated", the views in offices say "office_like". The
// held-out worlds have fixed seeds, so the test is deterministic.
#include <numeric>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/place_properties/classifier.h"
#include "offboard/place_properties/trainer.h"
#include "offboard/place_properties/training_data.h"

namespace avs::offboard::place_properties {
namespace {

using knowledge::Property;
using ::testing::StartsWith;

constexpr uint64_t kFirstSeed = 2001;
constexpr int kWorlds = 4;

struct Fixture {
  knowledge::Knowledge knowledge;
  std::optional<PlaceClassifiers> classifiers;
  Dataset data;
};

const Fixture& Get() {
  static const Fixture* f = [] {
    auto* out = new Fixture;
    absl::StatusOr<knowledge::Knowledge> k = knowledge::LoadKnowledge();
    EXPECT_TRUE(k.ok()) << k.status();
    out->knowledge = *k;
    absl::StatusOr<PlaceClassifiers> c = LoadPlaceClassifiers(kDefaultModelDir, out->knowledge);
    EXPECT_TRUE(c.ok()) << c.status();
    if (c.ok()) out->classifiers.emplace(*std::move(c));
    DatasetOptions d;
    d.first_seed = kFirstSeed;
    d.worlds = kWorlds;
    d.places_per_room = 3;
    d.views_per_place = 3;
    absl::StatusOr<Dataset> data = GenerateDataset(d, out->knowledge);
    EXPECT_TRUE(data.ok()) << data.status();
    if (data.ok()) out->data = *std::move(data);
    return out;
  }();
  return *f;
}

TEST(PlaceCommittedModelsTest, LoadAndWereNotTrainedOnTheseWorlds) {
  const Fixture& f = Get();
  ASSERT_TRUE(f.classifiers.has_value());
  EXPECT_THAT(f.classifiers->generated_by, StartsWith("avs-train-place-classifiers --out offboard/place_properties/models"));
  ASSERT_GT(f.classifiers->training_worlds, 0);
  const uint64_t first = f.classifiers->training_first_seed;
  const uint64_t end = first + static_cast<uint64_t>(f.classifiers->training_worlds);
  EXPECT_TRUE(kFirstSeed >= end || kFirstSeed + kWorlds <= first) << "retrained on the test's seeds";
  for (int p = 0; p < knowledge::kNumProperties; ++p) {
    EXPECT_EQ(f.classifiers->property(static_cast<Property>(p)).classes, f.knowledge.properties[p].classes);
  }
}

// Balanced accuracy (mean recall over the classes present) of each property on the held-out
// places, well above chance (1/4, 1/4, 1/7). The committed models measure 0.54, 0.74 and 0.75
// here (0.57, 0.76 and 0.76 on the tool's 10 evaluation worlds, README.md).
TEST(PlaceCommittedModelsTest, HeldOutAccuracyIsWellAboveChance) {
  const Fixture& f = Get();
  ASSERT_TRUE(f.classifiers.has_value());
  ASSERT_GT(f.data.places.size(), 100u);
  absl::StatusOr<PropertySamples> s = ToSamples(f.data.places);
  ASSERT_TRUE(s.ok()) << s.status();
  const double minimum[knowledge::kNumProperties] = {0.4, 0.5, 0.5};
  for (int p = 0; p < knowledge::kNumProperties; ++p) {
    const PropertyClassifier& pc = f.classifiers->property(static_cast<Property>(p));
    const Evaluation e = Evaluate(pc, s->property[p]);
    EXPECT_GT(e.balanced_accuracy, minimum[p]) << pc.property;
    EXPECT_LT(e.log_loss, 0.8 * e.uniform_log_loss) << pc.property;
  }
}

// Mean probability per class over the places `select` accepts, through the public Classify
// API on the raw scans and descriptors.
std::map<std::string, double> MeanOver(const std::function<bool(const PlaceSample&)>& select, bool one_scan,
                                       std::map<std::string, double> PlacePropertyProbabilities::* which, int* count) {
  const Fixture& f = Get();
  std::map<std::string, double> mean;
  *count = 0;
  for (const PlaceSample& s : f.data.places) {
    if (!select(s)) continue;
    absl::StatusOr<PlacePropertyProbabilities> p = f.classifiers->Classify(one_scan ? s.one_scan : s.two_scans, s.views);
    EXPECT_TRUE(p.ok()) << p.status();
    if (!p.ok()) continue;
    for (const auto& [name, v] : (*p).*which) {
      EXPECT_GE(v, kDefaultProbabilityFloor - 1e-12);
      mean[name] += v;
    }
    ++*count;
  }
  for (auto& [name, v] : mean) v /= std::max(1, *count);
  return mean;
}

void ExpectHighest(const std::map<std::string, double>& mean, const std::string& want) {
  ASSERT_TRUE(mean.contains(want));
  for (const auto& [name, v] : mean) {
    if (name != want) {
      EXPECT_GT(mean.at(want), v) << want << " vs " << name;
    }
  }
}

TEST(PlaceCommittedModelsTest, CorridorScansLookElongated) {
  const Fixture& f = Get();
  ASSERT_TRUE(f.classifiers.has_value());
  const int elongated = f.knowledge.FindClass(Property::kShape, "elongated");
  auto corridor = [&](const PlaceSample& s) { return s.category == "corridor" && s.label[0] == elongated; };
  for (bool one_scan : {true, false}) {
    int n = 0;
    const std::map<std::string, double> mean = MeanOver(corridor, one_scan, &PlacePropertyProbabilities::shape, &n);
    ASSERT_GE(n, 6);
    ExpectHighest(mean, "elongated");
    // About 0.45, with irregular (the class of L-shaped corridors, whose arms look the same)
    // second at about 0.32; chance is 0.25.
    EXPECT_GT(mean.at("elongated"), 0.35) << (one_scan ? "one scan" : "two scans");
  }
}

TEST(PlaceCommittedModelsTest, OfficeViewsLookOfficeLike) {
  const Fixture& f = Get();
  ASSERT_TRUE(f.classifiers.has_value());
  int n = 0;
  const std::map<std::string, double> mean = MeanOver([](const PlaceSample& s) { return s.category == "office"; },
                                                      /*one_scan=*/true, &PlacePropertyProbabilities::appearance, &n);
  ASSERT_GE(n, 20);
  ExpectHighest(mean, "office_like");
  EXPECT_GT(mean.at("office_like"), 2.0 / 7.0);
  // And the outputs are distributions.
  EXPECT_NEAR(std::accumulate(mean.begin(), mean.end(), 0.0, [](double a, const auto& kv) { return a + kv.second; }),
              1.0, 1e-9);
}

TEST(PlaceCommittedModelsTest, FillsThePlaceMapMessage) {
  const Fixture& f = Get();
  ASSERT_TRUE(f.classifiers.has_value());
  ASSERT_FALSE(f.data.places.empty());
  const PlaceSample& s = f.data.places.front();
  absl::StatusOr<PlacePropertyProbabilities> p = f.classifiers->Classify(s.two_scans, s.views);
  ASSERT_TRUE(p.ok()) << p.status();
  avs::v1::PlaceProperties msg;
  FillPlaceProperties(*p, &msg);
  EXPECT_EQ(msg.shape_size(), 4);
  EXPECT_EQ(msg.size_size(), 4);
  EXPECT_EQ(msg.appearance_size(), 7);
  absl::StatusOr<std::vector<double>> evidence =
      InClassOrder(p->appearance, f.knowledge.property(Property::kAppearance).classes);
  ASSERT_TRUE(evidence.ok());
  EXPECT_EQ(evidence->size(), 7u);
}

}  // namespace
}  // namespace avs::offboard::place_properties
