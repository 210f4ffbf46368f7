#include "offboard/place_properties/classifier.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "offboard/place_properties/calibration.h"
#include "onboard/common/config.h"
#include "onboard/common/status_macros.h"
#include "opencv2/core.hpp"

namespace avs::offboard::place_properties {
namespace {

using knowledge::Property;

constexpr double kMaxProbabilityFloor = 0.1;  // below 1/K for every property (K <= 7 here)

std::string SvmFileName(const std::string& property) { return property + "_svm.yml.gz"; }

std::string InputKind(PropertyClassifier::Input input) {
  return input == PropertyClassifier::Input::kScan ? kScanFeatureKind : onboard::perception::kAppearanceDescriptorKind;
}

// The shortest of %.15g .. %.17g that reads back as the same double.
std::string Num(double v) {
  for (int precision = 15; precision < 17; ++precision) {
    const std::string s = absl::StrFormat("%.*g", precision, v);
    if (std::strtod(s.c_str(), nullptr) == v) return s;
  }
  return absl::StrFormat("%.17g", v);
}

std::string NumList(const std::vector<double>& v) {
  std::vector<std::string> parts;
  parts.reserve(v.size());
  for (double x : v) parts.push_back(Num(x));
  return absl::StrCat("[", absl::StrJoin(parts, ", "), "]");
}

std::string Bracketed(const std::vector<std::string>& names) { return absl::StrCat("[", absl::StrJoin(names, ", "), "]"); }

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

// The feature names a property's input has, in vector order.
std::vector<std::string> FeatureNamesOf(PropertyClassifier::Input input) {
  if (input == PropertyClassifier::Input::kScan) return ScanFeatureNames();
  std::vector<std::string> names;
  for (int i = 0; i < kAppearanceFeatureLength; ++i) names.push_back(absl::StrCat("d", i));
  return names;
}

// Reads one property's entry of the index (everything but the SVMs).
void ReadProperty(common::ConfigReader& r, const std::string& property, const std::vector<std::string>& expected,
                  PropertyClassifier* out, std::string* svm_file) {
  out->property = property;
  out->input = property == knowledge::kPropertyNames[static_cast<int>(Property::kAppearance)]
                   ? PropertyClassifier::Input::kAppearance
                   : PropertyClassifier::Input::kScan;
  r.Required("classes", &out->classes);
  if (r.ok() && out->classes != expected) {
    r.Error("classes", absl::StrCat("the classes ", Bracketed(out->classes), " differ from the knowledge's ",
                                    Bracketed(expected), " (retrain the models for this knowledge)"));
  }
  std::string kind;
  r.Required("feature_kind", &kind);
  const std::string want_kind = InputKind(out->input);
  if (r.ok() && kind != want_kind) {
    r.Error("feature_kind", absl::StrCat("expected '", want_kind, "' for ", property, ", got '", kind, "'"));
  }
  std::vector<std::string> names;
  r.Required("feature_names", &names);
  if (r.ok() && names != FeatureNamesOf(out->input)) {
    r.Error("feature_names", absl::StrCat("the model was trained on other features than this library computes: ",
                                          Bracketed(names), " vs ", Bracketed(FeatureNamesOf(out->input))));
  }
  std::string kernel;
  r.Required("kernel", &kernel);
  if (r.ok()) {
    if (kernel == "rbf") {
      out->kernel = SvmKernel::kRbf;
    } else if (kernel == "chi2") {
      out->kernel = SvmKernel::kChi2;
    } else {
      r.Error("kernel", absl::StrCat("expected one of {rbf, chi2}, got '", kernel, "'"));
    }
  }
  r.Required("c", &out->c, common::Range::Positive());
  r.Required("gamma", &out->gamma, common::Range::Positive());
  r.Required("feature_mean", &out->feature_mean);
  r.Required("feature_scale", &out->feature_scale);
  if (r.ok() && out->feature_mean.size() != names.size()) {
    r.Error("feature_mean", absl::StrCat(out->feature_mean.size(), " values for ", names.size(), " features"));
  }
  if (r.ok() && out->feature_scale.size() != names.size()) {
    r.Error("feature_scale", absl::StrCat(out->feature_scale.size(), " values for ", names.size(), " features"));
  }
  for (size_t i = 0; r.ok() && i < out->feature_scale.size(); ++i) {
    if (!(out->feature_scale[i] > 0.0)) {
      r.Error("feature_scale", absl::StrFormat("feature_scale[%d] (%s) = %g must be > 0", i, names[i],
                                               out->feature_scale[i]));
    }
  }
  r.Required("svm_file", svm_file);
  if (r.ok() && (svm_file->empty() || svm_file->find('/') != std::string::npos)) {
    r.Error("svm_file", "expected a file name in the model directory");
  }
  out->one_vs_rest.assign(out->classes.size(), {});
  r.Section("one_vs_rest", true, [&](common::ConfigReader& s) {
    for (size_t k = 0; k < out->classes.size() && s.ok(); ++k) {
      OneVsRest& o = out->one_vs_rest[k];
      s.Section(out->classes[k], true, [&](common::ConfigReader& c) {
        c.Required("trained", &o.trained);
        c.Required("positives", &o.positives, common::Range::AtLeast(0));
        if (!c.ok() || !o.trained) return;
        c.Required("orientation", &o.orientation);
        if (c.ok() && o.orientation != 1.0 && o.orientation != -1.0) c.Error("orientation", "expected 1 or -1");
        c.Required("platt_a", &o.platt_a);
        c.Required("platt_b", &o.platt_b);
      });
    }
  });
}

// Loads the trained SVMs of one property from its FileStorage file.
absl::Status LoadSvms(const std::string& path, PropertyClassifier* pc) {
  if (!std::filesystem::exists(path)) return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) return absl::InvalidArgumentError(absl::StrCat(path, ": cannot be read as an OpenCV FileStorage"));
    for (size_t k = 0; k < pc->classes.size(); ++k) {
      OneVsRest& o = pc->one_vs_rest[k];
      if (!o.trained) continue;
      const std::string& name = pc->classes[k];
      const cv::FileNode node = fs[name];
      if (node.empty() || !node.isMap()) {
        return absl::InvalidArgumentError(absl::StrCat(path, ": node '", name, "': missing (the index says it is trained)"));
      }
      cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
      svm->read(node);
      const int want_kernel = pc->kernel == SvmKernel::kRbf ? cv::ml::SVM::RBF : cv::ml::SVM::CHI2;
      if (!svm->isTrained() || !svm->isClassifier() || svm->getSupportVectors().empty()) {
        return absl::InvalidArgumentError(absl::StrCat(path, ": node '", name, "': not a trained SVM classifier"));
      }
      if (svm->getKernelType() != want_kernel) {
        return absl::InvalidArgumentError(absl::StrCat(path, ": node '", name, "': kernel ", svm->getKernelType(),
                                                       ", the index says ", KernelName(pc->kernel)));
      }
      if (svm->getVarCount() != pc->feature_length()) {
        return absl::InvalidArgumentError(absl::StrCat(path, ": node '", name, "': takes ", svm->getVarCount(),
                                                       " features, the index lists ", pc->feature_length()));
      }
      o.svm = svm;
    }
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": malformed SVM file: ", e.msg));
  }
  return absl::OkStatus();
}

absl::Status WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return absl::InternalError(absl::StrCat("cannot write ", path));
  return absl::OkStatus();
}

std::map<std::string, double> AsMap(const std::vector<std::string>& classes, const std::vector<double>& p) {
  std::map<std::string, double> m;
  for (size_t k = 0; k < classes.size(); ++k) m[classes[k]] = p[k];
  return m;
}

}  // namespace

std::string KernelName(SvmKernel kernel) { return kernel == SvmKernel::kRbf ? "rbf" : "chi2"; }

std::vector<double> PropertyClassifier::DecisionValues(std::span<const double> x) const {
  if (x.size() != feature_mean.size() || feature_scale.size() != feature_mean.size()) {
    std::fprintf(stderr, "PropertyClassifier(%s): %zu features for a model of %zu\n", property.c_str(), x.size(),
                 feature_mean.size());
    std::abort();  // a programmer error (Classify checks the sizes of what it passes)
  }
  cv::Mat sample(1, feature_length(), CV_32F);
  for (int i = 0; i < feature_length(); ++i) {
    const double v = x[static_cast<size_t>(i)];
    sample.at<float>(0, i) = static_cast<float>((v - feature_mean[static_cast<size_t>(i)]) /
                                                feature_scale[static_cast<size_t>(i)]);
  }
  std::vector<double> f(classes.size(), -std::numeric_limits<double>::infinity());
  for (size_t k = 0; k < classes.size(); ++k) {
    const OneVsRest& o = one_vs_rest[k];
    if (!o.trained || o.svm.empty()) continue;
    f[k] = o.orientation * o.svm->predict(sample, cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
  }
  return f;
}

std::vector<double> PropertyClassifier::Probabilities(std::span<const double> x) const {
  const std::vector<double> f = DecisionValues(x);
  std::vector<double> p(classes.size(), 0.0);
  for (size_t k = 0; k < classes.size(); ++k) {
    if (std::isfinite(f[k])) p[k] = PlattSigmoid{one_vs_rest[k].platt_a, one_vs_rest[k].platt_b}(f[k]);
  }
  FloorAndNormalise(probability_floor, &p);
  return p;
}

PlaceClassifiers::PlaceClassifiers(PropertyClassifier shape, PropertyClassifier size, PropertyClassifier appearance)
    : shape_(std::move(shape)), size_(std::move(size)), appearance_(std::move(appearance)) {}

const PropertyClassifier& PlaceClassifiers::property(knowledge::Property p) const {
  switch (p) {
    case Property::kShape:
      return shape_;
    case Property::kSize:
      return size_;
    case Property::kAppearance:
      break;
  }
  return appearance_;
}

absl::StatusOr<PlacePropertyProbabilities> PlaceClassifiers::Classify(
    const ScanFeaturesInput& scans, std::span<const AppearanceDescriptor> descriptors) const {
  PlacePropertyProbabilities out;
  if (!scans.scans.empty()) {
    AVS_ASSIGN_OR_RETURN(const ScanFeatures f, ComputeScanFeatures(scans));
    const std::array<double, kNumScanFeatures> x = f.AsVector();
    for (const PropertyClassifier* pc : {&shape_, &size_}) {
      if (pc->feature_length() != kNumScanFeatures) {
        return absl::FailedPreconditionError(absl::StrCat(pc->property, " classifier takes ", pc->feature_length(),
                                                          " features, the scan gives ", kNumScanFeatures));
      }
    }
    out.shape = AsMap(shape_.classes, shape_.Probabilities(x));
    out.size = AsMap(size_.classes, size_.Probabilities(x));
  }
  if (!descriptors.empty()) {
    AVS_ASSIGN_OR_RETURN(const AppearanceDescriptor mean, MeanDescriptor(descriptors));
    if (appearance_.feature_length() != kAppearanceFeatureLength) {
      return absl::FailedPreconditionError(absl::StrCat("appearance classifier takes ", appearance_.feature_length(),
                                                        " features, descriptors have ", kAppearanceFeatureLength));
    }
    const std::vector<double> x(mean.begin(), mean.end());
    out.appearance = AsMap(appearance_.classes, appearance_.Probabilities(x));
  }
  return out;
}

PropertyClassNames ClassNamesOf(const knowledge::Knowledge& k) {
  PropertyClassNames names;
  for (int p = 0; p < knowledge::kNumProperties; ++p) names[static_cast<size_t>(p)] = k.properties[static_cast<size_t>(p)].classes;
  return names;
}

absl::StatusOr<PlaceClassifiers> LoadPlaceClassifiers(const std::string& dir, const PropertyClassNames& expected) {
  const std::string index = (std::filesystem::path(dir) / kIndexFileName).string();
  if (!std::filesystem::exists(index)) return absl::NotFoundError(absl::StrCat(index, ": no such file"));
  AVS_ASSIGN_OR_RETURN(const common::ConfigDocument doc, common::LoadConfigFile(index));
  common::ConfigReader r(doc);
  std::string format, generated_by;
  double floor = kDefaultProbabilityFloor;
  r.Required("format", &format);
  if (r.ok() && format != kIndexFormat) r.Error("format", absl::StrCat("expected '", kIndexFormat, "', got '", format, "'"));
  r.Optional("generated_by", &generated_by);
  int64_t first_seed = 0, seed_count = 0;
  r.Section("training_seeds", false, [&](common::ConfigReader& s) {
    s.Required("first", &first_seed, common::Range::AtLeast(0));
    s.Required("count", &seed_count, common::Range::AtLeast(0));
  });
  r.Required("probability_floor", &floor, common::Range{0.0, kMaxProbabilityFloor});
  std::array<PropertyClassifier, knowledge::kNumProperties> pcs;
  std::array<std::string, knowledge::kNumProperties> svm_files;
  r.Section("properties", true, [&](common::ConfigReader& s) {
    for (int p = 0; p < knowledge::kNumProperties && s.ok(); ++p) {
      const std::string name = knowledge::kPropertyNames[static_cast<size_t>(p)];
      s.Section(name, true, [&](common::ConfigReader& c) {
        ReadProperty(c, name, expected[static_cast<size_t>(p)], &pcs[static_cast<size_t>(p)], &svm_files[static_cast<size_t>(p)]);
      });
    }
  });
  AVS_RETURN_IF_ERROR(r.Finish());
  for (int p = 0; p < knowledge::kNumProperties; ++p) {
    PropertyClassifier& pc = pcs[static_cast<size_t>(p)];
    pc.probability_floor = floor;
    if (floor * static_cast<double>(pc.classes.size()) >= 1.0) {
      return absl::InvalidArgumentError(absl::StrCat(r.Where("probability_floor"), ": probability_floor: ", floor,
                                                     " leaves nothing for ", pc.classes.size(), " classes"));
    }
    AVS_RETURN_IF_ERROR(LoadSvms((std::filesystem::path(dir) / svm_files[static_cast<size_t>(p)]).string(), &pc));
  }
  PlaceClassifiers out(std::move(pcs[0]), std::move(pcs[1]), std::move(pcs[2]));
  out.generated_by = generated_by;
  out.training_first_seed = static_cast<uint64_t>(first_seed);
  out.training_worlds = static_cast<int>(seed_count);
  return out;
}

absl::StatusOr<PlaceClassifiers> LoadPlaceClassifiers(const std::string& dir, const knowledge::Knowledge& k) {
  return LoadPlaceClassifiers(dir, ClassNamesOf(k));
}

absl::Status SavePlaceClassifiers(const PlaceClassifiers& classifiers, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot create ", dir, ": ", ec.message()));
  std::string y;
  absl::StrAppend(&y,
                  "# Place-property classifiers (paper §VI-B): one-vs-rest SVMs per property with Platt\n"
                  "# calibration. GENERATED FILE - do not edit; offboard/place_properties/README.md says how to\n"
                  "# regenerate it (the command is in `generated_by`).\n");
  absl::StrAppend(&y, "format: ", kIndexFormat, "\n");
  if (!classifiers.generated_by.empty()) {
    absl::StrAppend(&y, "generated_by: ", Quote(classifiers.generated_by), "\n");
  }
  if (classifiers.training_worlds > 0) {
    absl::StrAppend(&y, "training_seeds: {first: ", classifiers.training_first_seed,
                    ", count: ", classifiers.training_worlds, "}\n");
  }
  absl::StrAppend(&y, "probability_floor: ", Num(classifiers.shape().probability_floor), "\n");
  absl::StrAppend(&y, "properties:\n");
  for (int p = 0; p < knowledge::kNumProperties; ++p) {
    const PropertyClassifier& pc = classifiers.property(static_cast<Property>(p));
    const std::string svm_file = SvmFileName(pc.property);
    absl::StrAppend(&y, "  ", pc.property, ":\n");
    absl::StrAppend(&y, "    classes: ", Bracketed(pc.classes), "\n");
    absl::StrAppend(&y, "    feature_kind: ", InputKind(pc.input), "\n");
    absl::StrAppend(&y, "    feature_names: ", Bracketed(FeatureNamesOf(pc.input)), "\n");
    absl::StrAppend(&y, "    kernel: ", KernelName(pc.kernel), "\n");
    absl::StrAppend(&y, "    c: ", Num(pc.c), "\n");
    absl::StrAppend(&y, "    gamma: ", Num(pc.gamma), "\n");
    absl::StrAppend(&y, "    feature_mean: ", NumList(pc.feature_mean), "\n");
    absl::StrAppend(&y, "    feature_scale: ", NumList(pc.feature_scale), "\n");
    absl::StrAppend(&y, "    svm_file: ", svm_file, "\n");
    absl::StrAppend(&y, "    one_vs_rest:\n");
    for (size_t k = 0; k < pc.classes.size(); ++k) {
      const OneVsRest& o = pc.one_vs_rest[k];
      absl::StrAppend(&y, "      ", pc.classes[k], ": {trained: ", o.trained ? "true" : "false",
                      ", positives: ", o.positives);
      if (o.trained) {
        absl::StrAppend(&y, ", orientation: ", Num(o.orientation), ", platt_a: ", Num(o.platt_a),
                        ", platt_b: ", Num(o.platt_b));
      }
      absl::StrAppend(&y, "}\n");
    }
    const std::string svm_path = (std::filesystem::path(dir) / svm_file).string();
    try {
      cv::Ptr<cv::FileStorage> fs = cv::makePtr<cv::FileStorage>(svm_path, cv::FileStorage::WRITE | cv::FileStorage::BASE64);
      if (!fs->isOpened()) return absl::InternalError(absl::StrCat("cannot write ", svm_path));
      for (size_t k = 0; k < pc.classes.size(); ++k) {
        if (pc.one_vs_rest[k].trained && !pc.one_vs_rest[k].svm.empty()) pc.one_vs_rest[k].svm->write(fs, pc.classes[k]);
      }
      fs->release();
    } catch (const cv::Exception& e) {
      return absl::InternalError(absl::StrCat("cannot write ", svm_path, ": ", e.msg));
    }
  }
  return WriteText((std::filesystem::path(dir) / kIndexFileName).string(), y);
}

void FillPlaceProperties(const PlacePropertyProbabilities& p, avs::v1::PlaceProperties* out) {
  out->clear_shape();
  out->clear_size();
  out->clear_appearance();
  for (const auto& [k, v] : p.shape) (*out->mutable_shape())[k] = v;
  for (const auto& [k, v] : p.size) (*out->mutable_size())[k] = v;
  for (const auto& [k, v] : p.appearance) (*out->mutable_appearance())[k] = v;
}

absl::StatusOr<std::vector<double>> InClassOrder(const std::map<std::string, double>& p,
                                                 const std::vector<std::string>& classes) {
  if (p.empty()) return std::vector<double>{};
  std::vector<double> out;
  out.reserve(classes.size());
  for (const std::string& c : classes) {
    auto it = p.find(c);
    if (it == p.end()) return absl::InvalidArgumentError(absl::StrCat("no probability for class '", c, "'"));
    out.push_back(it->second);
  }
  if (p.size() != classes.size()) {
    return absl::InvalidArgumentError(absl::StrCat(p.size(), " classes, expected ", Bracketed(classes)));
  }
  return out;
}

}  // namespace avs::offboard::place_properties
