#include "offboard/place_properties/trainer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "absl/strings/str_cat.h"
#include "offboard/place_properties/calibration.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::place_properties {
namespace {

absl::Status CheckSamples(const LabelledSamples& s, size_t dims, size_t num_classes, SvmKernel kernel,
                          const std::string& what) {
  if (s.x.size() != s.y.size() || s.group.size() != s.y.size()) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": ", s.x.size(), " feature vectors, ", s.y.size(),
                                                   " labels, ", s.group.size(), " groups"));
  }
  for (size_t i = 0; i < s.size(); ++i) {
    if (s.x[i].size() != dims) {
      return absl::InvalidArgumentError(absl::StrCat(what, "[", i, "]: ", s.x[i].size(), " features, expected ", dims));
    }
    if (s.y[i] < 0 || s.y[i] >= static_cast<int>(num_classes)) {
      return absl::InvalidArgumentError(absl::StrCat(what, "[", i, "]: label ", s.y[i], " out of range"));
    }
    for (double v : s.x[i]) {
      if (!std::isfinite(v) || (kernel == SvmKernel::kChi2 && v < 0.0)) {
        return absl::InvalidArgumentError(absl::StrCat(what, "[", i, "]: feature value ", v,
                                                       kernel == SvmKernel::kChi2 ? " (χ² needs finite values >= 0)"
                                                                                  : " is not finite"));
      }
    }
  }
  return absl::OkStatus();
}

// Rows `rows` of the samples, scaled, as a CV_32F matrix.
cv::Mat ScaledMatrix(const LabelledSamples& s, const std::vector<size_t>& rows, const std::vector<double>& mean,
                     const std::vector<double>& scale) {
  cv::Mat m(static_cast<int>(rows.size()), static_cast<int>(mean.size()), CV_32F);
  for (size_t r = 0; r < rows.size(); ++r) {
    for (size_t j = 0; j < mean.size(); ++j) {
      m.at<float>(static_cast<int>(r), static_cast<int>(j)) = static_cast<float>((s.x[rows[r]][j] - mean[j]) / scale[j]);
    }
  }
  return m;
}

std::vector<size_t> AllRows(const LabelledSamples& s) {
  std::vector<size_t> rows(s.size());
  for (size_t i = 0; i < rows.size(); ++i) rows[i] = i;
  return rows;
}

struct Binary {
  cv::Ptr<cv::ml::SVM> svm;
  double orientation = 1.0;
};

// A class-vs-rest C-SVM with balanced class weights on the rows of `x` (CV_32F).
Binary TrainBinary(const cv::Mat& x, const std::vector<bool>& positive, double c, double gamma,
                   const TrainOptions& options) {
  const int n = x.rows;
  cv::Mat labels(n, 1, CV_32S);
  int n_pos = 0;
  for (int i = 0; i < n; ++i) {
    labels.at<int>(i) = positive[static_cast<size_t>(i)] ? 1 : -1;
    n_pos += positive[static_cast<size_t>(i)] ? 1 : 0;
  }
  const int n_neg = n - n_pos;
  cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(options.kernel == SvmKernel::kRbf ? cv::ml::SVM::RBF : cv::ml::SVM::CHI2);
  svm->setC(c);
  svm->setGamma(gamma);
  // Weights per class in ascending label order (-1, +1), multiplying C.
  cv::Mat weights = (cv::Mat_<double>(2, 1) << 0.5 * n / std::max(1, n_neg), 0.5 * n / std::max(1, n_pos));
  svm->setClassWeights(weights);
  svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS,
                                        options.max_svm_iterations, 1e-3));
  svm->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, labels));
  Binary b{svm, 1.0};
  // OpenCV's sign convention for the raw decision value is not documented: read it off a
  // sample whose value is not 0, comparing with the predicted label.
  cv::Mat raw, predicted;
  svm->predict(x, raw, cv::ml::StatModel::RAW_OUTPUT);
  svm->predict(x, predicted);
  for (int i = 0; i < n; ++i) {
    const float f = raw.at<float>(i);
    if (f == 0.0F) continue;
    const bool says_positive = predicted.at<float>(i) > 0.0F;
    b.orientation = (f > 0.0F) == says_positive ? 1.0 : -1.0;
    break;
  }
  return b;
}

std::vector<double> Oriented(const Binary& b, const cv::Mat& x) {
  cv::Mat raw;
  b.svm->predict(x, raw, cv::ml::StatModel::RAW_OUTPUT);
  std::vector<double> f(static_cast<size_t>(x.rows));
  for (int i = 0; i < x.rows; ++i) f[static_cast<size_t>(i)] = b.orientation * raw.at<float>(i);
  return f;
}

// Which classes can be trained from `rows` of the samples.
std::vector<bool> Trainable(const LabelledSamples& s, const std::vector<size_t>& rows, size_t num_classes,
                            int min_samples) {
  std::vector<int> count(num_classes, 0);
  std::vector<std::set<int>> groups(num_classes);
  for (size_t r : rows) {
    ++count[static_cast<size_t>(s.y[r])];
    groups[static_cast<size_t>(s.y[r])].insert(s.group[r]);
  }
  std::vector<bool> ok(num_classes);
  for (size_t k = 0; k < num_classes; ++k) ok[k] = count[k] >= min_samples && groups[k].size() >= 2;
  return ok;
}

// Mean recall over the classes present in `truth`.
double BalancedAccuracy(const std::vector<int>& truth, const std::vector<int>& predicted, size_t num_classes) {
  std::vector<int> n(num_classes, 0), hit(num_classes, 0);
  for (size_t i = 0; i < truth.size(); ++i) {
    ++n[static_cast<size_t>(truth[i])];
    hit[static_cast<size_t>(truth[i])] += predicted[i] == truth[i] ? 1 : 0;
  }
  double sum = 0.0;
  int present = 0;
  for (size_t k = 0; k < num_classes; ++k) {
    if (n[k] == 0) continue;
    sum += static_cast<double>(hit[k]) / n[k];
    ++present;
  }
  return present > 0 ? sum / present : 0.0;
}

int ArgMax(const std::vector<double>& v) {
  return static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin());
}

// Grouped k-fold CV balanced accuracy of one (C, γ).
double CrossValidate(const LabelledSamples& fit, const std::vector<int>& fold, int folds, size_t num_classes,
                     const std::vector<double>& mean, const std::vector<double>& scale, double c, double gamma,
                     const TrainOptions& options) {
  std::vector<int> truth, predicted;
  for (int k = 0; k < folds; ++k) {
    std::vector<size_t> train_rows, test_rows;
    for (size_t i = 0; i < fit.size(); ++i) (fold[i] == k ? test_rows : train_rows).push_back(i);
    if (test_rows.empty() || train_rows.empty()) continue;
    const cv::Mat xtr = ScaledMatrix(fit, train_rows, mean, scale);
    const cv::Mat xte = ScaledMatrix(fit, test_rows, mean, scale);
    const std::vector<bool> trainable = Trainable(fit, train_rows, num_classes, options.min_class_samples);
    std::vector<std::vector<double>> scores(test_rows.size(),
                                            std::vector<double>(num_classes, -std::numeric_limits<double>::infinity()));
    for (size_t cls = 0; cls < num_classes; ++cls) {
      if (!trainable[cls]) continue;
      std::vector<bool> positive(train_rows.size());
      for (size_t r = 0; r < train_rows.size(); ++r) positive[r] = fit.y[train_rows[r]] == static_cast<int>(cls);
      const std::vector<double> f = Oriented(TrainBinary(xtr, positive, c, gamma, options), xte);
      for (size_t r = 0; r < test_rows.size(); ++r) scores[r][cls] = f[r];
    }
    for (size_t r = 0; r < test_rows.size(); ++r) {
      truth.push_back(fit.y[test_rows[r]]);
      predicted.push_back(ArgMax(scores[r]));
    }
  }
  return BalancedAccuracy(truth, predicted, num_classes);
}

// Class-balanced weights: every class present has the same total weight, summing to n.
std::vector<double> BalancedWeights(const std::vector<int>& y, size_t num_classes) {
  std::vector<int> count(num_classes, 0);
  for (int v : y) ++count[static_cast<size_t>(v)];
  int present = 0;
  for (int c : count) present += c > 0 ? 1 : 0;
  std::vector<double> w(y.size(), 1.0);
  for (size_t i = 0; i < y.size(); ++i) {
    w[i] = static_cast<double>(y.size()) / (present * count[static_cast<size_t>(y[i])]);
  }
  return w;
}

}  // namespace

TrainOptions DefaultTrainOptions(SvmKernel kernel) {
  TrainOptions o;
  o.kernel = kernel;
  if (kernel == SvmKernel::kChi2) {
    o.c_grid = {10.0, 30.0};
    o.gamma_grid = {0.1, 0.3};
  }
  return o;
}

void LabelledSamples::Add(std::vector<double> features, int label, int group_id) {
  x.push_back(std::move(features));
  y.push_back(label);
  group.push_back(group_id);
}

absl::StatusOr<PropertyClassifier> TrainPropertyClassifier(const std::string& property,
                                                           const std::vector<std::string>& classes,
                                                           PropertyClassifier::Input input,
                                                           const LabelledSamples& fit,
                                                           const LabelledSamples& calibration,
                                                           const TrainOptions& options, TrainReport* report) {
  if (classes.size() < 2) return absl::InvalidArgumentError(property + ": needs at least two classes");
  if (fit.size() == 0) return absl::InvalidArgumentError(property + ": no fit samples");
  if (options.c_grid.empty() || options.gamma_grid.empty()) return absl::InvalidArgumentError(property + ": empty grid");
  for (double v : options.c_grid) {
    if (!(v > 0.0) || !std::isfinite(v)) return absl::InvalidArgumentError(property + ": C values must be > 0");
  }
  for (double v : options.gamma_grid) {
    if (!(v > 0.0) || !std::isfinite(v)) return absl::InvalidArgumentError(property + ": gamma values must be > 0");
  }
  if (options.cv_folds < 2) return absl::InvalidArgumentError(property + ": cv_folds must be >= 2");
  const size_t dims = fit.x.front().size();
  if (dims == 0) return absl::InvalidArgumentError(property + ": no features");
  AVS_RETURN_IF_ERROR(CheckSamples(fit, dims, classes.size(), options.kernel, property + " fit samples"));
  AVS_RETURN_IF_ERROR(CheckSamples(calibration, dims, classes.size(), options.kernel, property + " calibration samples"));

  // Folds by group: the sorted distinct groups dealt round-robin.
  std::map<int, int> group_rank;
  for (int g : fit.group) group_rank.emplace(g, 0);
  if (static_cast<int>(group_rank.size()) < options.cv_folds) {
    return absl::InvalidArgumentError(absl::StrCat(property, ": ", group_rank.size(), " groups for ", options.cv_folds,
                                                   " folds"));
  }
  int rank = 0;
  for (auto& [g, r] : group_rank) r = rank++;
  std::vector<int> fold(fit.size());
  for (size_t i = 0; i < fit.size(); ++i) fold[i] = group_rank[fit.group[i]] % options.cv_folds;

  PropertyClassifier pc;
  pc.property = property;
  pc.classes = classes;
  pc.input = input;
  pc.kernel = options.kernel;
  pc.probability_floor = options.probability_floor;
  pc.feature_mean.assign(dims, 0.0);
  pc.feature_scale.assign(dims, 1.0);
  if (options.kernel == SvmKernel::kRbf) {
    for (size_t j = 0; j < dims; ++j) {
      double s = 0.0, s2 = 0.0;
      for (const auto& x : fit.x) s += x[j], s2 += x[j] * x[j];
      const double m = s / fit.size();
      const double sd = std::sqrt(std::max(0.0, s2 / fit.size() - m * m));
      pc.feature_mean[j] = m;
      pc.feature_scale[j] = sd > 1e-12 ? sd : 1.0;
    }
  }

  TrainReport local;
  TrainReport& rep = report != nullptr ? *report : local;
  rep = {};
  double best = -1.0;
  for (double c : options.c_grid) {
    for (double g : options.gamma_grid) {
      const double score =
          CrossValidate(fit, fold, options.cv_folds, classes.size(), pc.feature_mean, pc.feature_scale, c, g, options);
      rep.grid.push_back({c, g, score});
      if (score > best + 1e-12 || (std::fabs(score - best) <= 1e-12 && (c < pc.c || (c == pc.c && g < pc.gamma)))) {
        best = score;
        pc.c = c;
        pc.gamma = g;
      }
    }
  }

  const std::vector<size_t> fit_rows = AllRows(fit);
  const cv::Mat x_fit = ScaledMatrix(fit, fit_rows, pc.feature_mean, pc.feature_scale);
  const cv::Mat x_cal = ScaledMatrix(calibration, AllRows(calibration), pc.feature_mean, pc.feature_scale);
  const std::vector<bool> trainable = Trainable(fit, fit_rows, classes.size(), options.min_class_samples);
  const std::vector<double> w_cal = options.balanced_calibration ? BalancedWeights(calibration.y, classes.size())
                                                                 : std::vector<double>(calibration.size(), 1.0);
  const std::vector<double> w_fit = options.balanced_calibration ? BalancedWeights(fit.y, classes.size())
                                                                 : std::vector<double>(fit.size(), 1.0);
  pc.one_vs_rest.assign(classes.size(), {});
  for (size_t cls = 0; cls < classes.size(); ++cls) {
    OneVsRest& o = pc.one_vs_rest[cls];
    for (int v : fit.y) o.positives += v == static_cast<int>(cls) ? 1 : 0;
    if (!trainable[cls]) {
      rep.untrained_classes.push_back(classes[cls]);
      continue;
    }
    std::vector<bool> positive(fit.size());
    for (size_t i = 0; i < fit.size(); ++i) positive[i] = fit.y[i] == static_cast<int>(cls);
    const Binary b = TrainBinary(x_fit, positive, pc.c, pc.gamma, options);
    o.trained = true;
    o.svm = b.svm;
    o.orientation = b.orientation;
    std::vector<bool> cal_positive(calibration.size());
    bool any_pos = false, any_neg = false;
    for (size_t i = 0; i < calibration.size(); ++i) {
      cal_positive[i] = calibration.y[i] == static_cast<int>(cls);
      (cal_positive[i] ? any_pos : any_neg) = true;
    }
    absl::StatusOr<PlattSigmoid> platt;
    if (any_pos && any_neg) {
      platt = FitPlatt(Oriented(b, x_cal), cal_positive, w_cal);
    } else {
      rep.calibrated_on_fit_samples.push_back(classes[cls]);
      platt = FitPlatt(Oriented(b, x_fit), positive, w_fit);
    }
    if (!platt.ok()) return absl::InternalError(absl::StrCat(property, "/", classes[cls], ": ", platt.status().message()));
    o.platt_a = platt->a;
    o.platt_b = platt->b;
  }
  return pc;
}

Evaluation Evaluate(const PropertyClassifier& classifier, const LabelledSamples& samples) {
  Evaluation e;
  const size_t k = classifier.classes.size();
  e.samples = static_cast<int>(samples.size());
  e.uniform_log_loss = std::log(static_cast<double>(k));
  e.confusion.assign(k, std::vector<int>(k, 0));
  if (samples.size() == 0) return e;
  std::vector<std::vector<double>> probabilities;
  std::vector<int> predicted;
  int correct = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    probabilities.push_back(classifier.Probabilities(samples.x[i]));
    predicted.push_back(ArgMax(probabilities.back()));
    correct += predicted.back() == samples.y[i] ? 1 : 0;
    ++e.confusion[static_cast<size_t>(samples.y[i])][static_cast<size_t>(predicted.back())];
  }
  e.accuracy = static_cast<double>(correct) / samples.size();
  e.balanced_accuracy = BalancedAccuracy(samples.y, predicted, k);
  e.log_loss = LogLoss(probabilities, samples.y);
  e.balanced_log_loss = LogLoss(probabilities, samples.y, BalancedWeights(samples.y, k));
  return e;
}

}  // namespace avs::offboard::place_properties
