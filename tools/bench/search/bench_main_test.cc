// avs-bench as a program: --help, the plan of the presets, generated worlds
// (the generalisation preset: 20 distinct worlds, reproducible files that
// avs-worldgen regenerates byte for byte and --worlds replays), and bad flags
// and inputs (a message naming the flag or file, exit code 2).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/support/process.h"

namespace avs::bench {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

struct Result {
  int code = -1;
  std::string out, err;
};

Result Bench(std::vector<std::string> args) {
  args.insert(args.begin(), avs::testing::BinPath("avs-bench"));
  const std::string dir = avs::testing::MakeTempDir();
  Result run;
  {
    avs::testing::Process p(args, dir, "bench");
    run.code = p.Wait(std::chrono::seconds(60)).value_or(-1);
    run.out = p.Stdout();
    run.err = p.Stderr();
  }
  std::filesystem::remove_all(dir);
  return run;
}

int Lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

// The lines of a dry run's plan, and their world (the fourth column).
std::vector<std::string> PlanLines(const std::string& out) {
  std::vector<std::string> lines;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}
std::string Column(const std::string& line, int index) {
  std::istringstream in(line);
  std::string word;
  for (int i = 0; i <= index; ++i) in >> word;
  return word;
}
// A plan line without its trial index (the first column).
std::string WithoutIndex(const std::string& line) {
  const size_t start = line.find_first_not_of(' ');
  return line.substr(line.find(' ', start));
}

std::map<std::string, std::string> WorldFiles(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    files[e.path().filename().string()] = avs::testing::ReadFile(e.path().string());
  }
  return files;
}

TEST(BenchMainTest, Help) {
  const Result r = Bench({"--help"});
  EXPECT_EQ(r.code, 0);
  for (const char* flag : {"--preset", "--methods", "--worlds", "--targets", "--starts", "--placements", "--map-modes",
                           "--jobs", "--time-limit-s", "--json", "--plots", "--generated", "--generated-seed",
                           "--generated-rooms", "--generated-layouts", "--generated-closed-doors", "generalisation"}) {
    EXPECT_THAT(r.out, HasSubstr(flag));
  }
}

TEST(BenchMainTest, PresetPlans) {
  const Result quick = Bench({"--preset", "quick", "--dry-run"});
  EXPECT_EQ(quick.code, 0) << quick.err;
  EXPECT_EQ(Lines(quick.out), 4);  // one episode, four methods
  EXPECT_THAT(quick.out, HasSubstr("oracle"));
  EXPECT_THAT(quick.out, HasSubstr("three_rooms"));
  const Result paper = Bench({"--preset", "paper", "--dry-run"});
  EXPECT_EQ(paper.code, 0) << paper.err;
  EXPECT_EQ(Lines(paper.out), 288);  // 3 targets x 12 placements x 4 methods x 2 map modes
  EXPECT_THAT(paper.out, HasSubstr("cas_floor"));
  EXPECT_THAT(paper.out, HasSubstr(" known "));
  EXPECT_THAT(paper.out, HasSubstr(" unknown "));
  // Flags override the preset.
  const Result custom = Bench({"--preset", "paper", "--methods", "informed", "--targets", "mug", "--starts", "2",
                               "--placements", "3", "--dry-run"});
  EXPECT_EQ(custom.code, 0) << custom.err;
  EXPECT_EQ(Lines(custom.out), 12);  // 2 starts x 3 placements x 2 map modes
  const Result known = Bench({"--preset", "quick", "--map-modes", "known", "--dry-run"});
  EXPECT_EQ(known.code, 0) << known.err;
  EXPECT_EQ(Lines(known.out), 4);
  EXPECT_THAT(known.out, Not(HasSubstr("unknown")));
}

TEST(BenchMainTest, BadFlagsNameTheFlagAndExit2) {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--preset", "huge"}, "--preset: unknown preset 'huge'"},
      {{"--methods", "informed,greedy"}, "--methods: unknown method 'greedy' (informed, uninformed, frontier, oracle)"},
      {{"--targets", "monitor"}, "--targets: 'monitor' is not a search target"},
      {{"--map-modes", "foggy"}, "--map-modes: unknown map mode 'foggy' (unknown, known)"},
      {{"--map-modes", "known,known"}, "--map-modes: 'known' is given twice"},
      {{"--mapping-time-limit-s", "0"}, "--mapping-time-limit-s: must be > 0"},
      {{"--jobs", "0"}, "--jobs"},
      {{"--starts", "0"}, "--starts"},
      {{"--time-limit-s", "-5"}, "--time-limit-s"},
      {{"--jobs", "two"}, "--jobs"},
      {{"--no-such-flag"}, "no-such-flag"},
      {{"--worlds", "tools/sim/worlds/atlantis.yaml"}, "atlantis.yaml"},
      {{"--worlds", "atlantis"}, "tools/sim/worlds/atlantis.yaml"},
      {{"--generated", "1001"}, "--generated: must be in [0, 1000], got 1001"},
      {{"--generated", "-1"}, "--generated: must be in [0, 1000], got -1"},
      {{"--generated", "many"}, "--generated"},
      {{"--generated", "2", "--generated-rooms", "1..5"}, "--generated-rooms: need 2 <= MIN <= MAX <= 200"},
      {{"--generated", "2", "--generated-rooms", "16..8"}, "--generated-rooms: need 2 <= MIN <= MAX <= 200"},
      {{"--generated", "2", "--generated-rooms", "8..201"}, "--generated-rooms: need 2 <= MIN <= MAX <= 200"},
      {{"--generated", "2", "--generated-rooms", "eight"}, "--generated-rooms: expected MIN..MAX (e.g. 8..16) or K"},
      {{"--generated", "2", "--generated-rooms", "8..16..20"}, "--generated-rooms: expected MIN..MAX"},
      {{"--generated", "2", "--generated-layouts", "l_shaped,spiral"}, "--generated-layouts: unknown layout 'spiral'"},
      {{"--generated", "2", "--generated-layouts", ","}, "--generated-layouts: needs at least one layout"},
      {{"--generated", "2", "--generated-closed-doors", "1.5"}, "--generated-closed-doors: must be a fraction"},
      {{"--generated", "2", "--generated-seed", "-3"}, "--generated-seed: must be >= 0"},
      {{"--generated-rooms", "8..12"}, "--generated-rooms: only with generated worlds"},
      {{"--preset", "generalisation", "--generated", "0"}, "need at least one entry each"},
      {{"--max-view-rounds", "0"}, "--max-view-rounds: must be in 1..10"},
      {{"--unknown-mass-fraction", "1"}, "--unknown-mass-fraction: must be in [0, 1)"},
      {{"--unknown-mass-fraction", "-0.1"}, "--unknown-mass-fraction: must be in [0, 1)"},
      {{"--target-recall", "stapler"}, "--target-recall: 'stapler' is not LABEL=RECALL"},
      {{"--target-recall", "stapler=half"}, "--target-recall: 'stapler=half' is not LABEL=RECALL"},
      {{"--target-recall", "monitor=0.5"}, "--target-recall: 'monitor' is not a target label"},
      {{"--target-recall", "mug=0.7,stapler=0"}, "--target-recall: stapler's recall must be in (0, 1]"},
      {{"--target-recall", "mug=1.2"}, "--target-recall: mug's recall must be in (0, 1]"},
      {{"--costmap-keep-clear-m", "-0.5"}, "--costmap-keep-clear-m: must be in [0, 2]"},
      {{"--costmap-keep-clear-m", "0.9"}, "--costmap-keep-clear-m: costmap options: keep_clear_m"},
      {{"--costmap-radius-m", "0.8"}, "--costmap-radius-m, --costmap-keep-clear-m: costmap options: inflation_radius_m"},
      {{"--costmap-radius-m", "0.3", "--costmap-keep-clear-m", "0.28"}, "costmap options: keep_clear_m"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    args.push_back("--dry-run");
    const Result r = Bench(args);
    EXPECT_EQ(r.code, 2) << c.args[0] << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args[0];
  }
}

// The generalisation preset: 20 distinct generated worlds x 3 targets x 1
// placement x 4 methods, unknown map, 4800 s; every world's file written and
// none skipped.
TEST(BenchMainTest, GeneralisationPresetPlansTwentyWorlds) {
  const std::string dir = avs::testing::MakeTempDir();
  const Result r = Bench({"--preset", "generalisation", "--dry-run", "--out", dir});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> lines = PlanLines(r.out);
  ASSERT_EQ(lines.size(), 240u);  // 20 worlds x 3 targets x 4 methods
  std::map<std::string, int> per_world, per_target, per_method;
  for (const std::string& line : lines) {
    ++per_method[Column(line, 1)];
    EXPECT_EQ(Column(line, 2), "unknown");
    ++per_world[Column(line, 3)];
    ++per_target[Column(line, 4)];
    EXPECT_THAT(line, HasSubstr("placement 0"));
  }
  ASSERT_EQ(per_world.size(), 20u);
  std::set<std::string> layouts;
  const std::regex name(R"(gen_(double_loaded|l_shaped|two_corridors_lobby)_k(\d+)_s(\d+))");
  std::set<int> seeds;
  for (const auto& [world, n] : per_world) {
    EXPECT_EQ(n, 12) << world;  // 3 targets x 4 methods
    std::smatch m;
    ASSERT_TRUE(std::regex_match(world, m, name)) << world;
    layouts.insert(m[1]);
    EXPECT_GE(std::stoi(m[2]), 8);
    EXPECT_LE(std::stoi(m[2]), 16);
    seeds.insert(std::stoi(m[3]));
    EXPECT_TRUE(std::filesystem::exists(dir + "/worlds/" + world + ".yaml")) << world;
  }
  EXPECT_EQ(layouts.size(), 3u);
  EXPECT_EQ(*seeds.begin(), 1);
  EXPECT_EQ(*seeds.rbegin(), 20);
  for (const char* t : {"cereal_box", "stapler", "mug"}) EXPECT_EQ(per_target[t], 80) << t;
  for (const char* m : {"informed", "uninformed", "frontier", "oracle"}) EXPECT_EQ(per_method[m], 60) << m;
  EXPECT_EQ(WorldFiles(dir + "/worlds").size(), 20u);
  EXPECT_THAT(r.err, HasSubstr("240 trials (4 methods x 60 episodes x 1 map modes) on 20 worlds, time limit 4800 s"));
  EXPECT_THAT(r.err, Not(HasSubstr("skipped")));
  std::filesystem::remove_all(dir);
}

// The same flags give the same worlds, byte for byte; each file's header command
// regenerates it with avs-worldgen; and --worlds FILE replays the world's episodes.
TEST(BenchMainTest, GeneratedWorldsAreReproducible) {
  const std::string dir = avs::testing::MakeTempDir();
  const std::vector<std::string> flags = {"--generated", "6", "--generated-seed", "40", "--generated-rooms", "5..14",
                                          "--generated-closed-doors", "0.2", "--methods", "informed,oracle",
                                          "--targets", "cereal_box,stapler,mug", "--dry-run"};
  std::vector<std::string> a = flags, b = flags;
  a.insert(a.end(), {"--out", dir + "/a"});
  b.insert(b.end(), {"--out", dir + "/b"});
  const Result ra = Bench(a), rb = Bench(b);
  ASSERT_EQ(ra.code, 0) << ra.err;
  ASSERT_EQ(rb.code, 0) << rb.err;
  EXPECT_EQ(ra.out, rb.out);
  const std::map<std::string, std::string> files = WorldFiles(dir + "/a/worlds");
  ASSERT_EQ(files.size(), 6u);
  EXPECT_EQ(files, WorldFiles(dir + "/b/worlds"));
  for (const auto& [file, yaml] : files) {
    // "# Generated by ...\n#   avs-worldgen --seed ...": rerun it.
    const size_t at = yaml.find("avs-worldgen --seed");
    ASSERT_NE(at, std::string::npos) << file;
    std::vector<std::string> argv = {avs::testing::BinPath("avs-worldgen")};
    std::istringstream command(yaml.substr(at, yaml.find('\n', at) - at));
    std::string word;
    command >> word;  // avs-worldgen
    while (command >> word) argv.push_back(word);
    EXPECT_THAT(yaml, HasSubstr("--closed-doors 0.2"));
    argv.insert(argv.end(), {"--out", dir + "/regenerated.yaml"});
    std::string output;
    ASSERT_EQ(avs::testing::RunToExit(argv, &output), 0) << output;
    EXPECT_EQ(avs::testing::ReadFile(dir + "/regenerated.yaml"), yaml) << file;
  }
  // Replaying one world from its file plans exactly its episodes.
  const std::string world = files.begin()->first.substr(0, files.begin()->first.size() - 5);
  const Result replay =
      Bench({"--worlds", dir + "/a/worlds/" + world + ".yaml", "--methods", "informed,oracle", "--targets",
             "cereal_box,stapler,mug", "--dry-run", "--out", dir + "/c"});
  ASSERT_EQ(replay.code, 0) << replay.err;
  std::vector<std::string> expected, got;
  for (const std::string& line : PlanLines(ra.out)) {
    if (Column(line, 3) == world) expected.push_back(WithoutIndex(line));
  }
  for (const std::string& line : PlanLines(replay.out)) got.push_back(WithoutIndex(line));
  ASSERT_EQ(expected.size(), 6u);  // 3 targets x 2 methods
  // Column widths differ with the other worlds' names: compare words.
  ASSERT_EQ(got.size(), expected.size());
  for (size_t i = 0; i < got.size(); ++i) {
    std::istringstream ge(got[i]), ex(expected[i]);
    std::vector<std::string> gw{std::istream_iterator<std::string>(ge), {}};
    std::vector<std::string> ew{std::istream_iterator<std::string>(ex), {}};
    EXPECT_EQ(gw, ew);
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/c/worlds")) << "no generated worlds: no worlds folder";
  // The world twice (generated and from its file) is refused.
  const Result twice = Bench({"--generated", "6", "--generated-seed", "40", "--generated-rooms", "5..14",
                              "--generated-closed-doors", "0.2", "--worlds", dir + "/a/worlds/" + world + ".yaml",
                              "--dry-run", "--out", dir + "/d"});
  EXPECT_EQ(twice.code, 2);
  EXPECT_THAT(twice.err, HasSubstr("--worlds: world '" + world + "' is given twice"));
  std::filesystem::remove_all(dir);
}

// Generated worlds join --worlds' list, or replace the preset's worlds.
TEST(BenchMainTest, GeneratedWorldsJoinOrReplaceTheWorlds) {
  const std::string dir = avs::testing::MakeTempDir();
  const Result joined = Bench({"--worlds", "three_rooms", "--generated", "2", "--methods", "oracle", "--targets",
                               "mug", "--dry-run", "--out", dir});
  ASSERT_EQ(joined.code, 0) << joined.err;
  std::vector<std::string> worlds;
  for (const std::string& line : PlanLines(joined.out)) worlds.push_back(Column(line, 3));
  EXPECT_EQ(worlds, (std::vector<std::string>{"three_rooms", "gen_double_loaded_k8_s1", "gen_l_shaped_k13_s2"}));
  const Result replaced = Bench({"--preset", "quick", "--generated", "1", "--dry-run", "--out", dir});
  ASSERT_EQ(replaced.code, 0) << replaced.err;
  EXPECT_EQ(Lines(replaced.out), 4);  // the quick preset's one cereal-box episode, four methods
  EXPECT_THAT(replaced.out, Not(HasSubstr("three_rooms")));
  EXPECT_THAT(replaced.out, HasSubstr("gen_double_loaded_k8_s1"));
  std::filesystem::remove_all(dir);
}

// A real (short) run on a generated world: the oracle finds the cereal box in
// its kitchen, and the results name the world, whose file is next to them.
TEST(BenchMainTest, OracleRunOnAGeneratedWorld) {
  const std::string dir = avs::testing::MakeTempDir();
  const Result r = Bench({"--generated", "1", "--generated-rooms", "3", "--methods", "oracle", "--targets", "cereal_box",
                          "--time-limit-s", "300", "--jobs", "1", "--no-plots", "--out", dir});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string world = "gen_double_loaded_k3_s1";
  const std::string trials = avs::testing::ReadFile(dir + "/trials.jsonl");
  EXPECT_EQ(Lines(trials), 1);
  EXPECT_THAT(trials, HasSubstr("\"world\":\"" + world + "\""));
  EXPECT_THAT(trials, HasSubstr("\"outcome\":\"FOUND\""));
  EXPECT_THAT(r.out, HasSubstr("| oracle | unknown | 1 | 1/1"));
  EXPECT_THAT(r.out, HasSubstr("Worlds: 1 (0 named, 1 generated"));
  EXPECT_THAT(r.out, HasSubstr("| " + world + " | 3 |"));
  EXPECT_THAT(avs::testing::ReadFile(dir + "/summary.json"), HasSubstr("\"source\":\"avs-worldgen --seed 1 --rooms 3"));
  EXPECT_THAT(avs::testing::ReadFile(dir + "/worlds/" + world + ".yaml"), HasSubstr("name: " + world));
  std::filesystem::remove_all(dir);
}

// A real (short) run: the oracle on the quick preset's episode writes its JSON
// line, the summary and the figures.
TEST(BenchMainTest, OracleRunWritesResultsAndFigures) {
  const std::string dir = avs::testing::MakeTempDir();
  const Result r = Bench({"--preset", "quick", "--methods", "oracle", "--jobs", "1", "--out", dir});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string trials = avs::testing::ReadFile(dir + "/trials.jsonl");
  EXPECT_EQ(Lines(trials), 1);
  EXPECT_THAT(trials, HasSubstr("\"method\":\"oracle\""));
  EXPECT_THAT(trials, HasSubstr("\"outcome\":\"FOUND\""));
  EXPECT_THAT(trials, HasSubstr("\"trajectory\":[["));
  EXPECT_THAT(avs::testing::ReadFile(dir + "/summary.json"), HasSubstr("\"method\":\"oracle\""));
  EXPECT_THAT(r.out, HasSubstr("| oracle | unknown | 1 | 1/1"));
  for (const char* f : {"bars.svg", "bars.png", "trajectories.svg", "trajectories.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
    EXPECT_GT(std::filesystem::file_size(dir + "/" + f), 1000u) << f;
  }
  EXPECT_THAT(avs::testing::ReadFile(dir + "/trajectories.svg"), HasSubstr("class=\"path\""));
  const Result no_plots = Bench({"--preset", "quick", "--methods", "oracle", "--no-plots", "--out", dir + "/np"});
  ASSERT_EQ(no_plots.code, 0) << no_plots.err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/np/trials.jsonl"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/np/bars.svg"));
  std::filesystem::remove_all(dir);
}

// Known map mode with the oracle alone needs no mapping run (the oracle knows the world):
// the known series is in the summary and the known episode has its trajectory figure.
TEST(BenchMainTest, KnownMapModeRunsAndDrawsBothSeries) {
  const std::string dir = avs::testing::MakeTempDir();
  const Result r = Bench({"--preset", "quick", "--methods", "oracle", "--map-modes", "unknown,known", "--jobs", "1",
                          "--out", dir});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("| oracle | unknown | 1 | 1/1"));
  EXPECT_THAT(r.out, HasSubstr("| oracle | known | 1 | 1/1"));
  EXPECT_THAT(avs::testing::ReadFile(dir + "/trials.jsonl"), HasSubstr("\"map\":\"known\""));
  EXPECT_THAT(avs::testing::ReadFile(dir + "/bars.svg"), HasSubstr("known map"));
  for (const char* f : {"trajectories.svg", "trajectories_known.svg", "trajectories_known.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/maps")) << "no mapping run for the oracle";
  std::filesystem::remove_all(dir);
}

TEST(BenchMainTest, BadFilesNameTheFileAndExit2) {
  const std::string dir = avs::testing::MakeTempDir();
  const std::string bad_world = dir + "/bad.yaml";
  {
    std::ofstream f(bad_world);
    f << "name: bad\nrooms:\n  - {id: a, category: office, polygon: [[0,0],[1,0]]}\nrobot: {start: [0.5, 0.5, 0]}\n";
  }
  Result r = Bench({"--worlds", bad_world, "--dry-run"});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr(bad_world + ":"));
  r = Bench({"--robot-config", dir + "/missing.yaml", "--time-limit-s", "1", "--out", dir});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("missing.yaml"));
  r = Bench({"--json", dir + "/no/such/dir/trials.jsonl", "--time-limit-s", "1", "--out", dir});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--json: cannot write"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace avs::bench
