// The object detector on simulator-rendered views (DESIGN.md §9: "object
// detection, 640×480: ≤ 15 ms per frame per label set, recall ≥ 0.9 within
// 2 m"). Frames come from the simulator's RGB camera (tools/sim/render: 640×480,
// 45° HFOV, 1.4 m on the pan-tilt unit) with a depth image rendered from the
// same camera (registered) with Kinect-like noise σ = 0.0015·z² and range
// 0.5–4 m. Models are the simulator's model images (what avs-modelgen writes).
//
// Scene: a 10 m × 8 m office ("bench_lab") with a table in the middle, the
// target on it near the front edge beside a telephone and a book, and desks,
// a monitor, a bookcase, a counter with kitchen objects and plants around —
// the background behind the target. Views: the robot stands at horizontal
// distance d ∈ {0.5, 0.75, 1, 1.25, 1.5, 1.75, 2, 2.5, 3} m from the target,
// off its front axis by θ ∈ {0, ±15, ±30, ±45, ±60}°, the pan-tilt unit
// pointing at the target's centre. Every view asks for all three targets
// (cereal_box, stapler, mug), only one of which is there.
// Negative views: random poses in cas_floor and three_rooms (no targets).
//
// Two view sets, each a benchmark of its own (BM_RenderedRecall/<set>):
//   tuning    exactly the views above (seed 7): what the detector was
//             developed against;
//   held_out  views it never saw (--held_out_seed, default 20260613): the
//             target elsewhere on the table (x offset ±0.35 m, ±0.03 m deep)
//             turned by up to ±20°, each view's distance up to 0.1 m short of
//             its bin's (0.5 m: up to 0.05 m beyond), its angle up to 5° less
//             off-axis than its bin's (0°: ±5°), the pan-tilt unit off the
//             target by up to ±10° pan and ±4° tilt (the target anywhere
//             near the middle of the image, as in a search's views), other
//             depth noise and other negative poses.
// Bins are the nominal values, so a jittered view never counts in a nearer or
// more frontal bin than its own. The held-out set runs after the tuning set,
// so where their figures share a name the held-out ones are what
// tools/bench/report.py keeps.
//
// A third set, BM_InSituRecall (runs last; its figures have names of their
// own): the targets in situ in the shipped office world cas_floor, seen the
// way a search's views see them. For each target 8 placements (seed 11) by
// the paper's rules: the cereal box on a surface in a kitchen, the stapler in
// an office or meeting room, the mug in any room but a corridor
// (sim::SampleObjectPlacement). Views of each: the robot at horizontal
// distance d ∈ {1.2, 1.6, 2} m from the target at bearings every 30° around
// it (0° on its front axis), facing it, the pan-tilt unit aimed at its centre
// (864 poses). A pose is dropped if the robot's 0.25 m circle collides or it
// is outside every room, and a view is dropped if the target's centre is not
// seen (the pixel it projects to shows another surface, by the renderer's
// surface ids): what is left are the views that count. Each view asks only
// for its target (as PROCESSVIEW does); a hit is the same as above.
//
// Figures (user counters). Times are the CPU time of the detecting thread with
// OpenCV's own threading off (cv::setNumThreads(0)), i.e. what one core
// spends per frame, which the other users of this shared 2-core machine do
// not inflate; the wall-clock time is reported beside each as <name>_wall.
// Timing frames: every 8th target view and every 20th negative of the tuning
// and held-out sets (92 frames).
//   detector_ms_per_frame              one Detect() for one label (the view's
//                                      target; cereal_box in negative views):
//                                      what a search's PROCESSVIEW asks for
//   detector_ms_per_frame_3_labels     the three targets at once
//   detector_ms_per_frame_landmarks    the landmark labels (every non-target
//                                      label: what avs-onboard looks for while
//                                      driving, at perception.landmark_rate_hz)
//   detector_ms_per_frame_all_labels   "all landmarks" mode (21 labels)
//   detector_recall_2m                 fraction of views with d ≤ 2 m and
//                                      |θ| ≤ 30° ("facing") whose target is
//                                      found within 0.15 m of its true centre
//   detector_recall_2m_<label>         the same per target
//   detector_recall_2m_60deg           d ≤ 2 m, |θ| ≤ 60°
//   detector_recall_3m_60deg           every view
//   recall_d<cm>cm, recall_off<deg>deg per distance bin (all angles) and per
//                                      angle bin (all distances)
//   recall_facing_d<cm>cm              per distance bin, |θ| ≤ 30°
//   detector_recall_2m_confident       as detector_recall_2m, counting only
//                                      detections with confidence ≥ 0.5 (what
//                                      the search executive acts on by default)
//   detector_false_frame_rate          fraction of all frames (target views and
//                                      negatives) with at least one false
//                                      detection: a wrong label, or the right
//                                      label more than 0.15 m from the truth
//   detector_false_frame_rate_confident  the same for false detections with
//                                      confidence ≥ 0.5
//   detector_position_error_p50_m/_p90_m  of true positives
// In situ (BM_InSituRecall), over the views that count:
//   detector_recall_in_situ            fraction whose target is found within
//                                      0.15 m of its true centre
//   detector_recall_in_situ_<label>    the same per target
//   detector_recall_in_situ_confident  counting only confidence ≥ 0.5
//   in_situ_d<cm>cm                    per distance bin
//   in_situ_front, in_situ_side, in_situ_back  bearing within ±45° of the
//                                      target's front axis, of its back axis,
//                                      or neither
//   in_situ_views, in_situ_views_<label>, in_situ_views_d<cm>cm,
//   in_situ_views_<front|side|back>    how many views counted
//   in_situ_false_frame_rate           fraction with a detection of the target
//                                      label away from the truth (cas_floor
//                                      holds no targets of its own)
//   in_situ_position_error_p50_m/_p90_m  of true positives
//   in_situ_poses, in_situ_poses_not_free, in_situ_hidden  poses tried, not
//                                      free or outside the rooms, target's
//                                      centre not seen
// BM_MatchOneView times the matcher alone, AVX-512 and portable.
//
// Run from the repo root: build/bin/detector_benchmark [--held_out_seed=N]
// [--detector_options=FILE] [--no_depth] [--dump_dir=DIR] [benchmark flags].
// --no_depth runs the recall benchmarks without the depth images (positions
// from the models' sizes, no depth checks), as for a robot without a depth
// camera or a view the depth camera does not cover.
// --detector_options reads the detector's options from a YAML mapping with
// the keys of object_detector.h (as under perception.detector in a robot
// config) instead of the defaults. --dump_dir writes DIR/<set>_views.csv
// (one line per frame: what was there, what was found; for in_situ the
// off-axis columns hold the bearing) and a PNG of every
// missed or falsely detected frame with the detections (green: true, red:
// false) and the target's true centre (blue) drawn.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "onboard/common/config.h"
#include "onboard/perception/hamming.h"
#include "onboard/perception/object_detector.h"
#include "onboard/perception/perception_testing.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "tools/sim/render/rgb_camera.h"
#include "tools/sim/world/world_file.h"

namespace avs::onboard::perception {
namespace {

namespace render = avs::sim::render;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kTruePositiveRadiusM = 0.15;
// The search executive acts on a detection of its target from this
// confidence on (offboard/executive: detection_min_confidence's default).
constexpr float kExecutiveMinConfidence = 0.5F;
const std::vector<std::string> kTargets = {"cereal_box", "stapler", "mug"};

[[noreturn]] void Die(const std::string& what) {
  std::fprintf(stderr, "detector_benchmark: %s\n", what.c_str());
  std::exit(1);
}

template <typename T>
T Check(absl::StatusOr<T> v, const char* what) {
  if (!v.ok()) Die(std::string(what) + ": " + std::string(v.status().message()));
  return *std::move(v);
}

constexpr char kLabWorld[] = R"(
name: bench_lab
rooms:
  - {id: lab, category: office, polygon: [[0, 0], [10, 0], [10, 8], [0, 8]]}
furniture:
  - {id: table, room: lab, type: table, center: [5.0, 5.0], size: [1.2, 0.8, 0.75], yaw: 0}
  - {id: desk_a, room: lab, type: desk, center: [3.0, 7.6], size: [1.6, 0.8, 0.72], yaw: 0}
  - {id: desk_b, room: lab, type: desk, center: [6.8, 7.6], size: [1.6, 0.8, 0.72], yaw: 0}
  - {id: bookcase, room: lab, type: bookcase, center: [9.8, 5.5], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: shelf, room: lab, type: shelf, center: [0.21, 5.0], size: [1.0, 0.4, 1.2], yaw: 1.5708}
  - {id: counter, room: lab, type: counter, center: [8.5, 0.31], size: [2.4, 0.6, 0.9], yaw: 3.14159}
  - {id: cabinet, room: lab, type: cabinet, center: [9.69, 2.8], size: [1.0, 0.6, 0.9], yaw: -1.5708}
objects:
  - {id: phone, label: telephone, on: table, offset: [0.4, 0.05]}
  - {id: book_t, label: book, on: table, offset: [-0.4, 0.1]}
  - {id: monitor_a, label: monitor, on: desk_a, offset: [0.0, 0.12]}
  - {id: keyboard_a, label: keyboard, on: desk_a, offset: [0.0, -0.2]}
  - {id: monitor_b, label: monitor, on: desk_b, offset: [0.3, 0.12]}
  - {id: laptop_b, label: laptop, on: desk_b, offset: [-0.4, -0.05]}
  - {id: books_1, label: book, on: bookcase, level: 1, offset: [-0.2, 0.0]}
  - {id: books_2, label: book, on: bookcase, level: 1, offset: [-0.1, 0.0]}
  - {id: binder_1, label: binder, on: bookcase, level: 2, offset: [0.2, 0.0]}
  - {id: binder_2, label: binder, on: shelf, level: 0, offset: [0.2, 0.0]}
  - {id: coffee, label: coffee_machine, on: counter, offset: [0.8, 0.05]}
  - {id: kettle, label: kettle, on: counter, offset: [-0.2, 0.0]}
  - {id: microwave, label: microwave, on: counter, offset: [-0.8, 0.05]}
  - {id: plant_1, label: plant, position: [0.4, 7.6, 0.0]}
  - {id: plant_2, label: plant, position: [9.5, 7.5, 0.0]}
  - {id: bin, label: trash_bin, position: [4.6, 7.7, 0.0]}
robot: {start: [5.0, 2.0, 1.5708]}
)";

CameraIntrinsics ToPerception(const render::CameraIntrinsics& k) {
  return {k.width_px, k.height_px, k.fx, k.fy, k.cx, k.cy};
}

Rigid3 ToPerception(const render::Rigid3& X) {
  Rigid3 out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.R(r, c) = X.R(r, c);
  }
  out.t = cv::Vec3d(X.t.x, X.t.y, X.t.z);
  return out;
}

struct Frame {
  cv::Mat image;
  cv::Mat depth;
  CameraIntrinsics K;
  Rigid3 X_map_optical;
  std::string target;  // empty for negative views
  cv::Vec3d p_map_target;
  double distance_m = 0.0;    // the bin's (nominal) values
  double off_axis_deg = 0.0;  // (signed)
  double actual_distance_m = 0.0;
  double actual_off_axis_deg = 0.0;
};

// A set of views: the seed of its random numbers (depth noise, negative
// poses, jitter) and whether the target views are jittered (header comment).
struct ViewSet {
  const char* name;
  bool jitter;
};
constexpr ViewSet kTuning{"tuning", false};
constexpr ViewSet kHeldOut{"held_out", true};
constexpr uint64_t kTuningSeed = 7;
// The in-situ set (header comment): its name (for --dump_dir), seed,
// placements per target and distances.
constexpr ViewSet kInSitu{"in_situ", false};
constexpr uint64_t kInSituSeed = 11;
constexpr int kInSituPlacements = 8;
constexpr double kInSituDistancesM[] = {1.2, 1.6, 2.0};

// Command-line options of this program (parsed before Google Benchmark's).
struct ProgramOptions {
  uint64_t held_out_seed = 20260613;
  std::string dump_dir;
  std::string detector_options;  // YAML file, object_detector.h keys
  bool no_depth = false;         // recall without the depth images
};
ProgramOptions& Options() {
  static ProgramOptions options;
  return options;
}

uint64_t Seed(const ViewSet& set) { return set.jitter ? Options().held_out_seed : kTuningSeed; }

// The depth image from `pinhole` (registered with the colour image) with the
// Kinect's noise and range (NaN outside 0.5–4 m).
void RenderNoisyDepth(render::Renderer& renderer, const sim::World& world, const render::PinholeCamera& pinhole,
                      std::mt19937_64& rng, cv::Mat* depth) {
  if (!renderer.RenderDepth(world, pinhole, depth).ok()) Die("render depth");
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int r = 0; r < depth->rows; ++r) {
    float* row = depth->ptr<float>(r);
    for (int c = 0; c < depth->cols; ++c) {
      const double z = row[c];
      const double noisy = std::isfinite(z) ? z + 0.0015 * z * z * unit(rng) : z;
      row[c] = noisy >= 0.5 && noisy <= 4.0 ? static_cast<float>(noisy) : std::numeric_limits<float>::quiet_NaN();
    }
  }
}

// Renders one view; the depth image is rendered from the same camera and
// given the Kinect's noise and range.
Frame Render(render::Renderer& renderer, const sim::World& world, const render::RgbCamera& camera,
             const sim::Pose2& X_map_base, double pan_rad, double tilt_rad, std::mt19937_64& rng) {
  const render::PinholeCamera pinhole = Check(camera.At(X_map_base, pan_rad, tilt_rad), "camera pose");
  Frame f;
  if (!renderer.RenderColor(world, pinhole, &f.image).ok()) Die("render colour");
  RenderNoisyDepth(renderer, world, pinhole, rng, &f.depth);
  f.K = ToPerception(pinhole.intrinsics());
  f.X_map_optical = ToPerception(pinhole.X_map_optical());
  return f;
}

// The robot at horizontal distance d from the target, θ off its front axis,
// facing it, the pan-tilt unit pointing at the target's centre (held out: near it).
std::vector<Frame> TargetViews(const std::string& target, const ViewSet& set, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  const sim::World lab = Check(sim::ParseWorld(kLabWorld, "bench_lab.yaml"), "lab world");
  sim::ObjectSpec spec;
  spec.id = "target";
  spec.label = *sim::ParseObjectLabel(target);
  spec.on = "table";
  spec.offset = {0.0, -0.22};
  if (set.jitter) {
    spec.offset = {uniform(-0.35, 0.35), -0.22 + uniform(-0.03, 0.03)};
    spec.yaw_rad = uniform(-20.0, 20.0) * kDeg;
  }
  const sim::World world = Check(sim::WithObjects(lab, {spec}), "target placement");
  const sim::Object& object = world.objects()[static_cast<size_t>(world.FindObject("target"))];
  const cv::Vec3d p_target(object.X_map_object.p.x, object.X_map_object.p.y, object.z_m + 0.5 * object.size_m[2]);
  render::Renderer renderer = Check(render::Renderer::Create(world), "renderer");
  const render::RgbCamera camera = Check(render::RgbCamera::Create(), "camera");
  std::vector<Frame> frames;
  for (double d_bin : {0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0}) {
    for (double theta_bin : {0.0, 15.0, -15.0, 30.0, -30.0, 45.0, -45.0, 60.0, -60.0}) {
      double d = d_bin;
      double theta_deg = theta_bin;
      double pan = 0.0;
      double tilt_offset = 0.0;
      if (set.jitter) {
        d = d_bin > 0.5 ? d_bin - uniform(0.0, 0.1) : d_bin + uniform(0.0, 0.05);
        theta_deg = theta_bin == 0.0 ? uniform(-5.0, 5.0) : theta_bin - std::copysign(uniform(0.0, 5.0), theta_bin);
        pan = uniform(-10.0, 10.0) * kDeg;
        tilt_offset = uniform(-4.0, 4.0) * kDeg;
      }
      // The object's front faces its local −y.
      const double front = object.X_map_object.yaw_rad - std::numbers::pi / 2 + theta_deg * kDeg;
      const sim::Vec2 p{p_target[0] + d * std::cos(front), p_target[1] + d * std::sin(front)};
      const double heading = std::atan2(p_target[1] - p.y, p_target[0] - p.x);
      const double tilt = std::atan2(1.4 - p_target[2], d) + tilt_offset;  // positive looks down
      Frame f = Render(renderer, world, camera, {p, heading}, pan, tilt, rng);
      f.target = target;
      f.p_map_target = p_target;
      f.distance_m = d_bin;
      f.off_axis_deg = theta_bin;
      f.actual_distance_m = d;
      f.actual_off_axis_deg = theta_deg;
      frames.push_back(std::move(f));
    }
  }
  return frames;
}

// Collision-free robot poses spread over a shipped world (no targets there),
// the pan-tilt unit anywhere in front and between level and 35° down.
std::vector<Frame> NegativeViews(const std::string& path, int n, std::mt19937_64& rng) {
  const sim::World world = Check(sim::LoadWorld(path), "world");
  render::Renderer renderer = Check(render::Renderer::Create(world), "renderer");
  const render::RgbCamera camera = Check(render::RgbCamera::Create(), "camera");
  std::uniform_real_distribution<double> x(world.bounds().min.x, world.bounds().max.x);
  std::uniform_real_distribution<double> y(world.bounds().min.y, world.bounds().max.y);
  std::uniform_real_distribution<double> yaw(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> pan(-1.0, 1.0), tilt(0.0, 0.6);
  std::vector<Frame> frames;
  while (static_cast<int>(frames.size()) < n) {
    const sim::Vec2 p{x(rng), y(rng)};
    if (world.RoomAt(p) < 0 || world.obstacles().CircleCollision(p, 0.25, {0.0, 1.5})) continue;
    const double a = yaw(rng), b = pan(rng), c = tilt(rng);
    frames.push_back(Render(renderer, world, camera, {p, a}, b, c, rng));
  }
  return frames;
}

// The detector's options: the defaults, or --detector_options.
DetectorOptions GetDetectorOptions() {
  DetectorOptions options;
  if (Options().detector_options.empty()) return options;
  const common::ConfigDocument doc = Check(common::LoadConfigFile(Options().detector_options), "--detector_options");
  common::ConfigReader r(doc);
  ParseDetectorOptions(r, &options);
  if (const absl::Status s = r.Finish(); !s.ok()) Die(std::string(s.message()));
  return options;
}

std::shared_ptr<const ObjectDetector> GetDetector() {
  static const std::shared_ptr<const ObjectDetector> detector =
      Check(ObjectDetector::Create(testing::SimModels(), GetDetectorOptions()), "detector");
  return detector;
}

// The landmark labels: every label that is not a target (avs-onboard's
// default perception.landmark_labels).
std::vector<std::string> LandmarkLabels() {
  const ModelLibrary models = testing::SimModels();
  std::vector<std::string> labels;
  for (const ObjectModel& m : models.objects) {
    if (!m.target) labels.push_back(m.label);
  }
  return labels;
}

struct Data {
  std::vector<Frame> positives;
  std::vector<Frame> negatives;
};

const Data& GetData(const ViewSet& set) {
  static std::map<std::string, const Data*> sets;
  const Data*& data = sets[set.name];
  if (data == nullptr) {
    auto* d = new Data;
    std::mt19937_64 rng(Seed(set));
    for (const std::string& target : kTargets) {
      std::vector<Frame> views = TargetViews(target, set, rng);
      std::move(views.begin(), views.end(), std::back_inserter(d->positives));
    }
    std::vector<Frame> cas = NegativeViews("tools/sim/worlds/cas_floor.yaml", 200, rng);
    std::vector<Frame> three = NegativeViews("tools/sim/worlds/three_rooms.yaml", 100, rng);
    std::move(cas.begin(), cas.end(), std::back_inserter(d->negatives));
    std::move(three.begin(), three.end(), std::back_inserter(d->negatives));
    data = d;
  }
  return *data;
}

// A spread of frames for timing: every 8th target view and every 20th
// negative of the tuning and held-out sets.
std::vector<const Frame*> TimingFrames() {
  std::vector<const Frame*> frames;
  for (const ViewSet* set : {&kTuning, &kHeldOut}) {
    const Data& data = GetData(*set);
    for (size_t i = 0; i < data.positives.size(); i += 8) frames.push_back(&data.positives[i]);
    for (size_t i = 0; i < data.negatives.size(); i += 20) frames.push_back(&data.negatives[i]);
  }
  return frames;
}

double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void TimeDetect(benchmark::State& state, const char* figure,
                const std::function<LabelSelection(const Frame&)>& selection) {
  const std::shared_ptr<const ObjectDetector> detector = GetDetector();
  const std::vector<const Frame*> frames = TimingFrames();
  cv::setNumThreads(0);  // all of the detector's work on this thread
  size_t i = 0;
  double cpu_s = 0.0;
  double wall_s = 0.0;
  double hypotheses = 0.0;
  double matches = 0.0;
  for (auto _ : state) {
    const Frame& f = *frames[i++ % frames.size()];
    DetectStats stats;
    const double cpu_start = ThreadCpuSeconds();
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<std::vector<Detection>> found = detector->Detect(f.image, f.depth, f.K, selection(f), &stats);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    cpu_s += ThreadCpuSeconds() - cpu_start;
    hypotheses += stats.hypotheses;
    matches += stats.ratio_matches;
    if (!found.ok()) Die(std::string(found.status().message()));
    benchmark::DoNotOptimize(found);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters[figure] = 1e3 * cpu_s / n;
  state.counters[std::string(figure) + "_wall"] = 1e3 * wall_s / n;
  state.counters["hypotheses_per_frame"] = hypotheses / n;
  state.counters["ratio_matches_per_frame"] = matches / n;
  state.counters["frames"] = static_cast<double>(frames.size());
}

void BM_DetectOneLabel(benchmark::State& state) {
  TimeDetect(state, "detector_ms_per_frame",
             [](const Frame& f) { return LabelSelection::Of({f.target.empty() ? "cereal_box" : f.target}); });
}
BENCHMARK(BM_DetectOneLabel)->Unit(benchmark::kMillisecond)->MinTime(3.0);

void BM_DetectThreeTargets(benchmark::State& state) {
  TimeDetect(state, "detector_ms_per_frame_3_labels", [](const Frame&) { return LabelSelection::Of(kTargets); });
}
BENCHMARK(BM_DetectThreeTargets)->Unit(benchmark::kMillisecond)->MinTime(3.0);

void BM_DetectLandmarks(benchmark::State& state) {
  const LabelSelection landmarks = LabelSelection::Of(LandmarkLabels());
  TimeDetect(state, "detector_ms_per_frame_landmarks", [&](const Frame&) { return landmarks; });
}
BENCHMARK(BM_DetectLandmarks)->Unit(benchmark::kMillisecond)->MinTime(3.0);

void BM_DetectAllLabels(benchmark::State& state) {
  TimeDetect(state, "detector_ms_per_frame_all_labels", [](const Frame&) { return LabelSelection::All(); });
}
BENCHMARK(BM_DetectAllLabels)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// The matcher alone: one model view (1000 descriptors) against one image
// (1200), both directions, for each implementation (hamming.h); the portable
// one is what a CPU without AVX-512 BW and BITALG runs.
void BM_MatchOneView(benchmark::State& state) {
  const auto implementation = static_cast<internal::KnnImplementation>(state.range(0));
  cv::Mat model(1000, internal::kDescriptorBytes, CV_8U);
  cv::Mat image(1200, internal::kDescriptorBytes, CV_8U);
  cv::RNG(1).fill(model, cv::RNG::UNIFORM, 0, 256);
  cv::RNG(2).fill(image, cv::RNG::UNIFORM, 0, 256);
  const internal::BinaryDescriptors matchable(image);
  std::vector<internal::Nearest2> for_model(1000);
  std::vector<internal::Nearest2> for_image(1200);
  for (auto _ : state) {
    internal::MutualKnn2(model, 0, model.rows, matchable, for_model.data(), for_image.data(), implementation);
    benchmark::DoNotOptimize(for_model.data());
  }
  state.SetLabel(implementation == internal::KnnImplementation::kPortable ? "portable"
                 : internal::HasVectorKnn()                               ? "avx512"
                                                                          : "portable (no AVX-512 here)");
}
BENCHMARK(BM_MatchOneView)
    ->Arg(static_cast<int>(internal::KnnImplementation::kFastest))
    ->Arg(static_cast<int>(internal::KnnImplementation::kPortable))
    ->Unit(benchmark::kMicrosecond);

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::min<double>(v.size() - 1, std::floor(q * v.size())))];
}

// --dump_dir: one CSV line per frame, and a picture of each frame that went wrong.
class Dump {
 public:
  explicit Dump(const ViewSet& set) : set_(set.name) {
    if (Options().dump_dir.empty()) return;
    const std::string path = Options().dump_dir + "/" + set_ + "_views.csv";
    csv_ = std::fopen(path.c_str(), "w");
    if (csv_ == nullptr) Die("cannot write " + path);
    std::fprintf(csv_,
                 "frame,target,distance_bin_m,off_axis_bin_deg,distance_m,off_axis_deg,found,false_detections,"
                 "detections\n");
  }
  ~Dump() {
    if (csv_ != nullptr) std::fclose(csv_);
  }
  Dump(const Dump&) = delete;
  Dump& operator=(const Dump&) = delete;

  // `truth[i]`: whether detection i is a true positive.
  void Add(int index, const Frame& f, const std::vector<Detection>& found, const std::vector<bool>& truth, bool hit) {
    if (csv_ == nullptr) return;
    int false_detections = 0;
    std::string detections;
    for (size_t i = 0; i < found.size(); ++i) {
      const Detection& d = found[i];
      if (!truth[i]) ++false_detections;
      const double error = cv::norm(*d.p_frame_m - f.p_map_target);
      char item[200];
      std::snprintf(item, sizeof item, "%s%s/%s inliers %d conf %.2f err %.2fm", detections.empty() ? "" : "; ",
                    d.label.c_str(), d.face.c_str(), d.inliers, d.confidence, f.target.empty() ? -1.0 : error);
      detections += item;
    }
    std::fprintf(csv_, "%d,%s,%.2f,%.0f,%.3f,%.1f,%d,%d,\"%s\"\n", index, f.target.empty() ? "-" : f.target.c_str(),
                 f.distance_m, f.off_axis_deg, f.actual_distance_m, f.actual_off_axis_deg, hit ? 1 : 0,
                 false_detections, detections.c_str());
    const bool missed = !f.target.empty() && !hit;
    if (!missed && false_detections == 0) return;
    cv::Mat picture = f.image.clone();
    for (size_t i = 0; i < found.size(); ++i) {
      std::vector<cv::Point> quad;
      for (const cv::Point2f& p : found[i].quad_px) quad.emplace_back(cvRound(p.x), cvRound(p.y));
      const cv::Scalar colour = truth[i] ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 255);
      cv::polylines(picture, quad, true, colour, 1);
      cv::putText(picture, found[i].label, quad[0], cv::FONT_HERSHEY_PLAIN, 1.0, colour);
    }
    if (!f.target.empty()) {
      const cv::Vec3d p = f.X_map_optical.Inverse() * f.p_map_target;
      if (const std::optional<cv::Point2d> px = Project(f.K, p)) {
        cv::drawMarker(picture, cv::Point(cvRound(px->x), cvRound(px->y)), cv::Scalar(255, 0, 0), cv::MARKER_CROSS, 12);
      }
    }
    char name[200];
    std::snprintf(name, sizeof name, "/%s_%03d_%s_d%03d_t%+03d.png", set_.c_str(), index,
                  f.target.empty() ? "negative" : f.target.c_str(), static_cast<int>(std::lround(f.distance_m * 100)),
                  static_cast<int>(f.off_axis_deg));
    cv::imwrite(Options().dump_dir + name, picture);
  }

 private:
  std::string set_;
  std::FILE* csv_ = nullptr;
};

// Views with their target and how many of them it was found in.
struct Tally {
  int views = 0;
  int found = 0;
  void Count(bool hit) {
    ++views;
    if (hit) ++found;
  }
  double Rate() const { return views > 0 ? static_cast<double>(found) / views : std::nan(""); }
};

// Precision and recall over every rendered view of a set (one pass; the time
// is the detector's over all frames).
void BM_RenderedRecall(benchmark::State& state, const ViewSet& set) {
  const std::shared_ptr<const ObjectDetector> detector = GetDetector();
  const Data& data = GetData(set);
  std::map<std::string, Tally> recall;  // by figure name
  int false_frames = 0;
  int confident_false_frames = 0;
  int frames = 0;
  std::vector<double> position_errors;
  std::map<std::string, int> false_by_label;
  for (auto _ : state) {
    recall.clear();
    false_by_label.clear();
    false_frames = 0;
    confident_false_frames = 0;
    frames = 0;
    position_errors.clear();
    Dump dump(set);
    auto run = [&](const Frame& f) {
      const int index = frames++;
      absl::StatusOr<std::vector<Detection>> found =
          detector->Detect(f.image, Options().no_depth ? cv::Mat() : f.depth, f.K, LabelSelection::Of(kTargets));
      if (!found.ok()) Die(std::string(found.status().message()));
      LocateInFrame(f.X_map_optical, &*found);
      bool hit = false;
      bool confident_hit = false;
      bool confident_false = false;
      std::vector<bool> truth;
      for (const Detection& d : *found) {
        const double error = cv::norm(*d.p_frame_m - f.p_map_target);
        truth.push_back(!f.target.empty() && d.label == f.target && error <= kTruePositiveRadiusM);
        const bool confident = d.confidence >= kExecutiveMinConfidence;
        if (truth.back()) {
          if (!hit) position_errors.push_back(error);
          hit = true;
          confident_hit = confident_hit || confident;
        } else {
          ++false_by_label[d.label];
          confident_false = confident_false || confident;
        }
      }
      if (std::find(truth.begin(), truth.end(), false) != truth.end()) ++false_frames;
      if (confident_false) ++confident_false_frames;
      dump.Add(index, f, *found, truth, hit);
      if (f.target.empty()) return;
      auto count = [&](const std::string& name, bool found) {
        ++recall[name].views;
        if (found) ++recall[name].found;
      };
      const double off = std::abs(f.off_axis_deg);
      const std::string d_cm = std::to_string(static_cast<int>(std::lround(f.distance_m * 100)));
      if (f.distance_m <= 2.0 && off <= 30.0) {
        count("detector_recall_2m", hit);
        count("detector_recall_2m_" + f.target, hit);
        count("detector_recall_2m_confident", confident_hit);
      }
      if (off <= 30.0) count("recall_facing_d" + d_cm + "cm", hit);
      if (f.distance_m <= 2.0) count("detector_recall_2m_60deg", hit);
      count("detector_recall_3m_60deg", hit);
      count("recall_d" + d_cm + "cm", hit);
      count("recall_off" + std::to_string(static_cast<int>(off)) + "deg", hit);
    };
    for (const Frame& f : data.positives) run(f);
    for (const Frame& f : data.negatives) run(f);
  }
  for (const auto& [name, tally] : recall) state.counters[name] = tally.Rate();
  state.counters["detector_false_frame_rate"] = static_cast<double>(false_frames) / frames;
  state.counters["detector_false_frame_rate_confident"] = static_cast<double>(confident_false_frames) / frames;
  state.counters["detector_position_error_p50_m"] = Percentile(position_errors, 0.5);
  state.counters["detector_position_error_p90_m"] = Percentile(position_errors, 0.9);
  state.counters["frames_target"] = static_cast<double>(data.positives.size());
  state.counters["frames_negative"] = static_cast<double>(data.negatives.size());
  state.counters["seed"] = static_cast<double>(Seed(set));
  for (const auto& [label, n] : false_by_label) state.counters["false_" + label] = n;
}
BENCHMARK_CAPTURE(BM_RenderedRecall, tuning, kTuning)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_RenderedRecall, held_out, kHeldOut)->Unit(benchmark::kMillisecond)->Iterations(1);

// Where a bearing around the object lies: within ±45° of its front axis, of
// its back axis, or neither.
const char* Side(double bearing_deg) {
  const double b = std::abs(bearing_deg);
  return b <= 45.0 ? "front" : b >= 135.0 ? "back" : "side";
}

// Recall on the targets in situ in cas_floor, seen from wherever a search's
// views stand (header comment). Each view is rendered, detected and dropped
// as it goes (the set is not kept), so the time is rendering and detecting.
void BM_InSituRecall(benchmark::State& state) {
  const std::shared_ptr<const ObjectDetector> detector = GetDetector();
  const sim::World cas = Check(sim::LoadWorld("tools/sim/worlds/cas_floor.yaml"), "world");
  const render::RgbCamera camera = Check(render::RgbCamera::Create(), "camera");
  std::map<std::string, Tally> recall;  // by figure name
  std::map<std::string, int> views;     // visible views, by figure name
  int poses = 0;
  int not_free = 0;
  int hidden = 0;
  int false_frames = 0;
  std::vector<double> position_errors;
  for (auto _ : state) {
    recall.clear();
    views.clear();
    poses = not_free = hidden = false_frames = 0;
    position_errors.clear();
    // Placements and depth noise draw from streams of their own, so --no_depth
    // sees the same placements and views.
    std::mt19937_64 placement_rng(kInSituSeed);
    std::mt19937_64 noise_rng(kInSituSeed + 1);
    Dump dump(kInSitu);
    int frames = 0;
    for (const std::string& target : kTargets) {
      const sim::ObjectLabel label = *sim::ParseObjectLabel(target);
      for (int k = 0; k < kInSituPlacements; ++k) {
        const sim::ObjectSpec spec =
            Check(sim::SampleObjectPlacement(cas, label, "target", sim::PaperTargetRooms(label), placement_rng),
                  "target placement");
        const sim::World world = Check(sim::WithObjects(cas, {spec}), "target placement");
        const int object_index = world.FindObject("target");
        const sim::Object& object = world.objects()[static_cast<size_t>(object_index)];
        const render::Vec3 c_map{object.X_map_object.p.x, object.X_map_object.p.y,
                                 object.z_m + 0.5 * object.size_m[2]};
        render::Renderer renderer = Check(render::Renderer::Create(world), "renderer");
        for (double d : kInSituDistancesM) {
          for (int step = 0; step < 12; ++step) {
            const double bearing_deg = step <= 6 ? 30.0 * step : 30.0 * step - 360.0;  // (−180, 180]
            // The object's front faces its local −y.
            const double a = object.X_map_object.yaw_rad - std::numbers::pi / 2 + bearing_deg * kDeg;
            const sim::Vec2 p{c_map.x + d * std::cos(a), c_map.y + d * std::sin(a)};
            ++poses;
            if (world.RoomAt(p) < 0 || world.obstacles().CircleCollision(p, 0.25, {0.0, 1.5})) {
              ++not_free;
              continue;
            }
            const double heading = std::atan2(c_map.y - p.y, c_map.x - p.x);
            const double tilt = std::atan2(1.4 - c_map.z, d);  // positive looks down
            const render::PinholeCamera pinhole = Check(camera.At({p, heading}, 0.0, tilt), "camera pose");
            Frame f;
            cv::Mat surface_ids;
            if (!renderer.RenderColor(world, pinhole, &f.image, &surface_ids).ok()) Die("render colour");
            // Visible: the ray through the target's centre meets the target first.
            const std::optional<render::Pixel> px = pinhole.Project(c_map);
            if (!px || !pinhole.InImage(*px) ||
                surface_ids.at<int32_t>(static_cast<int>(std::lround(px->v)), static_cast<int>(std::lround(px->u))) !=
                    render::EncodeSurfaceId(render::SurfaceKind::kObject, object_index)) {
              ++hidden;
              continue;
            }
            if (!Options().no_depth) RenderNoisyDepth(renderer, world, pinhole, noise_rng, &f.depth);
            f.K = ToPerception(pinhole.intrinsics());
            f.X_map_optical = ToPerception(pinhole.X_map_optical());
            f.target = target;
            f.p_map_target = cv::Vec3d(c_map.x, c_map.y, c_map.z);
            f.distance_m = f.actual_distance_m = d;
            f.off_axis_deg = f.actual_off_axis_deg = bearing_deg;
            // Only the view's target, as a search's PROCESSVIEW asks.
            absl::StatusOr<std::vector<Detection>> found =
                detector->Detect(f.image, f.depth, f.K, LabelSelection::Of({target}));
            if (!found.ok()) Die(std::string(found.status().message()));
            LocateInFrame(f.X_map_optical, &*found);
            bool hit = false;
            bool confident_hit = false;
            std::vector<bool> truth;
            for (const Detection& det : *found) {
              const double error = cv::norm(*det.p_frame_m - f.p_map_target);
              truth.push_back(det.label == target && error <= kTruePositiveRadiusM);
              if (truth.back()) {
                if (!hit) position_errors.push_back(error);
                hit = true;
                confident_hit = confident_hit || det.confidence >= kExecutiveMinConfidence;
              }
            }
            if (std::find(truth.begin(), truth.end(), false) != truth.end()) ++false_frames;
            dump.Add(frames++, f, *found, truth, hit);
            const std::string d_cm = std::to_string(static_cast<int>(std::lround(d * 100)));
            const std::string side = Side(bearing_deg);
            recall["detector_recall_in_situ"].Count(hit);
            recall["detector_recall_in_situ_" + target].Count(hit);
            recall["detector_recall_in_situ_confident"].Count(confident_hit);
            recall["in_situ_d" + d_cm + "cm"].Count(hit);
            recall["in_situ_" + side].Count(hit);
            for (const std::string& bin : {std::string(), "_" + target, "_d" + d_cm + "cm", "_" + side}) {
              ++views["in_situ_views" + bin];
            }
          }
        }
      }
    }
  }
  for (const auto& [name, tally] : recall) state.counters[name] = tally.Rate();
  for (const auto& [name, n] : views) state.counters[name] = n;
  const int n = views["in_situ_views"];
  state.counters["in_situ_false_frame_rate"] = n > 0 ? static_cast<double>(false_frames) / n : std::nan("");
  state.counters["in_situ_position_error_p50_m"] = Percentile(position_errors, 0.5);
  state.counters["in_situ_position_error_p90_m"] = Percentile(position_errors, 0.9);
  state.counters["in_situ_poses"] = poses;
  state.counters["in_situ_poses_not_free"] = not_free;
  state.counters["in_situ_hidden"] = hidden;
  state.counters["in_situ_placements"] = static_cast<double>(kTargets.size()) * kInSituPlacements;
  state.counters["in_situ_seed"] = static_cast<double>(kInSituSeed);
}
BENCHMARK(BM_InSituRecall)->Unit(benchmark::kMillisecond)->Iterations(1);

// Takes this program's own flags out of argv; false (after a message) on a bad one.
bool ParseProgramFlags(int* argc, char** argv) {
  int kept = 1;
  for (int i = 1; i < *argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--held_out_seed=", 0) == 0) {
      const std::string value = arg.substr(16);
      char* end = nullptr;
      const unsigned long long seed = std::strtoull(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || value[0] == '-') {
        std::fprintf(stderr, "detector_benchmark: --held_out_seed wants a non-negative integer, got '%s'\n",
                     value.c_str());
        return false;
      }
      Options().held_out_seed = seed;
    } else if (arg.rfind("--detector_options=", 0) == 0) {
      Options().detector_options = arg.substr(19);
    } else if (arg == "--no_depth") {
      Options().no_depth = true;
    } else if (arg.rfind("--dump_dir=", 0) == 0) {
      Options().dump_dir = arg.substr(11);
      if (Options().dump_dir.empty()) {
        std::fprintf(stderr, "detector_benchmark: --dump_dir wants a directory\n");
        return false;
      }
    } else {
      argv[kept++] = argv[i];
    }
  }
  *argc = kept;
  return true;
}

}  // namespace
}  // namespace avs::onboard::perception

int main(int argc, char** argv) {
  if (!avs::onboard::perception::ParseProgramFlags(&argc, argv)) return 2;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::AddCustomContext("held_out_seed", std::to_string(avs::onboard::perception::Options().held_out_seed));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
