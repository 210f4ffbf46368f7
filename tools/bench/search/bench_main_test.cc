// avs-bench as a program: --help, the plan of the presets, and bad flags and
// inputs (a message naming the flag or file, exit code 2).
#include <filesystem>
#include <fstream>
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

TEST(BenchMainTest, Help) {
  const Result r = Bench({"--help"});
  EXPECT_EQ(r.code, 0);
  for (const char* flag : {"--preset", "--methods", "--worlds", "--targets", "--starts", "--placements", "--map-modes",
                           "--jobs", "--time-limit-s", "--json", "--plots"}) {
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
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    args.push_back("--dry-run");
    const Result r = Bench(args);
    EXPECT_EQ(r.code, 2) << c.args[0] << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args[0];
  }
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
