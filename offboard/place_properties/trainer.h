// Training and evaluating one property classifier (classifier.h) from labelled feature
// vectors; no simulator here (avs-train-place-classifiers generates the samples).
//
// Procedure (TrainPropertyClassifier):
//   1. Feature scaling from the fit samples: mean and standard deviation per feature for the
//      RBF kernel (a constant feature gets scale 1); none for χ².
//   2. Model selection: for every (C, γ) of the grids, grouped k-fold cross-validation on the
//      fit samples (samples of one world are never split across folds: places of one room are
//      strongly correlated), one-vs-rest SVMs with balanced class weights, scored by the
//      balanced accuracy (mean per-class recall) of the argmax of the oriented decision
//      values. The best pair wins; ties go to the smaller C, then the smaller γ.
//   3. The final one-vs-rest SVMs on all fit samples with the chosen pair. A class with fewer
//      than min_class_samples fit samples, or from fewer than two groups, is not trained.
//   4. Platt scaling per class on the calibration samples (other worlds than the fit samples)
//      with class-balanced weights (see classifier.h for why); a class absent from the
//      calibration samples is calibrated on the fit samples instead (optimistic, reported).
//
// Deterministic: the same samples and options give the same model. Pure; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "offboard/place_properties/classifier.h"

namespace avs::offboard::place_properties {

struct LabelledSamples {
  std::vector<std::vector<double>> x;
  std::vector<int> y;      // class index
  std::vector<int> group;  // e.g. the world the sample comes from (for grouped CV)
  size_t size() const { return y.size(); }
  void Add(std::vector<double> features, int label, int group_id);
};

struct TrainOptions {
  SvmKernel kernel = SvmKernel::kRbf;
  std::vector<double> c_grid = {0.3, 1.0, 3.0};
  std::vector<double> gamma_grid = {0.01, 0.03, 0.1};
  int cv_folds = 3;
  int min_class_samples = 10;
  bool balanced_calibration = true;
  double probability_floor = kDefaultProbabilityFloor;
  int max_svm_iterations = 20000;
};

// The defaults for a kernel. RBF (standardised scan features): the grids above. χ² (appearance
// histograms; the χ² distance of two descriptors is at most 6): C in {10, 30}, γ in {0.1, 0.3},
// where a wider search on 40 worlds found the optimum; a smaller grid because χ² SVMs on 64
// bins are the slow part of training.
TrainOptions DefaultTrainOptions(SvmKernel kernel);

struct GridPoint {
  double c = 0.0;
  double gamma = 0.0;
  double cv_balanced_accuracy = 0.0;
};

struct TrainReport {
  std::vector<GridPoint> grid;
  std::vector<std::string> untrained_classes;
  std::vector<std::string> calibrated_on_fit_samples;
};

// InvalidArgument for empty or inconsistent samples (ragged vectors, labels out of range,
// non-finite features, negative features with the χ² kernel), empty grids, or fewer folds
// than 2 / groups than folds.
absl::StatusOr<PropertyClassifier> TrainPropertyClassifier(const std::string& property,
                                                           const std::vector<std::string>& classes,
                                                           PropertyClassifier::Input input,
                                                           const LabelledSamples& fit,
                                                           const LabelledSamples& calibration,
                                                           const TrainOptions& options, TrainReport* report = nullptr);

// Held-out figures of a classifier on labelled samples.
struct Evaluation {
  int samples = 0;
  double accuracy = 0.0;           // argmax == label
  double balanced_accuracy = 0.0;  // mean recall over the classes present
  double log_loss = 0.0;           // mean −ln p(label), natural frequencies
  double balanced_log_loss = 0.0;  // the same with class-balanced weights
  double uniform_log_loss = 0.0;   // ln K: what a classifier that knows nothing scores
  std::vector<std::vector<int>> confusion;  // [true][predicted]
};
Evaluation Evaluate(const PropertyClassifier& classifier, const LabelledSamples& samples);

}  // namespace avs::offboard::place_properties
