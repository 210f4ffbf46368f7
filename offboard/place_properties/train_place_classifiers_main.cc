// avs-train-place-classifiers: trains the place-property classifiers (paper §VI-B; shape and
// size from the laser, appearance from the camera) on places of generated worlds, writes the
// model files, and reports accuracy and log-loss on held-out worlds.
//
//   avs-train-place-classifiers --out DIR [--worlds N --seed S ...]   train, write, evaluate
//   avs-train-place-classifiers --evaluate DIR [--eval-worlds M ...]  evaluate models in DIR
//
// Training worlds are seeds S .. S+N−1; the last --calibration-worlds of them are held out of
// the SVM fit and used for the Platt calibration only. Evaluation worlds are seeds
// E .. E+M−1 (--eval-seed, --eval-worlds), which must not overlap the training seeds. See
// training_data.h for how places are sampled and labelled, trainer.h for the training.
//
// Exit codes: 0 ok; 1 runtime failure (cannot write, a generator or training failure);
// 2 bad usage or bad input (flags, knowledge files, model files), with a message naming the
// flag or the file, line and key.
#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "offboard/knowledge/knowledge.h"
#include "offboard/place_properties/classifier.h"
#include "offboard/place_properties/trainer.h"
#include "offboard/place_properties/training_data.h"
#include "onboard/common/flags.h"
#include "opencv2/core/utility.hpp"

namespace avs::offboard::place_properties {
namespace {

using knowledge::Property;

constexpr char kProgram[] = "avs-train-place-classifiers";

struct Args {
  std::string out;
  std::string evaluate;
  int64_t worlds = 40;
  int64_t seed = 1;
  int64_t calibration_worlds = 10;
  int64_t eval_worlds = 10;
  int64_t eval_seed = 1001;
  int64_t places_per_room = 4;
  int64_t views_per_place = 3;
  int64_t cv_folds = 3;
  double floor = kDefaultProbabilityFloor;
  std::string commonsense = knowledge::kDefaultCommonsensePath;
  std::string learned = knowledge::kDefaultLearnedPath;
};

// Progress lines on stderr carry the wall time since start (the tool is an edge program; the
// report on stdout and in training_report.txt has no times, so it is reproducible).
std::ostream& Progress() {
  static const auto start = std::chrono::steady_clock::now();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return std::cerr << kProgram << ": [" << absl::StrFormat("%.1f", s) << " s] ";
}

int Usage(const std::string& message) {
  std::cerr << kProgram << ": " << message << "\n(run '" << kProgram << " --help' for usage)\n";
  return 2;
}

std::string Command(const Args& a) {
  return absl::StrCat(kProgram, " --out ", a.out, " --worlds ", a.worlds, " --seed ", a.seed, " --calibration-worlds ",
                      a.calibration_worlds, " --eval-worlds ", a.eval_worlds, " --eval-seed ", a.eval_seed,
                      " --places-per-room ", a.places_per_room, " --views-per-place ", a.views_per_place,
                      " --cv-folds ", a.cv_folds, " --floor ", absl::StrFormat("%g", a.floor));
}

// Samples with group in [lo, hi).
LabelledSamples GroupRange(const LabelledSamples& s, int lo, int hi) {
  LabelledSamples out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s.group[i] >= lo && s.group[i] < hi) out.Add(s.x[i], s.y[i], s.group[i]);
  }
  return out;
}

std::string FormatEvaluation(const PropertyClassifier& pc, const Evaluation& e, bool confusion) {
  std::string t;
  absl::StrAppendFormat(&t, "  %s: %d samples, accuracy %.3f, balanced accuracy %.3f (chance %.3f), ",
                        pc.property, e.samples, e.accuracy, e.balanced_accuracy, 1.0 / pc.classes.size());
  absl::StrAppendFormat(&t, "log-loss %.3f, balanced log-loss %.3f (uniform %.3f)\n", e.log_loss, e.balanced_log_loss,
                        e.uniform_log_loss);
  if (!confusion) return t;
  absl::StrAppend(&t, "    confusion [true \\ predicted] ", absl::StrJoin(pc.classes, " "), "\n");
  for (size_t i = 0; i < pc.classes.size(); ++i) {
    absl::StrAppendFormat(&t, "    %-18s %s\n", pc.classes[i], absl::StrJoin(e.confusion[i], " "));
  }
  return t;
}

absl::StatusOr<std::string> EvaluateAll(const PlaceClassifiers& classifiers, const Args& a,
                                        const knowledge::Knowledge& k) {
  DatasetOptions d;
  d.first_seed = static_cast<uint64_t>(a.eval_seed);
  d.worlds = static_cast<int>(a.eval_worlds);
  d.places_per_room = static_cast<int>(a.places_per_room);
  d.views_per_place = static_cast<int>(a.views_per_place);
  Progress() << "generating " << d.worlds << " held-out worlds (seeds " << a.eval_seed << ".."
             << a.eval_seed + a.eval_worlds - 1 << ")\n";
  absl::StatusOr<Dataset> data = GenerateDataset(d, k);
  if (!data.ok()) return data.status();
  std::string t = absl::StrFormat("held-out evaluation: %d worlds (seeds %d..%d, the generator's default category mix), "
                                  "%d rooms, %d places\n",
                                  d.worlds, a.eval_seed, a.eval_seed + a.eval_worlds - 1, data->rooms,
                                  data->places.size());
  for (Variants v : {Variants::kBoth, Variants::kSingle, Variants::kFull}) {
    absl::StatusOr<PropertySamples> samples = ToSamples(data->places, v);
    if (!samples.ok()) return samples.status();
    t += v == Variants::kBoth     ? "all samples (single scan or view, and full turn or all views):\n"
         : v == Variants::kSingle ? "single 240-degree scan / single view only:\n"
                                  : absl::StrCat("two scans (full turn) / mean of ", a.views_per_place, " views only:\n");
    for (int p = 0; p < knowledge::kNumProperties; ++p) {
      const PropertyClassifier& pc = classifiers.property(static_cast<Property>(p));
      t += FormatEvaluation(pc, Evaluate(pc, samples->property[static_cast<size_t>(p)]), v == Variants::kBoth);
    }
  }
  return t;
}

int Train(const Args& a, const knowledge::Knowledge& k) {
  DatasetOptions d;
  d.first_seed = static_cast<uint64_t>(a.seed);
  d.worlds = static_cast<int>(a.worlds);
  d.places_per_room = static_cast<int>(a.places_per_room);
  d.views_per_place = static_cast<int>(a.views_per_place);
  d.enrich_categories = true;
  Progress() << "generating " << d.worlds << " training worlds (seeds " << a.seed << ".."
            << a.seed + a.worlds - 1 << ")\n";
  absl::StatusOr<Dataset> data = GenerateDataset(d, k);
  if (!data.ok()) {
    std::cerr << kProgram << ": " << data.status().message() << "\n";
    return 1;
  }
  absl::StatusOr<PropertySamples> samples = ToSamples(data->places);
  if (!samples.ok()) {
    std::cerr << kProgram << ": " << samples.status().message() << "\n";
    return 1;
  }
  const int fit_worlds = static_cast<int>(a.worlds - a.calibration_worlds);
  std::string report = absl::StrFormat(
      "# Training report of the place-property classifiers. GENERATED by:\n#   %s\n"
      "training: %d worlds (seeds %d..%d; %d fit, %d calibration), %d rooms, %d places\n",
      Command(a), a.worlds, a.seed, a.seed + a.worlds - 1, fit_worlds, a.calibration_worlds, data->rooms,
      data->places.size());
  std::array<PropertyClassifier, knowledge::kNumProperties> trained;
  for (int p = 0; p < knowledge::kNumProperties; ++p) {
    const Property prop = static_cast<Property>(p);
    const LabelledSamples& all = samples->property[static_cast<size_t>(p)];
    const bool appearance = prop == Property::kAppearance;
    TrainOptions o = DefaultTrainOptions(appearance ? SvmKernel::kChi2 : SvmKernel::kRbf);
    o.cv_folds = static_cast<int>(a.cv_folds);
    o.probability_floor = a.floor;
    const PropertyClassifier::Input input =
        appearance ? PropertyClassifier::Input::kAppearance : PropertyClassifier::Input::kScan;
    const std::string name = knowledge::kPropertyNames[static_cast<size_t>(p)];
    Progress() << "training " << name << " (" << all.size() << " samples)\n";
    TrainReport tr;
    absl::StatusOr<PropertyClassifier> pc =
        TrainPropertyClassifier(name, k.property(prop).classes, input, GroupRange(all, 0, fit_worlds),
                                GroupRange(all, fit_worlds, static_cast<int>(a.worlds)), o, &tr);
    if (!pc.ok()) {
      std::cerr << kProgram << ": " << pc.status().message() << "\n";
      return 1;
    }
    absl::StrAppendFormat(&report, "%s: %s kernel, C = %g, gamma = %g; grid (C, gamma: CV balanced accuracy):", name,
                          KernelName(pc->kernel), pc->c, pc->gamma);
    for (const GridPoint& g : tr.grid) absl::StrAppendFormat(&report, " (%g, %g: %.3f)", g.c, g.gamma, g.cv_balanced_accuracy);
    absl::StrAppend(&report, "\n  training samples per class:");
    for (size_t c = 0; c < pc->classes.size(); ++c) {
      absl::StrAppend(&report, " ", pc->classes[c], " ", pc->one_vs_rest[c].positives);
    }
    absl::StrAppend(&report, "\n");
    if (!tr.untrained_classes.empty()) {
      absl::StrAppend(&report, "  not trained (too few samples; probability = floor): ",
                      absl::StrJoin(tr.untrained_classes, ", "), "\n");
    }
    if (!tr.calibrated_on_fit_samples.empty()) {
      absl::StrAppend(&report, "  calibrated on fit samples (absent from the calibration worlds): ",
                      absl::StrJoin(tr.calibrated_on_fit_samples, ", "), "\n");
    }
    trained[static_cast<size_t>(p)] = *std::move(pc);
  }
  PlaceClassifiers classifiers(std::move(trained[0]), std::move(trained[1]), std::move(trained[2]));
  classifiers.generated_by = Command(a);
  classifiers.training_first_seed = static_cast<uint64_t>(a.seed);
  classifiers.training_worlds = static_cast<int>(a.worlds);
  if (absl::Status st = SavePlaceClassifiers(classifiers, a.out); !st.ok()) {
    std::cerr << kProgram << ": " << st.message() << "\n";
    return 1;
  }
  // Evaluate what was written, as a user of the files would load it.
  absl::StatusOr<PlaceClassifiers> loaded = LoadPlaceClassifiers(a.out, k);
  if (!loaded.ok()) {
    std::cerr << kProgram << ": the written models do not load: " << loaded.status().message() << "\n";
    return 1;
  }
  absl::StatusOr<std::string> eval = EvaluateAll(*loaded, a, k);
  if (!eval.ok()) {
    std::cerr << kProgram << ": " << eval.status().message() << "\n";
    return 1;
  }
  report += *eval;
  std::cout << report;
  const std::string report_path = a.out + "/training_report.txt";
  std::ofstream out(report_path, std::ios::binary | std::ios::trunc);
  out << report;
  out.close();
  if (!out) {
    std::cerr << kProgram << ": cannot write " << report_path << "\n";
    return 1;
  }
  Progress() << "wrote " << a.out << "/" << kIndexFileName << ", the SVM files and " << report_path << "\n";
  return 0;
}

int Run(const Args& a) {
  absl::StatusOr<knowledge::Knowledge> k = knowledge::LoadKnowledge(a.commonsense, a.learned);
  if (!k.ok()) {
    std::cerr << kProgram << ": " << k.status().message() << "\n";
    return 2;
  }
  if (!a.evaluate.empty()) {
    absl::StatusOr<PlaceClassifiers> c = LoadPlaceClassifiers(a.evaluate, *k);
    if (!c.ok()) {
      std::cerr << kProgram << ": " << c.status().message() << "\n";
      return 2;
    }
    const int64_t first = static_cast<int64_t>(c->training_first_seed);
    if (c->training_worlds > 0 && a.eval_seed < first + c->training_worlds && first < a.eval_seed + a.eval_worlds) {
      std::cerr << kProgram << ": the held-out seeds " << a.eval_seed << ".." << a.eval_seed + a.eval_worlds - 1
                << " overlap the seeds " << first << ".." << first + c->training_worlds - 1 << " the models in "
                << a.evaluate << " were trained on\n";
      return 2;
    }
    absl::StatusOr<std::string> eval = EvaluateAll(*c, a, *k);
    if (!eval.ok()) {
      std::cerr << kProgram << ": " << eval.status().message() << "\n";
      return 1;
    }
    std::cout << *eval;
    return 0;
  }
  return Train(a, *k);
}

}  // namespace
}  // namespace avs::offboard::place_properties

int main(int argc, char** argv) {
  using avs::offboard::place_properties::Args;
  using avs::offboard::place_properties::Usage;
  Args a;
  avs::common::FlagParser flags(
      "avs-train-place-classifiers", "avs-train-place-classifiers (--out DIR | --evaluate DIR) [flags]",
      "Trains the place-property classifiers (paper §VI-B: shape and size from the laser, appearance from the\n"
      "camera) on places of generated worlds, writes the model files into --out and reports accuracy and\n"
      "log-loss on held-out worlds; with --evaluate, only evaluates the models in DIR.\n"
      "See offboard/place_properties/README.md.");
  flags.AddString("out", &a.out, "directory to write the models into");
  flags.AddString("evaluate", &a.evaluate, "evaluate the models in this directory instead of training");
  flags.AddInt("worlds", &a.worlds, "training worlds (seeds --seed .. --seed + N - 1)");
  flags.AddInt("seed", &a.seed, "first training world seed");
  flags.AddInt("calibration-worlds", &a.calibration_worlds,
               "of the training worlds, how many (the last ones) only calibrate the probabilities");
  flags.AddInt("eval-worlds", &a.eval_worlds, "held-out evaluation worlds");
  flags.AddInt("eval-seed", &a.eval_seed, "first held-out world seed (must not overlap the training seeds)");
  flags.AddInt("places-per-room", &a.places_per_room, "places sampled per room");
  flags.AddInt("views-per-place", &a.views_per_place, "camera views per place");
  flags.AddInt("cv-folds", &a.cv_folds, "cross-validation folds for choosing C and gamma");
  flags.AddDouble("floor", &a.floor, "probability floor of every class (0 <= floor <= 0.1)");
  flags.AddString("commonsense", &a.commonsense, "commonsense.yaml of the knowledge (class names)");
  flags.AddString("learned", &a.learned, "learned.yaml of the knowledge (class names)");
  int exit_code = 0;
  if (!flags.ParseFlagsOnly(argc, argv, &exit_code)) return exit_code;
  cv::setNumThreads(1);  // one core, as the machine's other users expect; results do not depend on it
  if (a.out.empty() == a.evaluate.empty()) return Usage("give exactly one of --out DIR and --evaluate DIR");
  if (a.seed < 0 || a.eval_seed < 0) return Usage("--seed and --eval-seed must be >= 0");
  if (a.evaluate.empty()) {
    if (a.worlds < 2 || a.worlds > 1000) return Usage("--worlds must be in [2, 1000]");
    if (a.calibration_worlds < 1 || a.calibration_worlds >= a.worlds) {
      return Usage("--calibration-worlds must be in [1, --worlds - 1]");
    }
    if (a.cv_folds < 2 || a.cv_folds > a.worlds - a.calibration_worlds) {
      return Usage("--cv-folds must be in [2, --worlds - --calibration-worlds]");
    }
    if (!(a.floor >= 0.0 && a.floor <= 0.1)) return Usage("--floor must be in [0, 0.1]");
    if (a.eval_seed < a.seed + a.worlds && a.seed < a.eval_seed + a.eval_worlds) {
      return Usage(absl::StrCat("the held-out seeds ", a.eval_seed, "..", a.eval_seed + a.eval_worlds - 1,
                                " overlap the training seeds ", a.seed, "..", a.seed + a.worlds - 1));
    }
  }
  if (a.eval_worlds < 1 || a.eval_worlds > 1000) return Usage("--eval-worlds must be in [1, 1000]");
  if (a.places_per_room < 1 || a.places_per_room > 50) return Usage("--places-per-room must be in [1, 50]");
  if (a.views_per_place < 1 || a.views_per_place > 20) return Usage("--views-per-place must be in [1, 20]");
  return avs::offboard::place_properties::Run(a);
}
