#include "tools/bench/search/figures.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace avs::bench {

plot::Color MethodColor(Method method) {
  switch (method) {
    case Method::kInformed:
      return {31, 119, 180, 1.0};  // blue
    case Method::kUninformed:
      return {255, 127, 14, 1.0};  // orange
    case Method::kFrontier:
      return {44, 160, 44, 1.0};  // green
    case Method::kOracle:
      return {148, 103, 189, 1.0};  // purple
  }
  return {0, 0, 0, 1.0};
}

absl::StatusOr<plot::BarChart> SummaryBarChart(const std::vector<GroupSummary>& groups, const std::string& title) {
  if (groups.empty()) return absl::InvalidArgumentError("the summary has no groups: there is nothing to plot");
  std::vector<Method> methods;
  std::vector<std::string> modes;
  for (size_t i = 0; i < groups.size(); ++i) {
    const std::optional<Method> m = ParseMethod(groups[i].method);
    if (!m) {
      return absl::InvalidArgumentError(absl::StrCat("summary group ", i, ": unknown method '", groups[i].method,
                                                     "' (", MethodNames(), ")"));
    }
    if (std::find(methods.begin(), methods.end(), *m) == methods.end()) methods.push_back(*m);
    if (std::find(modes.begin(), modes.end(), groups[i].map_mode) == modes.end()) modes.push_back(groups[i].map_mode);
  }
  plot::BarChart chart;
  chart.title = title;
  chart.subtitle = "means over the successful trials, error bars: 95 % t-intervals";
  for (Method m : methods) {
    chart.categories.push_back(MethodName(m));
    chart.category_colors.push_back(MethodColor(m));
  }
  for (const std::string& mode : modes) chart.series.push_back(mode + " map");
  plot::BarPanel length{"trajectory length (m)", {}, 1};
  plot::BarPanel time{"search time (min)", {}, 1};
  for (Method m : methods) {
    std::vector<plot::Estimate> l(modes.size()), t(modes.size());
    for (const GroupSummary& g : groups) {
      if (g.method != MethodName(m)) continue;
      const size_t k = static_cast<size_t>(std::find(modes.begin(), modes.end(), g.map_mode) - modes.begin());
      l[k] = {g.trajectory_m.n, g.trajectory_m.mean, g.trajectory_m.ci95_low, g.trajectory_m.ci95_high};
      t[k] = {g.time_s.n, g.time_s.mean / 60, g.time_s.ci95_low / 60, g.time_s.ci95_high / 60};
    }
    length.values.push_back(std::move(l));
    time.values.push_back(std::move(t));
  }
  chart.panels = {std::move(length), std::move(time)};
  return chart;
}

absl::StatusOr<plot::FloorPlanFigure> EpisodeTrajectoryFigure(const std::vector<TrialResult>& results, size_t first) {
  if (first >= results.size()) {
    return absl::InvalidArgumentError(absl::StrCat("trial ", first, " of ", results.size(), " does not exist"));
  }
  const TrialSpec& e = results[first].spec;
  if (e.base_world == nullptr) return absl::InvalidArgumentError(absl::StrCat("trial ", first, " has no world"));
  plot::FloorPlanFigure f;
  f.world = e.base_world.get();
  f.title = absl::StrFormat("%s: %s on %s, start %d, placement %d, %s map", e.world, e.target,
                            e.placement.on.value_or("the floor"), e.start_index, e.placement_index, MapModeName(e.map_mode));
  f.start = e.start;
  f.target = sim::Vec2{results[first].target_position[0], results[first].target_position[1]};
  for (const TrialResult& r : results) {
    const TrialSpec& s = r.spec;
    if (s.world != e.world || s.target != e.target || s.start_index != e.start_index ||
        s.placement_index != e.placement_index || s.map_mode != e.map_mode || s.seed != e.seed) {
      continue;
    }
    plot::PathLayer layer;
    layer.name = MethodName(s.method);
    layer.color = MethodColor(s.method);
    layer.path = r.trajectory;
    if (r.found_position) layer.found = sim::Vec2{(*r.found_position)[0], (*r.found_position)[1]};
    layer.note = absl::StrFormat("%s%s, %.1f m, %.1f min, %d views", r.outcome,
                                 r.found && !r.correct ? " (wrong place)" : "", r.trajectory_m, r.time_s / 60, r.views);
    f.layers.push_back(std::move(layer));
  }
  return f;
}

absl::Status WriteSummaryBars(const std::vector<GroupSummary>& groups, const std::string& title,
                              const std::string& stem) {
  absl::StatusOr<plot::BarChart> chart = SummaryBarChart(groups, title);
  if (!chart.ok()) return chart.status();
  absl::StatusOr<plot::BarChartDrawing> drawing = plot::DrawBarChart(*chart);
  if (!drawing.ok()) return drawing.status();
  return drawing->canvas.WriteSvgAndPng(stem);
}

absl::Status WriteEpisodeTrajectories(const std::vector<TrialResult>& results, size_t first, const std::string& stem) {
  absl::StatusOr<plot::FloorPlanFigure> figure = EpisodeTrajectoryFigure(results, first);
  if (!figure.ok()) return figure.status();
  absl::StatusOr<plot::FloorPlanDrawing> drawing = plot::DrawFloorPlan(*figure);
  if (!drawing.ok()) return drawing.status();
  return drawing->canvas.WriteSvgAndPng(stem);
}

}  // namespace avs::bench
