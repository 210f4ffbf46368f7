// The summary of an experiment (DESIGN.md §7, §8): per method and map mode,
// the success rate and — over the successful trials, as the paper reports
// them (§VIII-B: "we have only considered instances where the object is
// successfully found") — the mean, median and 95 % confidence interval of the
// trajectory length and the search time; views, collisions and planner CPU
// over all trials. A trial succeeds when the search reported the target FOUND
// at most the found tolerance from its true position; a FOUND elsewhere is a
// false positive.
//
// Across worlds (an experiment on many floors, e.g. avs-bench's generalisation
// preset): pooled means are dominated by the large floors, so the summary also
// pairs methods per episode (PairedRatios: each episode normalised by its own
// floor) and breaks the table down per world (SummarizePerWorld).
//
// The 95 % interval is Student's t interval for the mean, mean ± t(0.975, n−1)
// · s / √n (s the sample standard deviation); with fewer than two values it is
// the mean itself.
#pragma once

#include <string>
#include <vector>

#include "tools/bench/search/profile.h"
#include "tools/bench/search/trial.h"

namespace avs::bench {

struct Stats {
  int n = 0;
  double mean = 0, median = 0, stddev = 0;
  double ci95_low = 0, ci95_high = 0;
};

Stats Describe(std::vector<double> values);
// t(0.975, dof), the two-sided 95 % quantile of Student's t; dof >= 1.
double StudentT975(int dof);

struct GroupSummary {
  std::string method;
  std::string map_mode;
  int trials = 0;
  int successes = 0;
  int false_positives = 0;  // FOUND, but not where the target is
  int errors = 0;           // trials that could not run
  double success_rate = 0;
  Stats trajectory_m;  // successful trials
  Stats time_s;        // successful trials
  Stats views;         // all trials that ran
  Stats collisions;
  Stats planner_cpu_s;
  TrialProfile profile;  // summed over the group's trials
};

// Groups in order of first appearance (method, map mode).
std::vector<GroupSummary> Summarize(const std::vector<TrialResult>& results);

// Per episode, one method against a baseline (paper §VIII-B compares the
// informed search with the uninformed one; DESIGN.md §8 their search-time
// ratio): over the episodes (world, target, start, placement, map mode) where
// both succeeded, the ratio method ÷ baseline of the search time, and of the
// trajectory length where the baseline drove at least kMinRatioBaselineM (the
// oracle may start at its view).
inline constexpr double kMinRatioBaselineM = 0.1;
struct PairedRatio {
  std::string method, baseline, map_mode;
  int episodes = 0;        // episodes both ran (neither an ERROR)
  int both_succeeded = 0;  // of those, both found the target where it is
  int method_faster = 0;   // of those, the method's search time was shorter
  Stats trajectory;        // ratios
  Stats time;              // ratios
};
// The pairs present in `results`, per map mode (in order of first appearance):
// informed ÷ uninformed, informed ÷ frontier, then every other method ÷ oracle
// (how many times the lower bound).
std::vector<PairedRatio> PairedRatios(const std::vector<TrialResult>& results);

struct WorldSummary {
  std::string world;
  std::vector<GroupSummary> groups;  // Summarize of this world's trials
};
// Per world, in order of first appearance.
std::vector<WorldSummary> SummarizePerWorld(const std::vector<TrialResult>& results);

// The summary as one JSON object: {"groups": [...], plus `context` (raw JSON
// members, e.g. the command and wall time, may be empty)}.
std::string SummaryJson(const std::vector<GroupSummary>& groups, const std::string& context_members);
// A markdown table (one row per group) and the wall-time breakdown.
std::string SummaryMarkdown(const std::vector<GroupSummary>& groups);

// JSON arrays, e.g. as SummaryJson's context members, and markdown sections
// (empty for no pairs / fewer than two worlds).
std::string PairedRatiosJson(const std::vector<PairedRatio>& pairs);
std::string PairedRatiosMarkdown(const std::vector<PairedRatio>& pairs);
std::string PerWorldJson(const std::vector<WorldSummary>& worlds);
// One row per world, one column per method and map mode: successes/trials and
// the mean trajectory and time of the successes.
std::string PerWorldMarkdown(const std::vector<WorldSummary>& worlds);

}  // namespace avs::bench
