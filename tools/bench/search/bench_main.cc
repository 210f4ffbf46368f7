// avs-bench: whole object searches in-process on simulated time (DESIGN.md §7,
// §8) — methods × worlds × targets × start poses × placements × map modes, in
// parallel, the same episodes for every method — writing one JSON line per
// trial and a summary (JSON and markdown). Worlds are shipped or given files
// (--worlds) and office floors generated in-process (--generated, the
// generalisation preset), each written to OUT/worlds/NAME.yaml.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "onboard/common/flags.h"
#include "opencv2/core.hpp"
#include "tools/bench/search/experiment.h"
#include "tools/bench/search/figures.h"
#include "tools/bench/search/json.h"
#include "tools/bench/search/known_maps.h"
#include "tools/bench/search/profile.h"
#include "tools/bench/search/summary.h"
#include "tools/sim/world/world_file.h"
#include "tools/sim/worldgen/worldgen.h"

namespace avs::bench {
namespace {

constexpr int kBadUsage = 2;

namespace wg = sim::worldgen;

struct Preset {
  std::string methods, worlds, targets;
  int64_t starts = 1, placements = 1;
  double time_limit_s = 1800;
  std::string map_modes = "unknown";
  int64_t generated = 0;  // generated worlds (--generated)
};

const std::map<std::string, Preset>& Presets() {
  static const std::map<std::string, Preset> presets = {
      // A smoke test of every method on the paper's small floor (Fig. 11): one
      // cereal-box episode each.
      {"quick", {"informed,uninformed,frontier,oracle", "three_rooms", "cereal_box", 1, 1, 900}},
      // The paper's protocol (§VIII-B): cas_floor from the corridor's west end,
      // 12 placements of each of the three targets = 36 trials per method and map
      // mode, with an unknown and with a known map (Fig. 9's two cases).
      {"paper",
       {"informed,uninformed,frontier,oracle", "cas_floor", "cereal_box,stapler,mug", 1, 12, 3600, "unknown,known"}},
      // Generalisation: 20 generated floors (seeds 1..20, 8..16 rooms, the three
      // layouts in turn), one placement of each target, unknown map. The floors
      // cover 191-518 m^2 against cas_floor's 396 m^2, so the paper preset's
      // 3600 s scales by the largest floor's area over cas_floor's (x 1.31, 4710 s),
      // rounded up to 4800 s: the uninformed baseline, whose time grows with the
      // floor it covers (paper §VIII-B: 36.4 min mean on cas_floor), keeps the
      // same headroom.
      {"generalisation",
       {"informed,uninformed,frontier,oracle", "", "cereal_box,stapler,mug", 1, 1, 4800, "unknown", 20}},
  };
  return presets;
}

std::vector<std::string> SplitList(const std::string& list) {
  std::vector<std::string> out;
  for (absl::string_view item : absl::StrSplit(list, ',', absl::SkipWhitespace())) {
    out.emplace_back(item.data(), item.size());
  }
  return out;
}

int Usage(const std::string& message) {
  std::cerr << "avs-bench: " << message << "\n";
  return kBadUsage;
}

std::string PresetNames() {
  std::vector<std::string> names;
  for (const auto& [name, preset] : Presets()) names.push_back(name);
  return absl::StrJoin(names, ", ");
}

// "MIN..MAX" or "K" (= K..K). False if it is neither.
bool ParseRoomRange(const std::string& text, int* min_rooms, int* max_rooms) {
  const std::vector<std::string> parts = absl::StrSplit(text, "..");
  if (parts.size() > 2 || !absl::SimpleAtoi(parts[0], min_rooms)) return false;
  return parts.size() == 1 ? (*max_rooms = *min_rooms, true) : absl::SimpleAtoi(parts[1], max_rooms);
}

double FloorAreaM2(const sim::World& world) {
  double area = 0;
  for (const sim::Room& r : world.rooms()) area += r.area_m2;
  return area;
}

int NonCorridorRooms(const sim::World& world) {
  return static_cast<int>(std::count_if(world.rooms().begin(), world.rooms().end(), [](const sim::Room& r) {
    return r.category != sim::RoomCategory::kCorridor;
  }));
}

// The worlds for summary.md: how many, and one row each with where it came from.
std::string WorldsMarkdown(const std::vector<WorldEntry>& worlds, int generated, const std::string& worlds_dir) {
  std::string md = absl::StrFormat("Worlds: %d (%d named, %d generated", static_cast<int>(worlds.size()),
                                   static_cast<int>(worlds.size()) - generated, generated);
  if (generated > 0) md += " into " + worlds_dir + "/NAME.yaml, rerun one with --worlds that file";
  md += ").\n\n| world | rooms | floor m² | source |\n|---|---|---|---|\n";
  for (const WorldEntry& w : worlds) {
    md += absl::StrFormat("| %s | %d | %.0f | `%s` |\n", w.name, NonCorridorRooms(*w.world), FloorAreaM2(*w.world),
                          w.source);
  }
  return md;
}

std::string WorldsJson(const std::vector<WorldEntry>& worlds) {
  std::vector<std::string> items;
  for (const WorldEntry& w : worlds) {
    items.push_back(JsonObject()
                        .Str("name", w.name)
                        .Int("rooms", NonCorridorRooms(*w.world))
                        .Num("floor_m2", FloorAreaM2(*w.world))
                        .Str("source", w.source)
                        .str());
  }
  return JsonArray(items);
}

std::string SkippedText(const SkippedEpisodes& s) {
  return absl::StrFormat("%s in %s: %d episode%s skipped (%s)", s.target, s.world, s.episodes,
                         s.episodes == 1 ? "" : "s", s.reason);
}

std::string SkippedJson(const std::vector<SkippedEpisodes>& skipped) {
  std::vector<std::string> items;
  for (const SkippedEpisodes& s : skipped) {
    items.push_back(JsonObject()
                        .Str("world", s.world)
                        .Str("target", s.target)
                        .Int("episodes", s.episodes)
                        .Str("reason", s.reason)
                        .str());
  }
  return JsonArray(items);
}

std::string Now(double t_s) { return absl::StrFormat("%7.1f s", t_s); }

// Prints a trial's decisions, actions, detections and place-map changes to stderr (--verbose).
SimSearchEnvironment::Observer VerboseObserver(std::mutex* log_mu, const std::string& tag) {
  auto last_counts = std::make_shared<std::string>();
  return [log_mu, tag, last_counts](double t_s, const sim::Pose2& X, const avs::v1::SearchEvent& e) {
    std::string text;
    if (e.has_decision()) text = "decision: " + e.decision().trigger();
    if (e.has_action()) {
      text = absl::StrFormat("action %s subject %d command %d outcome %s",
                             avs::v1::ActionType_Name(e.action().action()), e.action().subject_id(),
                             e.action().command_id(), avs::v1::CommandOutcome_Name(e.action().outcome()));
    }
    if (e.has_detection()) {
      text = absl::StrFormat("detection %s (%.2f) at (%.2f, %.2f, %.2f) %s", e.detection().label(),
                             e.detection().confidence(), e.detection().position().x(), e.detection().position().y(),
                             e.detection().position().z(), e.detection().header().frame_id());
    }
    if (e.has_beliefs()) {  // when the map's shape changed
      const std::string counts =
          absl::StrFormat("%d places, %d placeholders, %d doors, %d rooms", e.beliefs().places_size(),
                          e.beliefs().placeholders_size(), e.beliefs().doors_size(), e.beliefs().rooms_size());
      if (counts != *last_counts) text = "place map: " + counts;
      *last_counts = counts;
    }
    if (text.empty()) return;
    std::lock_guard<std::mutex> lock(*log_mu);
    std::cerr << tag << " " << Now(t_s) << absl::StrFormat(" (%.2f, %.2f, %4.0f°) ", X.p.x, X.p.y, X.yaw_rad * 180 / M_PI)
              << text << "\n";
  };
}

// bars.{svg,png} from the summary; per world, the first episode's trajectories
// (trajectories.{svg,png}, or trajectories_WORLD.{svg,png} with several worlds).
// False (and a message) if a figure could not be written.
bool WriteFigures(const std::vector<TrialResult>& results, const std::vector<GroupSummary>& groups,
                  const ExperimentSpec& spec, const std::string& preset, const std::string& out_dir) {
  std::vector<std::string> written;
  bool ok = true;
  auto report = [&](const absl::Status& s, const std::string& stem) {
    if (s.ok()) {
      written.push_back(stem + ".svg/.png");
    } else {
      std::cerr << "avs-bench: figure " << stem << ": " << s.message() << "\n";
      ok = false;
    }
  };
  std::string worlds = absl::StrCat(spec.worlds.size(), " worlds");
  if (spec.worlds.size() <= 3) {
    worlds.clear();
    for (const WorldEntry& w : spec.worlds) worlds += (worlds.empty() ? "" : ", ") + w.name;
  }
  report(WriteSummaryBars(groups, absl::StrCat("avs-bench ", preset, ": ", worlds), out_dir + "/bars"),
         out_dir + "/bars");
  for (const WorldEntry& w : spec.worlds) {
    for (MapMode mode : spec.map_modes) {
      const auto first = std::find_if(results.begin(), results.end(), [&](const TrialResult& r) {
        return r.spec.world == w.name && r.spec.map_mode == mode;
      });
      if (first == results.end()) continue;
      // The first map mode's figure keeps the plain name; the known map's is *_known.
      const std::string suffix = mode == spec.map_modes.front() ? "" : std::string("_") + MapModeName(mode);
      const std::string stem =
          out_dir + (spec.worlds.size() == 1 ? "/trajectories" : "/trajectories_" + w.name) + suffix;
      report(WriteEpisodeTrajectories(results, static_cast<size_t>(first - results.begin()), stem), stem);
    }
  }
  if (!written.empty()) {
    std::cerr << "avs-bench: figures ";
    for (size_t i = 0; i < written.size(); ++i) std::cerr << (i > 0 ? ", " : "") << written[i];
    std::cerr << "\n";
  }
  return ok;
}

int Run(int argc, char** argv) {
  std::string preset_name = "quick", methods, worlds, targets, map_modes;
  std::string out_dir = "build/bench/search", json_path, summary_json_path, summary_md_path, maps_dir;
  double mapping_time_limit_s = MappingRunOptions{}.time_limit_s;
  std::string robot_config = "firmware_config/robot.yaml";
  std::string commonsense = offboard::knowledge::kDefaultCommonsensePath;
  std::string learned = offboard::knowledge::kDefaultLearnedPath;
  int64_t starts = 0, placements = 0, seed = 1;
  int64_t jobs = static_cast<int64_t>(std::max(1u, std::thread::hardware_concurrency()));
  double time_limit_s = 0, view_processing_s = BenchRobotOptions{}.view_processing_s, tolerance_m = 0.5;
  double reward_s = kBenchRewardS;
  double costmap_radius_m = offboard::mapping::CostmapOptions{}.robot_radius_m;
  double place_map_period_s = offboard::world_model::WorldModelOptions{}.place_map_period_s;
  int64_t max_view_rounds = offboard::executive::ExecutiveOptions{}.max_view_rounds;
  double unknown_mass_fraction = offboard::executive::ExecutiveOptions{}.distribution.unknown_mass_fraction;
  double keep_clear_m = -1;  // the robot config's robot_radius_m + safety_margin_m
  bool verbose = false, dry_run = false, plots = true;
  bool depth_obstacles = offboard::world_model::WorldModelOptions{}.depth_obstacles;
  std::string target_recall;
  const GeneratedWorldsOptions generated_defaults;
  int64_t generated = 0, generated_seed = static_cast<int64_t>(generated_defaults.seed);
  std::string generated_rooms = absl::StrCat(generated_defaults.min_rooms, "..", generated_defaults.max_rooms);
  std::string generated_layouts = "double_loaded,l_shaped,two_corridors_lobby";
  double generated_closed_doors = generated_defaults.closed_door_fraction;
  common::FlagParser flags(
      "avs-bench", "avs-bench [--preset quick|paper|generalisation] [flags]",
      "Runs whole object searches in-process on simulated time: the robot's control loop, CAN drives,\n"
      "laser, cameras and ORB detector; the server's world model, semantics, planner and executive. Trials\n"
      "are methods x worlds x targets x start poses x placements x map modes; every method runs the same\n"
      "start poses and target placements (the paper's rules: cereal_box in kitchens, stapler in offices or\n"
      "meeting rooms, mug in any room but a corridor). Writes one JSON line per trial (--json) and a summary\n"
      "per method and map mode (--summary-json, --summary-md; the table is printed too), and figures as SVG and\n"
      "PNG into --out: bars (mean trajectory length and search time with 95% intervals per method and map mode)\n"
      "and trajectories (one episode's true paths per method over the floor plan; trajectories_WORLD with\n"
      "several worlds). Flags given override the preset's. Exit codes: 0 ok, 1 a trial could not run or a\n"
      "figure could not be written, 2 bad usage, config or world.\n"
      "Generated worlds (--generated N; the generalisation preset: 20): office floors made in-process by\n"
      "tools/sim/worldgen. World i = 0..N-1 has seed --generated-seed + i, layout i of --generated-layouts (in\n"
      "turn), MIN + floor(frac(i x 0.618...) x (MAX - MIN + 1)) rooms of --generated-rooms MIN..MAX (the\n"
      "golden-ratio sequence: spread over the range, and world i is the same whatever N), the generator's\n"
      "default category mix (from 2 rooms always a kitchen and an office) and name gen_LAYOUT_kROOMS_sSEED.\n"
      "They join the --worlds list, or replace the preset's worlds when --worlds is not given. Each is written\n"
      "to OUT/worlds/NAME.yaml (with --dry-run too), its header holding the avs-worldgen command that\n"
      "regenerates it; --worlds OUT/worlds/NAME.yaml reruns its trials (same name, so the same episodes and\n"
      "known map). A target that cannot be placed in a world (no kitchen: no cereal box) skips those\n"
      "episodes with a note.");
  flags.AddString("preset", &preset_name,
                  "quick (three_rooms, one cereal-box episode per method) | paper (cas_floor, 3 targets x 12 "
                  "placements = 36 trials per method and map mode, unknown and known map) | generalisation (20 "
                  "generated worlds x 3 targets x 1 placement = 60 trials per method, unknown map, 4800 s limit)");
  flags.AddString("methods", &methods,
                  "comma-separated: " + MethodNames() + " (oracle: the shortest path to a view of the target, the lower bound)");
  flags.AddString("worlds", &worlds, "comma-separated world names (tools/sim/worlds/NAME.yaml) or .yaml paths");
  flags.AddInt("generated", &generated,
               absl::StrCat("generated worlds to add, 0-", kMaxGeneratedWorlds, " (see above; generalisation: 20)"));
  flags.AddInt("generated-seed", &generated_seed, "seed of generated world 0; world i has this + i");
  flags.AddString("generated-rooms", &generated_rooms,
                  absl::StrCat("rooms of the generated worlds (besides corridors and lobby): MIN..MAX or K, ",
                               kMinGeneratedRooms, "-", wg::kMaxRooms));
  flags.AddString("generated-layouts", &generated_layouts,
                  "comma-separated layouts the generated worlds take in turn: double_loaded, l_shaped, "
                  "two_corridors_lobby");
  flags.AddDouble("generated-closed-doors", &generated_closed_doors,
                  "fraction of the generated rooms' doors that are closed, 0-1 (rooms behind them are unreachable "
                  "and a target placed there cannot be found, as the kitchen of the paper's Fig. 11 c)");
  flags.AddString("targets", &targets, "comma-separated target labels: cereal_box, stapler, mug");
  flags.AddInt("starts", &starts, "start poses per world (the first is the world's robot.start)");
  flags.AddInt("placements", &placements, "target placements per world, target and start pose (drawn by the paper's rules; a placement no reachable pose lets the camera see is drawn again)");
  flags.AddString("map-modes", &map_modes,
                  "comma-separated: unknown (the robot explores), known (it starts from the map of an earlier run "
                  "of the world: one mapping run per world builds it into --maps-dir, or reuses it)");
  flags.AddString("maps-dir", &maps_dir, "where the known maps are kept, one folder per world (default OUT/maps)");
  flags.AddDouble("mapping-time-limit-s", &mapping_time_limit_s,
                  "simulated time limit of a known map's mapping run (frontier exploration)");
  flags.AddInt("seed", &seed, "base seed of placements, start poses and simulator noise");
  flags.AddDouble("time-limit-s", &time_limit_s, "per-trial limit in simulated seconds");
  flags.AddInt("jobs", &jobs, "trials run in parallel (default: number of cores)");
  flags.AddString("out", &out_dir, "directory for trials.jsonl, summary.json, summary.md and the figures");
  flags.AddString("json", &json_path, "the per-trial JSON lines (default OUT/trials.jsonl)");
  flags.AddString("summary-json", &summary_json_path, "the summary as JSON (default OUT/summary.json)");
  flags.AddString("summary-md", &summary_md_path, "the summary as markdown (default OUT/summary.md)");
  flags.AddString("robot-config", &robot_config, "robot config YAML (geometry, limits, cameras, detector models)");
  flags.AddString("commonsense", &commonsense, "default knowledge: commonsense.yaml");
  flags.AddString("learned", &learned, "default knowledge: learned.yaml");
  flags.AddDouble("view-processing-s", &view_processing_s, "simulated seconds from a view's capture to its detections");
  flags.AddDouble("found-tolerance-m", &tolerance_m, "a FOUND counts as success within this of the target (3-D)");
  flags.AddDouble("reward-s", &reward_s, "the planner's R (paper eq. of §VII-B: c = sum cost + R (1 - prod p)), seconds");
  flags.AddDouble("costmap-radius-m", &costmap_radius_m,
                  "the server costmap's robot radius (lethal band around obstacles) for planned paths");
  flags.AddDouble("costmap-keep-clear-m", &keep_clear_m,
                  "the costmap's keep-clear band (costmap.h keep_clear_m): paths avoid passing nearer to obstacles "
                  "than this where they can; default the robot config's robot_radius_m + safety_margin_m, 0 off");
  flags.AddInt("max-view-rounds", &max_view_rounds,
               "rounds of views per room in the informed search (executive.h max_view_rounds; 1: a room's views "
               "are planned once)");
  flags.AddDouble("unknown-mass-fraction", &unknown_mass_fraction,
                  "share of a room's object probability on the cells of its OctoMap not seen yet, [0, 1) "
                  "(target_distribution.h unknown_mass_fraction): views look into what the map has not shown");
  flags.AddString("target-recall", &target_recall,
                  "comma-separated LABEL=RECALL, RECALL in (0, 1]: the search for that target plans with this "
                  "p(detect | in view) and a sensor model missing with 1 - it (executive.h target_recall; e.g. "
                  "detector_benchmark's detector_recall_in_situ_<label>); other targets keep 0.9");
  flags.AddBool("depth-obstacles", &depth_obstacles,
                "the server's costmaps also hold what the depth camera saw occupied between 0.15 and 1.5 m (table "
                "tops, chair seats: world_model.h depth_obstacles)");
  flags.AddDouble("place-map-period-s", &place_map_period_s,
                  "how often (robot time) the server refreshes the place map and beliefs; the server's default");
  flags.AddBool("verbose", &verbose, "print every decision and action of every trial to stderr");
  flags.AddBool("dry-run", &dry_run, "print the planned trials (and write the generated worlds) and exit");
  flags.AddBool("plots", &plots, "write the figures (bars, trajectories; .svg and .png) into --out");
  int exit_code = 0;
  if (!flags.ParseFlagsOnly(argc, argv, &exit_code)) return exit_code;

  const auto preset_it = Presets().find(preset_name);
  if (preset_it == Presets().end()) {
    return Usage("--preset: unknown preset '" + preset_name + "' (" + PresetNames() + ")");
  }
  const Preset& preset = preset_it->second;
  if (!flags.WasSet("methods")) methods = preset.methods;
  if (!flags.WasSet("worlds")) worlds = preset.worlds;
  if (!flags.WasSet("targets")) targets = preset.targets;
  if (!flags.WasSet("starts")) starts = preset.starts;
  if (!flags.WasSet("placements")) placements = preset.placements;
  if (!flags.WasSet("time-limit-s")) time_limit_s = preset.time_limit_s;
  if (!flags.WasSet("map-modes")) map_modes = preset.map_modes;
  if (!flags.WasSet("generated")) generated = preset.generated;
  // The generated worlds: their options, checked flag by flag.
  GeneratedWorldsOptions generation;
  if (generated < 0 || generated > kMaxGeneratedWorlds) {
    return Usage(absl::StrCat("--generated: must be in [0, ", kMaxGeneratedWorlds, "], got ", generated));
  }
  generation.count = static_cast<int>(generated);
  for (const char* flag : {"generated-seed", "generated-rooms", "generated-layouts", "generated-closed-doors"}) {
    if (generated == 0 && flags.WasSet(flag)) {
      return Usage(absl::StrCat("--", flag, ": only with generated worlds (--generated N or --preset generalisation)"));
    }
  }
  if (generated_seed < 0) return Usage(absl::StrCat("--generated-seed: must be >= 0, got ", generated_seed));
  generation.seed = static_cast<uint64_t>(generated_seed);
  if (!ParseRoomRange(generated_rooms, &generation.min_rooms, &generation.max_rooms)) {
    return Usage("--generated-rooms: expected MIN..MAX (e.g. 8..16) or K, got '" + generated_rooms + "'");
  }
  if (generation.min_rooms < kMinGeneratedRooms || generation.max_rooms > wg::kMaxRooms ||
      generation.min_rooms > generation.max_rooms) {
    return Usage(absl::StrCat("--generated-rooms: need ", kMinGeneratedRooms, " <= MIN <= MAX <= ", wg::kMaxRooms,
                              " (fewer than 2 rooms have no kitchen), got '", generated_rooms, "'"));
  }
  generation.layouts.clear();
  for (const std::string& l : SplitList(generated_layouts)) {
    const std::optional<wg::Layout> layout = wg::ParseLayout(l);
    if (!layout) {
      return Usage("--generated-layouts: unknown layout '" + l + "' (double_loaded, l_shaped, two_corridors_lobby)");
    }
    generation.layouts.push_back(*layout);
  }
  if (generation.layouts.empty()) return Usage("--generated-layouts: needs at least one layout");
  if (!(generated_closed_doors >= 0 && generated_closed_doors <= 1)) {
    return Usage("--generated-closed-doors: must be a fraction in [0, 1]");
  }
  generation.closed_door_fraction = generated_closed_doors;
  if (!(mapping_time_limit_s > 0) || !std::isfinite(mapping_time_limit_s)) {
    return Usage("--mapping-time-limit-s: must be > 0");
  }
  if (jobs < 1) return Usage("--jobs: must be >= 1");
  if (starts < 1 || starts > 10000) return Usage("--starts: must be in [1, 10000]");
  if (placements < 1 || placements > 10000) return Usage("--placements: must be in [1, 10000]");
  if (!(time_limit_s > 0) || !std::isfinite(time_limit_s)) return Usage("--time-limit-s: must be > 0");
  if (!(view_processing_s >= 0) || !std::isfinite(view_processing_s)) {
    return Usage("--view-processing-s: must be >= 0");
  }
  if (!(tolerance_m > 0) || !std::isfinite(tolerance_m)) return Usage("--found-tolerance-m: must be > 0");
  if (seed < 0) return Usage("--seed: must be >= 0");
  if (!(reward_s > 0) || !std::isfinite(reward_s)) return Usage("--reward-s: must be > 0");
  if (!(costmap_radius_m > 0) || costmap_radius_m > 2) return Usage("--costmap-radius-m: must be in (0, 2]");
  if (max_view_rounds < 1 || max_view_rounds > 10) return Usage("--max-view-rounds: must be in 1..10");
  if (!(unknown_mass_fraction >= 0 && unknown_mass_fraction < 1)) {
    return Usage("--unknown-mass-fraction: must be in [0, 1)");
  }
  std::map<std::string, double> recall_by_target;
  for (const std::string& item : SplitList(target_recall)) {
    const std::vector<std::string> kv = absl::StrSplit(item, '=');
    double recall = 0;
    if (kv.size() != 2 || !absl::SimpleAtod(kv[1], &recall)) {
      return Usage("--target-recall: '" + item + "' is not LABEL=RECALL");
    }
    const std::optional<sim::ObjectLabel> label = sim::ParseObjectLabel(kv[0]);
    if (!label || !sim::Info(*label).is_target) {
      return Usage("--target-recall: '" + kv[0] + "' is not a target label (cereal_box, stapler, mug)");
    }
    if (!(recall > 0 && recall <= 1)) return Usage("--target-recall: " + kv[0] + "'s recall must be in (0, 1]");
    recall_by_target[kv[0]] = recall;
  }
  if (keep_clear_m != -1 && !(keep_clear_m >= 0 && keep_clear_m <= 2)) {
    return Usage("--costmap-keep-clear-m: must be in [0, 2]");
  }
  if (!(place_map_period_s > 0) || place_map_period_s > 60) return Usage("--place-map-period-s: must be in (0, 60]");

  ExperimentSpec spec;
  spec.starts = static_cast<int>(starts);
  spec.placements = static_cast<int>(placements);
  spec.seed = static_cast<uint64_t>(seed);
  spec.time_limit_s = time_limit_s;
  for (const std::string& m : SplitList(methods)) {
    const std::optional<Method> method = ParseMethod(m);
    if (!method) return Usage("--methods: unknown method '" + m + "' (" + MethodNames() + ")");
    spec.methods.push_back(*method);
  }
  spec.map_modes.clear();
  for (const std::string& m : SplitList(map_modes)) {
    if (m != "unknown" && m != "known") return Usage("--map-modes: unknown map mode '" + m + "' (unknown, known)");
    const MapMode mode = m == "known" ? MapMode::kKnown : MapMode::kUnknown;
    if (std::find(spec.map_modes.begin(), spec.map_modes.end(), mode) != spec.map_modes.end()) {
      return Usage("--map-modes: '" + m + "' is given twice");
    }
    spec.map_modes.push_back(mode);
  }
  for (const std::string& t : SplitList(targets)) {
    const std::optional<sim::ObjectLabel> label = sim::ParseObjectLabel(t);
    if (!label || !sim::Info(*label).is_target) {
      return Usage("--targets: '" + t + "' is not a search target (cereal_box, stapler, mug)");
    }
    spec.targets.push_back(t);
  }
  // Named worlds (--worlds, or the preset's unless generated worlds replace them), then the generated ones.
  const bool named_from_preset = !flags.WasSet("worlds");
  for (const std::string& w : SplitList(named_from_preset && generated > 0 ? std::string() : worlds)) {
    const bool is_path = w.find('/') != std::string::npos || absl::EndsWith(w, ".yaml");
    const std::string path = is_path ? w : "tools/sim/worlds/" + w + ".yaml";
    absl::StatusOr<sim::World> world = sim::LoadWorld(path);
    if (!world.ok()) return Usage("--worlds: " + std::string(world.status().message()));
    const std::string name = world->name();
    spec.worlds.push_back({name, std::make_shared<const sim::World>(*std::move(world)), path});
  }
  absl::StatusOr<std::vector<GeneratedWorldEntry>> generated_worlds = GenerateWorlds(generation);
  if (!generated_worlds.ok()) {
    std::cerr << "avs-bench: --generated: " << generated_worlds.status().message() << "\n";
    return 1;  // valid options: a generator failure
  }
  for (const GeneratedWorldEntry& g : *generated_worlds) spec.worlds.push_back(g.entry);
  for (size_t i = 0; i < spec.worlds.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (spec.worlds[i].name == spec.worlds[j].name) {
        return Usage("--worlds: world '" + spec.worlds[i].name + "' is given twice (" + spec.worlds[j].source +
                     "; " + spec.worlds[i].source + ")");
      }
    }
  }
  if (spec.methods.empty() || spec.targets.empty() || spec.worlds.empty() || spec.map_modes.empty()) {
    return Usage("--methods, --targets, --worlds (or --generated) and --map-modes need at least one entry each");
  }
  absl::StatusOr<TrialResources> resources = LoadTrialResources(robot_config, commonsense, learned);
  if (!resources.ok()) return Usage(std::string(resources.status().message()));
  resources->bench_robot.view_processing_s = view_processing_s;
  resources->found_tolerance_m = tolerance_m;
  resources->executive.reward_s = reward_s;
  resources->world_model.costmap.robot_radius_m = costmap_radius_m;
  if (keep_clear_m >= 0) {
    resources->world_model.costmap.keep_clear_m = keep_clear_m;
  } else {  // the robot config's band, never inside a larger --costmap-radius-m
    resources->world_model.costmap.keep_clear_m =
        std::max(resources->world_model.costmap.keep_clear_m, costmap_radius_m);
  }
  if (absl::Status s = offboard::mapping::ValidateCostmapOptions(resources->world_model.costmap); !s.ok()) {
    return Usage("--costmap-radius-m, --costmap-keep-clear-m: " + std::string(s.message()));
  }
  resources->executive.max_view_rounds = static_cast<int>(max_view_rounds);
  resources->executive.distribution.unknown_mass_fraction = unknown_mass_fraction;
  resources->executive.target_recall = recall_by_target;
  resources->world_model.place_map_period_s = place_map_period_s;
  resources->world_model.depth_obstacles = depth_obstacles;
  // Only targets some reachable pose lets the camera see (the oracle's views).
  spec.placement_check = SeeablePlacementCheck(*resources);
  std::vector<SkippedEpisodes> skipped;
  absl::StatusOr<std::vector<TrialSpec>> trials = PlanTrials(spec, &skipped);
  if (!trials.ok()) return Usage(std::string(trials.status().message()));
  for (const SkippedEpisodes& s : skipped) std::cerr << "avs-bench: " << SkippedText(s) << "\n";
  if (trials->empty()) return Usage("no target can be placed in any world (see above)");

  // The generated worlds' files, so that any trial can be rerun with --worlds OUT/worlds/NAME.yaml.
  const std::string worlds_dir = out_dir + "/worlds";
  if (!generated_worlds->empty()) {
    std::error_code ec;
    std::filesystem::create_directories(worlds_dir, ec);
    if (ec) return Usage("--out: cannot create " + worlds_dir + ": " + ec.message());
    for (const GeneratedWorldEntry& g : *generated_worlds) {
      const std::string path = worlds_dir + "/" + g.entry.name + ".yaml";
      std::ofstream f(path, std::ios::binary | std::ios::trunc);
      f << g.yaml;
      f.close();
      if (!f) return Usage("--out: cannot write " + path);
    }
    std::cerr << absl::StrFormat("avs-bench: %d generated worlds (seeds %d..%d, %s rooms) written to %s\n",
                                 static_cast<int>(generated_worlds->size()), generation.seed,
                                 generation.seed + generated_worlds->size() - 1, generated_rooms, worlds_dir);
  }
  const int episodes = static_cast<int>(trials->size() / (spec.methods.size() * spec.map_modes.size()));
  std::cerr << absl::StrFormat(
      "avs-bench: %d trials (%d methods x %d episodes x %d map modes) on %d worlds, time limit %.0f s simulated\n",
      static_cast<int>(trials->size()), static_cast<int>(spec.methods.size()), episodes,
      static_cast<int>(spec.map_modes.size()), static_cast<int>(spec.worlds.size()), time_limit_s);
  if (dry_run) {
    size_t width = 12;
    for (const WorldEntry& w : spec.worlds) width = std::max(width, w.name.size());
    for (size_t i = 0; i < trials->size(); ++i) {
      const TrialSpec& t = (*trials)[i];
      std::cout << absl::StrFormat("%4d %-10s %-7s %-*s %-10s start %d (%.2f, %.2f, %.2f) placement %d on %s seed %d\n",
                                   static_cast<int>(i), MethodName(t.method), MapModeName(t.map_mode),
                                   static_cast<int>(width), t.world, t.target, t.start_index, t.start.p.x, t.start.p.y,
                                   t.start.yaw_rad, t.placement_index, t.placement.on.value_or("(free)"), t.seed);
    }
    return 0;
  }

  if (json_path.empty()) json_path = out_dir + "/trials.jsonl";
  if (summary_json_path.empty()) summary_json_path = out_dir + "/summary.json";
  if (summary_md_path.empty()) summary_md_path = out_dir + "/summary.md";
  if (plots || !flags.WasSet("json") || !flags.WasSet("summary-json") || !flags.WasSet("summary-md")) {
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) return Usage("--out: cannot create " + out_dir + ": " + ec.message());
  }
  std::ofstream json(json_path, std::ios::trunc);
  if (!json) return Usage("--json: cannot write " + json_path);
  std::ofstream summary_json(summary_json_path, std::ios::trunc);
  if (!summary_json) return Usage("--summary-json: cannot write " + summary_json_path);
  std::ofstream summary_md(summary_md_path, std::ios::trunc);
  if (!summary_md) return Usage("--summary-md: cannot write " + summary_md_path);


  // One trial per thread, single-threaded inside: its CPU time is its own.
  cv::setNumThreads(1);
  std::mutex log_mu;
  // Known maps: one mapping run per world with known-map trials (or its archive reused).
  if (maps_dir.empty()) maps_dir = out_dir + "/maps";
  MappingRunOptions mapping;
  mapping.seed = static_cast<uint64_t>(seed);
  mapping.time_limit_s = mapping_time_limit_s;
  if (verbose) {
    mapping.observer_for = [&](const std::string& world) { return VerboseObserver(&log_mu, "[map " + world + "]"); };
  }
  if (std::find(spec.map_modes.begin(), spec.map_modes.end(), MapMode::kKnown) != spec.map_modes.end()) {
    std::cerr << "avs-bench: known maps in " << maps_dir
              << ": reused if valid, else one mapping run per world (frontier exploration)\n";
  }
  const double mapping_wall0 = WallNowS();
  absl::StatusOr<std::vector<KnownMapInfo>> known_maps = PrepareKnownMaps(
      &*trials, spec.worlds, maps_dir, *resources, mapping, static_cast<int>(jobs), [](const KnownMapInfo& m) {
        std::cerr << absl::StrFormat(
            "avs-bench: known map of %s %s %s: mapping run %s, %.1f m, %.1f min simulated, %d places, %d rooms, "
            "%d doors (%.1f s wall%s)\n",
            m.world, m.reused ? "reused from" : "built in", m.dir, m.run.outcome, m.run.trajectory_m,
            m.run.time_s / 60, m.run.places, m.run.rooms, m.run.doors, m.run.wall_s,
            m.reused ? "" : "; rebuilt because " + m.rebuilt_because);
      });
  if (!known_maps.ok()) {
    std::cerr << "avs-bench: known maps: " << known_maps.status().message() << "\n";
    return 1;
  }
  const double mapping_wall_s = WallNowS() - mapping_wall0;
  const int n_jobs = static_cast<int>(std::min<int64_t>(jobs, static_cast<int64_t>(trials->size())));
  std::cerr << absl::StrFormat("avs-bench: running on %d threads\n", n_jobs);
  ObserverFor observer_for;
  if (verbose) {
    observer_for = [&](size_t index) -> SimSearchEnvironment::Observer {
      return VerboseObserver(&log_mu,
                             absl::StrFormat("[%d %s]", static_cast<int>(index), MethodName((*trials)[index].method)));
    };
  }
  const double wall0 = WallNowS();
  bool any_error = false;
  const std::vector<TrialResult> results = RunTrials(
      *trials, *resources, n_jobs,
      [&](const TrialResult& r, size_t done, size_t total) {
        json << TrialJsonLine(r) << "\n";
        json.flush();
        any_error = any_error || r.outcome == "ERROR";
        std::lock_guard<std::mutex> lock(log_mu);
        std::cerr << absl::StrFormat(
            "avs-bench: [%d/%d] %-10s %s %s placement %d: %s%s, %.1f m, %.1f min simulated, %d views, %d collisions "
            "(%.1f s wall)\n",
            static_cast<int>(done), static_cast<int>(total), MethodName(r.spec.method), r.spec.world, r.spec.target,
            r.spec.placement_index, r.outcome, r.found ? (r.correct ? " (correct)" : " (WRONG PLACE)") : "",
            r.trajectory_m, r.time_s / 60, r.views, static_cast<int>(r.collisions), r.profile.total_s);
        if (r.outcome != "FOUND") std::cerr << "avs-bench:   " << r.reason << "\n";
      },
      observer_for);
  const double wall_s = WallNowS() - wall0;

  const std::vector<GroupSummary> groups = Summarize(results);
  const std::vector<PairedRatio> pairs = PairedRatios(results);
  const std::vector<WorldSummary> per_world = SummarizePerWorld(results);
  std::ostringstream command;
  for (int i = 0; i < argc; ++i) command << (i > 0 ? " " : "") << argv[i];
  const std::string context = absl::StrCat(
      "\"command\":", JsonString(command.str()), ",\"preset\":", JsonString(preset_name),
      ",\"trials\":", results.size(), ",\"jobs\":", n_jobs, ",\"wall_s\":", JsonNumber(wall_s),
      ",\"wall_s_per_trial\":", JsonNumber(results.empty() ? 0.0 : wall_s * n_jobs / results.size()),
      ",\"time_limit_s\":", JsonNumber(time_limit_s), ",\"seed\":", seed,
      ",\"known_maps_wall_s\":", JsonNumber(mapping_wall_s), ",\"known_maps\":", KnownMapsJson(*known_maps),
      ",\"worlds\":", WorldsJson(spec.worlds), ",\"skipped\":", SkippedJson(skipped),
      ",\"paired\":", PairedRatiosJson(pairs), ",\"per_world\":", PerWorldJson(per_world));
  std::string skipped_md;
  for (const SkippedEpisodes& s : skipped) skipped_md += "- " + SkippedText(s) + "\n";
  if (!skipped_md.empty()) skipped_md = "\nSkipped (the target cannot be placed by the paper's rules):\n\n" + skipped_md;
  std::string across;  // the cross-world sections
  for (const std::string& section : {PairedRatiosMarkdown(pairs), PerWorldMarkdown(per_world)}) {
    if (!section.empty()) across += "\n" + section;
  }
  summary_json << SummaryJson(groups, context) << "\n";
  const std::string md = absl::StrFormat(
      "# avs-bench: %s\n\n`%s`\n\n%d trials on %d threads, %.1f s wall (%.1f s per trial and thread).\n"
      "Trajectory and time over the successful trials (the paper's convention); views, collisions and planner "
      "CPU over all.\n\n%s\n%s%s%s%s",
      preset_name, command.str(), static_cast<int>(results.size()), n_jobs, wall_s,
      results.empty() ? 0.0 : wall_s * n_jobs / results.size(),
      WorldsMarkdown(spec.worlds, static_cast<int>(generated_worlds->size()), worlds_dir), skipped_md,
      SummaryMarkdown(groups), across,
      known_maps->empty() ? std::string()
                          : absl::StrFormat("\n%sKnown maps took %.1f s wall before the trials.\n",
                                            KnownMapsMarkdown(*known_maps), mapping_wall_s));
  summary_md << md;
  std::cout << md;
  std::cerr << "avs-bench: wrote " << json_path << ", " << summary_json_path << ", " << summary_md_path << "\n";
  if (!json || !summary_json || !summary_md) {
    std::cerr << "avs-bench: writing the results failed\n";
    return 1;
  }
  if (plots && !WriteFigures(results, groups, spec, preset_name, out_dir)) return 1;
  return any_error ? 1 : 0;
}

}  // namespace
}  // namespace avs::bench

int main(int argc, char** argv) { return avs::bench::Run(argc, argv); }
