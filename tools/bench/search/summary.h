// The summary of an experiment (DESIGN.md §7, §8): per method and map mode,
// the success rate and — over the successful trials, as the paper reports
// them (§VIII-B: "we have only considered instances where the object is
// successfully found") — the mean, median and 95 % confidence interval of the
// trajectory length and the search time; views, collisions and planner CPU
// over all trials. A trial succeeds when the search reported the target FOUND
// at most the found tolerance from its true position; a FOUND elsewhere is a
// false positive.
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

// The summary as one JSON object: {"groups": [...], plus `context` (raw JSON
// members, e.g. the command and wall time, may be empty)}.
std::string SummaryJson(const std::vector<GroupSummary>& groups, const std::string& context_members);
// A markdown table (one row per group) and the wall-time breakdown.
std::string SummaryMarkdown(const std::vector<GroupSummary>& groups);

}  // namespace avs::bench
