// The summary's statistics and grouping, and that its JSON and the per-trial
// JSON lines are valid JSON with the fields DESIGN.md §7 names.
#include "tools/bench/search/summary.h"

#include <cmath>

#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "tools/bench/search/json.h"

namespace avs::bench {
namespace {

using ::testing::HasSubstr;

google::protobuf::Struct ParseJson(const std::string& json) {
  google::protobuf::Struct s;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &s);
  EXPECT_TRUE(status.ok()) << status << "\n" << json;
  return s;
}

TrialResult Trial(Method method, const std::string& outcome, bool correct, double trajectory_m, double time_s) {
  TrialResult r;
  r.spec.method = method;
  r.spec.world = "w";
  r.spec.target = "mug";
  r.outcome = outcome;
  r.found = outcome == "FOUND";
  r.correct = r.found && correct;
  if (r.found) {
    r.found_position = std::array<double, 3>{1, 2, 0.8};
    r.found_error_m = correct ? 0.1 : 3.0;
  }
  r.trajectory_m = trajectory_m;
  r.time_s = time_s;
  r.views = 4;
  r.collisions = 1;
  r.planner_cpu_s = 0.5;
  r.profile.total_s = 10;
  return r;
}

TEST(BenchSummaryTest, DescribeOddAndEvenCounts) {
  const Stats odd = Describe({5, 1, 3});
  EXPECT_EQ(odd.n, 3);
  EXPECT_DOUBLE_EQ(odd.mean, 3.0);
  EXPECT_DOUBLE_EQ(odd.median, 3.0);
  EXPECT_DOUBLE_EQ(odd.stddev, 2.0);
  // t(0.975, 2) = 4.3027: 3 ± 4.3027 · 2 / √3.
  EXPECT_NEAR(odd.ci95_low, 3 - 4.3027 * 2 / std::sqrt(3.0), 1e-4);
  EXPECT_NEAR(odd.ci95_high, 3 + 4.3027 * 2 / std::sqrt(3.0), 1e-4);
  const Stats even = Describe({10, 1, 2, 4});
  EXPECT_DOUBLE_EQ(even.median, 3.0);
  EXPECT_DOUBLE_EQ(even.mean, 4.25);
}

TEST(BenchSummaryTest, DescribeDegenerateCases) {
  EXPECT_EQ(Describe({}).n, 0);
  const Stats one = Describe({7});
  EXPECT_DOUBLE_EQ(one.mean, 7);
  EXPECT_DOUBLE_EQ(one.ci95_low, 7);
  EXPECT_DOUBLE_EQ(one.ci95_high, 7);
  const Stats same = Describe({2, 2, 2, 2});
  EXPECT_DOUBLE_EQ(same.ci95_low, 2);
  EXPECT_DOUBLE_EQ(same.ci95_high, 2);
}

TEST(BenchSummaryTest, StudentQuantileTableAndAsymptote) {
  EXPECT_NEAR(StudentT975(1), 12.7062, 1e-4);
  EXPECT_NEAR(StudentT975(10), 2.2281, 1e-4);
  EXPECT_NEAR(StudentT975(30), 2.0423, 1e-4);
  EXPECT_NEAR(StudentT975(40), 2.0211, 2e-4);   // tables: 2.0211
  EXPECT_NEAR(StudentT975(120), 1.9799, 2e-4);  // 1.9799
  EXPECT_NEAR(StudentT975(100000), 1.96, 1e-3);
  // Monotone decreasing towards z.
  for (int dof = 1; dof < 200; ++dof) EXPECT_GT(StudentT975(dof), StudentT975(dof + 1)) << dof;
}

TEST(BenchSummaryTest, GroupsByMethodAndCountsOnlyCorrectFindsAsSuccesses) {
  std::vector<TrialResult> results = {
      Trial(Method::kInformed, "FOUND", true, 10, 100),  Trial(Method::kUninformed, "FOUND", true, 50, 900),
      Trial(Method::kInformed, "FOUND", true, 20, 300),  Trial(Method::kInformed, "FOUND", false, 99, 999),
      Trial(Method::kInformed, "TIMED_OUT", false, 80, 1800), Trial(Method::kInformed, "ERROR", false, 0, 0),
  };
  const std::vector<GroupSummary> groups = Summarize(results);
  ASSERT_EQ(groups.size(), 2u);
  const GroupSummary& informed = groups[0];
  EXPECT_EQ(informed.method, "informed");
  EXPECT_EQ(informed.map_mode, "unknown");
  EXPECT_EQ(informed.trials, 5);
  EXPECT_EQ(informed.successes, 2);
  EXPECT_EQ(informed.false_positives, 1);
  EXPECT_EQ(informed.errors, 1);
  EXPECT_DOUBLE_EQ(informed.success_rate, 0.4);
  // Trajectory and time over the two correct finds only.
  EXPECT_EQ(informed.trajectory_m.n, 2);
  EXPECT_DOUBLE_EQ(informed.trajectory_m.mean, 15);
  EXPECT_DOUBLE_EQ(informed.time_s.median, 200);
  // Views etc. over every trial that ran (not the ERROR).
  EXPECT_EQ(informed.views.n, 4);
  EXPECT_DOUBLE_EQ(informed.profile.total_s, 50);
  EXPECT_EQ(groups[1].method, "uninformed");
  EXPECT_EQ(groups[1].successes, 1);
}

TEST(BenchSummaryTest, JsonAndMarkdown) {
  const std::vector<GroupSummary> groups = Summarize(
      {Trial(Method::kInformed, "FOUND", true, 10, 120), Trial(Method::kFrontier, "EXHAUSTED", false, 30, 600)});
  const google::protobuf::Struct s = ParseJson(SummaryJson(groups, "\"wall_s\":12.5"));
  EXPECT_DOUBLE_EQ(s.fields().at("wall_s").number_value(), 12.5);
  const auto& list = s.fields().at("groups").list_value();
  ASSERT_EQ(list.values_size(), 2);
  const auto& g = list.values(0).struct_value().fields();
  EXPECT_EQ(g.at("method").string_value(), "informed");
  EXPECT_DOUBLE_EQ(g.at("success_rate").number_value(), 1.0);
  EXPECT_DOUBLE_EQ(g.at("trajectory_m").struct_value().fields().at("mean").number_value(), 10);
  EXPECT_DOUBLE_EQ(g.at("time_s").struct_value().fields().at("median").number_value(), 120);
  for (const char* key : {"views", "collisions", "planner_cpu_s", "wall_s"}) EXPECT_TRUE(g.contains(key)) << key;

  const std::string md = SummaryMarkdown(groups);
  EXPECT_THAT(md, HasSubstr("| informed | unknown | 1 | 1/1 (100%) | 10.0 (10.0) [10.0, 10.0] | 2.0 (2.0)"));
  EXPECT_THAT(md, HasSubstr("| frontier | unknown | 1 | 0/1 (0%) | – | – |"));
}

// An episode's trial: world, placement index, method, outcome, trajectory and time.
TrialResult EpisodeTrial(const std::string& world, int placement, Method method, bool found, double trajectory_m,
                         double time_s) {
  TrialResult r = Trial(method, found ? "FOUND" : "TIMED_OUT", found, trajectory_m, time_s);
  r.spec.world = world;
  r.spec.placement_index = placement;
  return r;
}

TEST(BenchSummaryTest, PairedRatiosComparePerEpisode) {
  // Two worlds of very different sizes: per episode, informed takes half the
  // uninformed's time in both, though the pooled means are dominated by the big one.
  const std::vector<TrialResult> results = {
      EpisodeTrial("small", 0, Method::kInformed, true, 10, 100),
      EpisodeTrial("small", 0, Method::kUninformed, true, 20, 200),
      EpisodeTrial("small", 0, Method::kOracle, true, 5, 50),
      EpisodeTrial("big", 0, Method::kInformed, true, 100, 1000),
      EpisodeTrial("big", 0, Method::kUninformed, true, 200, 2000),
      EpisodeTrial("big", 0, Method::kOracle, true, 0, 40),  // at its view from the start
      // Not both found: counted as an episode, not in the ratios.
      EpisodeTrial("big", 1, Method::kInformed, true, 50, 500),
      EpisodeTrial("big", 1, Method::kUninformed, false, 300, 4800),
      EpisodeTrial("big", 1, Method::kOracle, true, 10, 80),
  };
  const std::vector<PairedRatio> pairs = PairedRatios(results);
  // informed ÷ uninformed, then informed ÷ oracle and uninformed ÷ oracle.
  ASSERT_EQ(pairs.size(), 3u);
  const PairedRatio& iu = pairs[0];
  EXPECT_EQ(iu.method, "informed");
  EXPECT_EQ(iu.baseline, "uninformed");
  EXPECT_EQ(iu.map_mode, "unknown");
  EXPECT_EQ(iu.episodes, 3);
  EXPECT_EQ(iu.both_succeeded, 2);
  EXPECT_EQ(iu.method_faster, 2);
  EXPECT_EQ(iu.time.n, 2);
  EXPECT_DOUBLE_EQ(iu.time.mean, 0.5);
  EXPECT_DOUBLE_EQ(iu.time.ci95_low, 0.5);
  EXPECT_DOUBLE_EQ(iu.trajectory.median, 0.5);
  EXPECT_EQ(pairs[1].method, "informed");
  EXPECT_EQ(pairs[1].baseline, "oracle");
  EXPECT_EQ(pairs[1].both_succeeded, 3);
  // The oracle drove 0 m on one episode: no trajectory ratio there, a time ratio.
  EXPECT_EQ(pairs[1].trajectory.n, 2);
  EXPECT_EQ(pairs[1].time.n, 3);
  EXPECT_DOUBLE_EQ(pairs[1].time.median, 25.0 / 4.0);  // 2, 6.25, 25
  EXPECT_EQ(pairs[2].method, "uninformed");
  EXPECT_EQ(pairs[2].both_succeeded, 2);
  EXPECT_EQ(pairs[2].method_faster, 0);
  // A method alone has no pairs; errors do not pair.
  EXPECT_TRUE(PairedRatios({EpisodeTrial("w", 0, Method::kInformed, true, 1, 1)}).empty());
  TrialResult error = EpisodeTrial("w", 0, Method::kUninformed, false, 0, 0);
  error.outcome = "ERROR";
  EXPECT_TRUE(PairedRatios({EpisodeTrial("w", 0, Method::kInformed, true, 1, 1), error}).empty());

  const std::string md = PairedRatiosMarkdown(pairs);
  EXPECT_THAT(md, HasSubstr("| informed ÷ uninformed | unknown | 2/3 | 0.50 (0.50) [0.50, 0.50] | 0.50 (0.50)"));
  EXPECT_THAT(md, HasSubstr("| 2/2 |"));
  const google::protobuf::Struct json = ParseJson("{\"paired\":" + PairedRatiosJson(pairs) + "}");
  const auto& first = json.fields().at("paired").list_value().values(0).struct_value().fields();
  EXPECT_EQ(first.at("baseline").string_value(), "uninformed");
  EXPECT_DOUBLE_EQ(first.at("time_ratio").struct_value().fields().at("mean").number_value(), 0.5);
  EXPECT_DOUBLE_EQ(first.at("both_succeeded").number_value(), 2);
}

TEST(BenchSummaryTest, PerWorldBreakdown) {
  const std::vector<TrialResult> results = {
      EpisodeTrial("a", 0, Method::kInformed, true, 10, 120),  EpisodeTrial("a", 0, Method::kOracle, true, 5, 60),
      EpisodeTrial("b", 0, Method::kInformed, false, 80, 900), EpisodeTrial("b", 0, Method::kOracle, true, 7, 90),
      EpisodeTrial("a", 1, Method::kInformed, true, 30, 240),
  };
  const std::vector<WorldSummary> worlds = SummarizePerWorld(results);
  ASSERT_EQ(worlds.size(), 2u);
  EXPECT_EQ(worlds[0].world, "a");
  ASSERT_EQ(worlds[0].groups.size(), 2u);
  EXPECT_EQ(worlds[0].groups[0].trials, 2);
  EXPECT_DOUBLE_EQ(worlds[0].groups[0].trajectory_m.mean, 20);
  EXPECT_EQ(worlds[1].groups[0].successes, 0);
  const std::string md = PerWorldMarkdown(worlds);
  EXPECT_THAT(md, HasSubstr("Per world (2 worlds)"));
  EXPECT_THAT(md, HasSubstr("| world | informed, unknown | oracle, unknown |"));
  EXPECT_THAT(md, HasSubstr("| a | 2/2, 20.0 m, 3.0 min | 1/1, 5.0 m, 1.0 min |"));
  EXPECT_THAT(md, HasSubstr("| b | 0/1 | 1/1, 7.0 m, 1.5 min |"));
  EXPECT_EQ(PerWorldMarkdown({worlds[0]}), "");  // one world: the main table says it all
  const google::protobuf::Struct json = ParseJson("{\"per_world\":" + PerWorldJson(worlds) + "}");
  EXPECT_EQ(json.fields().at("per_world").list_value().values(1).struct_value().fields().at("world").string_value(),
            "b");
}

TEST(BenchSummaryTest, TrialJsonLineHasTheDesignFields) {
  TrialResult r = Trial(Method::kUninformed, "FOUND", true, 42.5, 600);
  r.spec.seed = 123;
  r.decisions = 17;
  r.reason = "the \"target\" was\ndetected";
  const std::string line = TrialJsonLine(r);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  const google::protobuf::Struct s = ParseJson(line);
  const auto& f = s.fields();
  EXPECT_EQ(f.at("method").string_value(), "uninformed");
  EXPECT_EQ(f.at("world").string_value(), "w");
  EXPECT_EQ(f.at("target").string_value(), "mug");
  EXPECT_EQ(f.at("map").string_value(), "unknown");
  EXPECT_DOUBLE_EQ(f.at("seed").number_value(), 123);
  r.spec.seed = ~uint64_t{0};  // episode seeds use all 64 bits: never written negative
  EXPECT_THAT(TrialJsonLine(r), HasSubstr("\"seed\":18446744073709551615,"));
  EXPECT_TRUE(f.at("found").bool_value());
  EXPECT_DOUBLE_EQ(f.at("trajectory_m").number_value(), 42.5);
  EXPECT_DOUBLE_EQ(f.at("time_s").number_value(), 600);
  EXPECT_DOUBLE_EQ(f.at("views").number_value(), 4);
  EXPECT_DOUBLE_EQ(f.at("collisions").number_value(), 1);
  EXPECT_DOUBLE_EQ(f.at("decisions").number_value(), 17);
  EXPECT_DOUBLE_EQ(f.at("planner_cpu_s").number_value(), 0.5);
  EXPECT_EQ(f.at("reason").string_value(), "the \"target\" was\ndetected");
  EXPECT_EQ(f.at("found_position").list_value().values_size(), 3);
  EXPECT_TRUE(f.at("start").struct_value().fields().contains("yaw"));
  EXPECT_TRUE(f.at("profile").struct_value().fields().contains("world_model_s"));
}

TEST(BenchJsonTest, EscapesAndNonFiniteNumbers) {
  EXPECT_EQ(JsonString("a\"b\\c\n\t\x01"), "\"a\\\"b\\\\c\\n\\t\\u0001\"");
  EXPECT_EQ(JsonNumber(std::nan("")), "null");
  EXPECT_EQ(JsonNumber(INFINITY), "null");
  EXPECT_EQ(JsonNumber(0.25), "0.25");
  const std::string o = JsonObject().Num("x", NAN).Int("n", -3).Bool("b", false).Null("z").Str("s", "é").str();
  EXPECT_EQ(o, "{\"x\":null,\"n\":-3,\"b\":false,\"z\":null,\"s\":\"é\"}");
  ParseJson(o);
}

}  // namespace
}  // namespace avs::bench
