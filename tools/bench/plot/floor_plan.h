// A world's floor plan with robot paths over it (the paper's Fig. 10: the
// trajectories of the methods in one environment), drawn on a Canvas
// (canvas.h), so one figure gives an SVG and a PNG.
//
// Drawn from the world (tools/sim/world): rooms filled by category and
// labelled with their ids, walls, doors (open: a dashed line across the
// opening; closed: the leaf), furniture footprints (oriented boxes) and the
// world's objects; then each path layer as a polyline in its colour with the
// position it reported the target at (a cross); the start (a circle with a
// heading tick) and the target (a star); a legend below the plan, one row per
// layer (its colour, name and note) and the markers.
//
// Frames: world (map) frame metres, x right and y up on the page, scaled
// uniformly to fit the width. Pure; thread-compatible.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "tools/bench/plot/canvas.h"
#include "tools/sim/world/world.h"

namespace avs::bench::plot {

struct PathLayer {
  std::string name;  // legend entry, e.g. the method
  std::string note;  // after the name, e.g. "FOUND, 12.3 m, 1.4 min"
  Color color;
  std::vector<sim::Vec2> path;     // world frame; may be empty (the legend says so)
  std::optional<sim::Vec2> found;  // where the target was reported, world frame
};

struct FloorPlanFigure {
  std::string title;
  const sim::World* world = nullptr;
  std::optional<sim::Pose2> start;
  std::optional<sim::Vec2> target;
  std::vector<PathLayer> layers;
};

struct FloorPlanDrawing {
  Canvas canvas;
  // Page position of a world point: x_px = origin_x + s·x, y_px = origin_y − s·y.
  double px_per_m = 1.0;
  double origin_x_px = 0.0, origin_y_px = 0.0;
  Point ToPixel(sim::Vec2 p) const { return {origin_x_px + px_per_m * p.x, origin_y_px - px_per_m * p.y}; }
};

inline constexpr int kMaxPathLayers = 32;

// InvalidArgument for: no world; a width outside [200, 8000] px; more than
// kMaxPathLayers layers; a layer without a name; a non-finite point in a
// path, the start, the target or a found position (naming the layer and the
// point's index).
absl::StatusOr<FloorPlanDrawing> DrawFloorPlan(const FloorPlanFigure& figure, int width_px = 1200);

}  // namespace avs::bench::plot
