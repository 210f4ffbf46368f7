#include "tools/bench/search/summary.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>

#include "absl/strings/str_format.h"
#include "tools/bench/search/json.h"

namespace avs::bench {
namespace {

std::string StatsJson(const Stats& s) {
  return JsonObject()
      .Int("n", s.n)
      .Num("mean", s.mean)
      .Num("median", s.median)
      .Num("stddev", s.stddev)
      .Num("ci95_low", s.ci95_low)
      .Num("ci95_high", s.ci95_high)
      .str();
}

// "mean (median) [low, high]" with `decimals`, or "–" without values.
std::string Cell(const Stats& s, double scale, int decimals) {
  if (s.n == 0) return "–";
  return absl::StrFormat("%.*f (%.*f) [%.*f, %.*f]", decimals, s.mean * scale, decimals, s.median * scale, decimals,
                         s.ci95_low * scale, decimals, s.ci95_high * scale);
}

std::string GroupJson(const GroupSummary& g) {
  const TrialProfile& p = g.profile;
  return JsonObject()
      .Str("method", g.method)
      .Str("map", g.map_mode)
      .Int("trials", g.trials)
      .Int("successes", g.successes)
      .Int("false_positives", g.false_positives)
      .Int("errors", g.errors)
      .Num("success_rate", g.success_rate)
      .Raw("trajectory_m", StatsJson(g.trajectory_m))
      .Raw("time_s", StatsJson(g.time_s))
      .Raw("views", StatsJson(g.views))
      .Raw("collisions", StatsJson(g.collisions))
      .Raw("planner_cpu_s", StatsJson(g.planner_cpu_s))
      .Raw("wall_s", JsonObject()
                         .Num("total", p.total_s)
                         .Num("setup", p.setup_s)
                         .Num("sim", p.sim_s)
                         .Num("laser", p.laser_s)
                         .Num("render", p.render_s)
                         .Num("detector", p.detector_s)
                         .Num("world_model", p.world_model_s)
                         .Num("executive", p.executive_s)
                         .str())
      .str();
}

bool Succeeded(const TrialResult& r) { return r.outcome != "ERROR" && r.found && r.correct; }

// An episode within a map mode: world, target, start index, placement index, map mode.
using EpisodeKey = std::tuple<std::string, std::string, int, int, std::string>;
EpisodeKey KeyOf(const TrialResult& r) {
  return {r.spec.world, r.spec.target, r.spec.start_index, r.spec.placement_index, MapModeName(r.spec.map_mode)};
}

PairedRatio Pair(const std::vector<TrialResult>& results, Method method, Method baseline, const std::string& mode) {
  PairedRatio p;
  p.method = MethodName(method);
  p.baseline = MethodName(baseline);
  p.map_mode = mode;
  std::map<EpisodeKey, const TrialResult*> base;
  for (const TrialResult& r : results) {
    if (r.spec.method == baseline && MapModeName(r.spec.map_mode) == mode) base[KeyOf(r)] = &r;
  }
  std::vector<double> trajectory, time;
  for (const TrialResult& r : results) {
    if (r.spec.method != method || MapModeName(r.spec.map_mode) != mode) continue;
    const auto it = base.find(KeyOf(r));
    if (it == base.end() || r.outcome == "ERROR" || it->second->outcome == "ERROR") continue;
    ++p.episodes;
    const TrialResult& b = *it->second;
    if (!Succeeded(r) || !Succeeded(b)) continue;
    ++p.both_succeeded;
    p.method_faster += r.time_s < b.time_s;
    if (b.time_s > 0) time.push_back(r.time_s / b.time_s);
    if (b.trajectory_m >= kMinRatioBaselineM) trajectory.push_back(r.trajectory_m / b.trajectory_m);
  }
  p.trajectory = Describe(trajectory);
  p.time = Describe(time);
  return p;
}

std::string StatsOrDash(const Stats& s) { return Cell(s, 1.0, 2); }

}  // namespace

double StudentT975(int dof) {
  // Exact table to 30 degrees of freedom, then the Cornish–Fisher expansion
  // about z = 1.959964 (error < 1e-4 beyond 30).
  static constexpr double kTable[] = {12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060,
                                      2.2622,  2.2281, 2.2010, 2.1788, 2.1604, 2.1448, 2.1314, 2.1199,
                                      2.1098,  2.1009, 2.0930, 2.0860, 2.0796, 2.0739, 2.0687, 2.0639,
                                      2.0595,  2.0555, 2.0518, 2.0484, 2.0452, 2.0423};
  if (dof < 1) dof = 1;
  if (dof <= 30) return kTable[dof - 1];
  const double z = 1.959963985, n = dof;
  const double z3 = z * z * z, z5 = z3 * z * z;
  return z + (z3 + z) / (4 * n) + (5 * z5 + 16 * z3 + 3 * z) / (96 * n * n);
}

Stats Describe(std::vector<double> values) {
  Stats s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(n);
  s.median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  if (n < 2) {
    s.ci95_low = s.ci95_high = s.mean;
    return s;
  }
  double ss = 0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  s.stddev = std::sqrt(ss / static_cast<double>(n - 1));
  const double half = StudentT975(static_cast<int>(n) - 1) * s.stddev / std::sqrt(static_cast<double>(n));
  s.ci95_low = s.mean - half;
  s.ci95_high = s.mean + half;
  return s;
}

std::vector<GroupSummary> Summarize(const std::vector<TrialResult>& results) {
  struct Acc {
    GroupSummary g;
    std::vector<double> trajectory, time, views, collisions, cpu;
  };
  std::vector<Acc> groups;
  for (const TrialResult& r : results) {
    const std::string method = MethodName(r.spec.method), mode = MapModeName(r.spec.map_mode);
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const Acc& a) { return a.g.method == method && a.g.map_mode == mode; });
    if (it == groups.end()) {
      groups.push_back({});
      it = std::prev(groups.end());
      it->g.method = method;
      it->g.map_mode = mode;
    }
    Acc& a = *it;
    ++a.g.trials;
    a.g.profile += r.profile;
    if (r.outcome == "ERROR") {
      ++a.g.errors;
      continue;
    }
    if (r.found && r.correct) {
      ++a.g.successes;
      a.trajectory.push_back(r.trajectory_m);
      a.time.push_back(r.time_s);
    } else if (r.found) {
      ++a.g.false_positives;
    }
    a.views.push_back(r.views);
    a.collisions.push_back(static_cast<double>(r.collisions));
    a.cpu.push_back(r.planner_cpu_s);
  }
  std::vector<GroupSummary> out;
  for (Acc& a : groups) {
    a.g.success_rate = a.g.trials > 0 ? static_cast<double>(a.g.successes) / a.g.trials : 0.0;
    a.g.trajectory_m = Describe(a.trajectory);
    a.g.time_s = Describe(a.time);
    a.g.views = Describe(a.views);
    a.g.collisions = Describe(a.collisions);
    a.g.planner_cpu_s = Describe(a.cpu);
    out.push_back(a.g);
  }
  return out;
}

std::string SummaryJson(const std::vector<GroupSummary>& groups, const std::string& context_members) {
  std::vector<std::string> items;
  for (const GroupSummary& g : groups) items.push_back(GroupJson(g));
  std::string body = "\"groups\":" + JsonArray(items);
  if (!context_members.empty()) body += "," + context_members;
  return "{" + body + "}";
}

std::string SummaryMarkdown(const std::vector<GroupSummary>& groups) {
  std::string md =
      "| method | map | trials | success | trajectory m: mean (median) [95% CI] | time min: mean (median) [95% CI] "
      "| views | collisions | planner CPU s |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (const GroupSummary& g : groups) {
    md += absl::StrFormat("| %s | %s | %d | %d/%d (%.0f%%)%s | %s | %s | %.1f | %.2f | %.2f |\n", g.method,
                          g.map_mode, g.trials, g.successes, g.trials, 100 * g.success_rate,
                          g.false_positives > 0 ? absl::StrFormat(", %d false", g.false_positives) : "",
                          Cell(g.trajectory_m, 1.0, 1), Cell(g.time_s, 1.0 / 60.0, 1), g.views.mean,
                          g.collisions.mean, g.planner_cpu_s.mean);
  }
  md += "\nWall time (s, summed over trials):\n\n"
        "| method | map | total | setup | sim + drives + control | laser | render | detector | world model | "
        "planner + executive |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const GroupSummary& g : groups) {
    const TrialProfile& p = g.profile;
    md += absl::StrFormat("| %s | %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |\n", g.method,
                          g.map_mode, p.total_s, p.setup_s, p.sim_s, p.laser_s, p.render_s, p.detector_s,
                          p.world_model_s, p.executive_s);
  }
  return md;
}

std::vector<PairedRatio> PairedRatios(const std::vector<TrialResult>& results) {
  std::vector<std::string> modes;
  std::vector<Method> present;
  for (const TrialResult& r : results) {
    const std::string mode = MapModeName(r.spec.map_mode);
    if (std::find(modes.begin(), modes.end(), mode) == modes.end()) modes.push_back(mode);
    if (std::find(present.begin(), present.end(), r.spec.method) == present.end()) present.push_back(r.spec.method);
  }
  auto has = [&](Method m) { return std::find(present.begin(), present.end(), m) != present.end(); };
  std::vector<std::pair<Method, Method>> pairs;
  for (Method baseline : {Method::kUninformed, Method::kFrontier}) {
    if (has(Method::kInformed) && has(baseline)) pairs.emplace_back(Method::kInformed, baseline);
  }
  if (has(Method::kOracle)) {
    for (Method m : kAllMethods) {
      if (m != Method::kOracle && has(m)) pairs.emplace_back(m, Method::kOracle);
    }
  }
  std::vector<PairedRatio> out;
  for (const std::string& mode : modes) {
    for (const auto& [method, baseline] : pairs) {
      PairedRatio p = Pair(results, method, baseline, mode);
      if (p.episodes > 0) out.push_back(std::move(p));
    }
  }
  return out;
}

std::vector<WorldSummary> SummarizePerWorld(const std::vector<TrialResult>& results) {
  std::vector<std::string> worlds;
  for (const TrialResult& r : results) {
    if (std::find(worlds.begin(), worlds.end(), r.spec.world) == worlds.end()) worlds.push_back(r.spec.world);
  }
  std::vector<WorldSummary> out;
  for (const std::string& w : worlds) {
    std::vector<TrialResult> mine;
    for (const TrialResult& r : results) {
      if (r.spec.world == w) mine.push_back(r);
    }
    out.push_back({w, Summarize(mine)});
  }
  return out;
}

std::string PairedRatiosJson(const std::vector<PairedRatio>& pairs) {
  std::vector<std::string> items;
  for (const PairedRatio& p : pairs) {
    items.push_back(JsonObject()
                        .Str("method", p.method)
                        .Str("baseline", p.baseline)
                        .Str("map", p.map_mode)
                        .Int("episodes", p.episodes)
                        .Int("both_succeeded", p.both_succeeded)
                        .Int("method_faster", p.method_faster)
                        .Raw("trajectory_ratio", StatsJson(p.trajectory))
                        .Raw("time_ratio", StatsJson(p.time))
                        .str());
  }
  return JsonArray(items);
}

std::string PairedRatiosMarkdown(const std::vector<PairedRatio>& pairs) {
  if (pairs.empty()) return "";
  std::string md =
      "Per episode, method ÷ baseline over the episodes both found the target (each episode normalised by its own "
      "floor; trajectory where the baseline drove at least 0.1 m):\n\n"
      "| method ÷ baseline | map | both found / episodes | trajectory ratio: mean (median) [95% CI] "
      "| time ratio: mean (median) [95% CI] | method faster |\n|---|---|---|---|---|---|\n";
  for (const PairedRatio& p : pairs) {
    md += absl::StrFormat("| %s ÷ %s | %s | %d/%d | %s | %s | %d/%d |\n", p.method, p.baseline, p.map_mode,
                          p.both_succeeded, p.episodes, StatsOrDash(p.trajectory), StatsOrDash(p.time),
                          p.method_faster, p.both_succeeded);
  }
  return md;
}

std::string PerWorldJson(const std::vector<WorldSummary>& worlds) {
  std::vector<std::string> items;
  for (const WorldSummary& w : worlds) {
    std::vector<std::string> groups;
    for (const GroupSummary& g : w.groups) groups.push_back(GroupJson(g));
    items.push_back(JsonObject().Str("world", w.world).Raw("groups", JsonArray(groups)).str());
  }
  return JsonArray(items);
}

std::string PerWorldMarkdown(const std::vector<WorldSummary>& worlds) {
  if (worlds.size() < 2) return "";
  std::vector<std::pair<std::string, std::string>> columns;  // (method, map mode), in order of first appearance
  for (const WorldSummary& w : worlds) {
    for (const GroupSummary& g : w.groups) {
      const std::pair<std::string, std::string> c{g.method, g.map_mode};
      if (std::find(columns.begin(), columns.end(), c) == columns.end()) columns.push_back(c);
    }
  }
  std::string md = absl::StrFormat(
      "Per world (%d worlds): found/trials, and the successes' mean trajectory (m) and time (min):\n\n| world |",
      static_cast<int>(worlds.size()));
  for (const auto& [method, mode] : columns) md += absl::StrFormat(" %s, %s |", method, mode);
  md += "\n|---|";
  for (size_t i = 0; i < columns.size(); ++i) md += "---|";
  md += "\n";
  for (const WorldSummary& w : worlds) {
    md += "| " + w.world + " |";
    for (const auto& [method, mode] : columns) {
      const auto g = std::find_if(w.groups.begin(), w.groups.end(), [&](const GroupSummary& x) {
        return x.method == method && x.map_mode == mode;
      });
      if (g == w.groups.end()) {
        md += " |";
      } else if (g->successes == 0) {
        md += absl::StrFormat(" %d/%d |", g->successes, g->trials);
      } else {
        md += absl::StrFormat(" %d/%d, %.1f m, %.1f min |", g->successes, g->trials, g->trajectory_m.mean,
                              g->time_s.mean / 60);
      }
    }
    md += "\n";
  }
  return md;
}

}  // namespace avs::bench
