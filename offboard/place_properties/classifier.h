// The place-property classifiers of paper §VI-B: one classifier per property (shape and size
// from the laser, appearance from the camera) that turns a place's features into a probability
// over the property's classes — the soft evidence the chain-graph model (offboard/semantics)
// attaches to the place's property variables. Class names and order are the knowledge's
// (offboard/knowledge/learned.yaml `properties.<p>.classes`, annotate.h).
//
// Model ("a separate SVM model is trained for each spatial property", §VI-B): per property,
// one-versus-rest C-SVMs from OpenCV ml, one per class — RBF kernel on standardised scan
// features (scan_features.h) for shape and size, χ² kernel on the raw appearance histogram
// (appearance_features.h; χ² is the usual kernel for L1-normalised histograms) — with C and γ
// chosen by grouped cross-validation. Each SVM's signed distance to its hyperplane is turned
// into a probability by Platt scaling fitted on held-out worlds (calibration.h); the per-class
// probabilities are normalised and floored at `probability_floor` (default 0.01) so that the
// chain graph never receives a hard zero.
//
// Calibration target: by default the Platt fit weights every class equally (class-balanced),
// so the outputs are p(class | features) under a *uniform* class prior, i.e. proportional to
// the likelihood p(features | class). That is what virtual evidence on a property variable
// must be: the model already holds the prior over classes through p(class | room category)
// and p(category); posteriors under the training set's own class frequencies would count that
// prior twice. (The one-vs-rest SVMs are trained with balanced class weights for the same
// reason.) A class with too few training samples gets no SVM: its score is 0, hence the floor.
//
// Model files (directory layout, written by SavePlaceClassifiers / avs-train-place-classifiers):
//   place_classifiers.yaml   our index: format, probability floor, and per property its
//                            classes, feature kind and names, kernel, C, γ, feature scaling,
//                            the SVM file, and per class whether it was trained, the
//                            orientation of its decision value and its Platt A, B;
//   <property>_svm.yml.gz    OpenCV FileStorage (gzip'd YAML) with one SVM per trained class,
//                            stored under the class name.
// Loading validates everything and reports the first problem as an absl::Status naming the
// file (and line, column and key for the index; the node for the SVM files): NotFound for a
// missing file, InvalidArgument for malformed content, unknown or missing keys, class names
// that differ from the knowledge's, features the library does not compute, or an SVM whose
// kernel or input size disagrees with the index.
//
// Thread-safety: a loaded PlaceClassifiers is not modified by Classify, which may run
// concurrently (OpenCV's SVM::predict is a const method that works in local buffers).
#pragma once

#include <array>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "avs/v1/map.pb.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/place_properties/appearance_features.h"
#include "offboard/place_properties/scan_features.h"
#include "opencv2/ml.hpp"

namespace avs::offboard::place_properties {

inline constexpr char kIndexFileName[] = "place_classifiers.yaml";
inline constexpr char kIndexFormat[] = "avs_place_classifiers_v1";
inline constexpr char kScanFeatureKind[] = "scan_features_v1";
inline constexpr double kDefaultProbabilityFloor = 0.01;
// The committed models, relative to the repository root.
inline constexpr char kDefaultModelDir[] = "offboard/place_properties/models";

enum class SvmKernel { kRbf, kChi2 };
std::string KernelName(SvmKernel kernel);  // "rbf", "chi2"

// One class's one-versus-rest SVM and its calibration.
struct OneVsRest {
  bool trained = false;
  int positives = 0;         // training samples of the class (provenance)
  double orientation = 1.0;  // ±1: orientation · raw decision value > 0 on the class's side
  double platt_a = 0.0;
  double platt_b = 0.0;
  cv::Ptr<cv::ml::SVM> svm;  // null unless trained
};

class PropertyClassifier {
 public:
  // Which input the property takes: the scan features or an appearance descriptor.
  enum class Input { kScan, kAppearance };

  std::string property;              // "shape", "size", "appearance"
  std::vector<std::string> classes;  // knowledge order
  Input input = Input::kScan;
  SvmKernel kernel = SvmKernel::kRbf;
  double c = 1.0;
  double gamma = 1.0;
  // x_scaled = (x − mean) / scale, per feature (mean 0, scale 1 for the χ² kernel).
  std::vector<double> feature_mean;
  std::vector<double> feature_scale;
  std::vector<OneVsRest> one_vs_rest;  // per class
  double probability_floor = kDefaultProbabilityFloor;

  int feature_length() const { return static_cast<int>(feature_mean.size()); }
  // Oriented decision values per class (−inf for untrained classes) of an unscaled feature
  // vector. `x` must hold feature_length() values: anything else is a programmer error and
  // aborts (Classify checks what it passes).
  std::vector<double> DecisionValues(std::span<const double> x) const;
  // Calibrated, normalised, floored probabilities in `classes` order.
  std::vector<double> Probabilities(std::span<const double> x) const;
};

// Class name → probability, one map per property. A property that was not observed (no scans;
// no descriptors) has an empty map.
struct PlacePropertyProbabilities {
  std::map<std::string, double> shape;
  std::map<std::string, double> size;
  std::map<std::string, double> appearance;
};

class PlaceClassifiers {
 public:
  PlaceClassifiers(PropertyClassifier shape, PropertyClassifier size, PropertyClassifier appearance);

  // Shape and size from `scans` (empty maps if there are none), appearance from the mean of
  // `descriptors` (empty map if there are none). InvalidArgument for invalid scans or
  // descriptors (scan_features.h, appearance_features.h).
  absl::StatusOr<PlacePropertyProbabilities> Classify(const ScanFeaturesInput& scans,
                                                      std::span<const AppearanceDescriptor> descriptors) const;

  const PropertyClassifier& shape() const { return shape_; }
  const PropertyClassifier& size() const { return size_; }
  const PropertyClassifier& appearance() const { return appearance_; }
  // By knowledge::Property.
  const PropertyClassifier& property(knowledge::Property p) const;

  std::string generated_by;  // the command that trained the models (provenance)
  // The world seeds the models were trained on, [first, first + count) (count 0: unknown), so
  // that an evaluation can refuse to use them as held-out worlds.
  uint64_t training_first_seed = 0;
  int training_worlds = 0;

 private:
  PropertyClassifier shape_, size_, appearance_;
};

// Expected class names per property, in knowledge::Property order.
using PropertyClassNames = std::array<std::vector<std::string>, knowledge::kNumProperties>;
PropertyClassNames ClassNamesOf(const knowledge::Knowledge& knowledge);

// Loads `dir` (see the header comment) and checks the class names against `expected`.
absl::StatusOr<PlaceClassifiers> LoadPlaceClassifiers(const std::string& dir, const PropertyClassNames& expected);
absl::StatusOr<PlaceClassifiers> LoadPlaceClassifiers(const std::string& dir, const knowledge::Knowledge& knowledge);

// Writes the index and the SVM files into `dir` (created if missing). Internal on I/O errors.
absl::Status SavePlaceClassifiers(const PlaceClassifiers& classifiers, const std::string& dir);

// The probabilities as avs.v1.PlaceProperties (replacing its maps).
void FillPlaceProperties(const PlacePropertyProbabilities& p, avs::v1::PlaceProperties* out);
// A map in the order of `classes` (the semantic model's evidence vectors): empty for an empty
// map, InvalidArgument if a class is missing or the map holds other names.
absl::StatusOr<std::vector<double>> InClassOrder(const std::map<std::string, double>& p,
                                                 const std::vector<std::string>& classes);

}  // namespace avs::offboard::place_properties
