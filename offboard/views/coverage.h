// Coverage of candidate views (paper §VII-A, eq. 4: S(c_i, j) = 1 if cell c_i is covered by the
// j-th view): a cell of the target distribution is covered by a view when its aim point
// (target_distribution.h) lies inside the view's frustum and detection range (CameraModel) and
// the straight line from the camera to it crosses no occupied cell of the room's OcTree before
// reaching it. Unknown cells do not occlude (they are what the robot has not seen; a view that
// looks through them is how it finds out). A camera inside an occupied cell sees nothing but that
// cell.
//
// Two implementations that give the same answer:
//   kNaiveCastRay  one octomap::OcTree::castRay per (view, target in the frustum) pair — the
//                  reference, and the cost the fast one is measured against;
//   kDenseGrid     the room's occupancy copied once into a dense voxel array spanning the targets
//                  and the cameras, walked with castRay's voxel traversal (Amanatides-Woo, same
//                  direction vector, same tie-breaking) as array lookups instead of tree descents;
//                  per camera position (the sampler gives each position several pans and tilts):
//                  the targets within detection range are found once and binned by direction, so
//                  a view tests only the bins its frustum can reach; each target's visibility is
//                  ray-cast once and shared by all views from that position; and every ray starts
//                  where it leaves the cube of free cells around the camera.
// Both find the first occupied voxel a ray enters before its aim point; they can differ only
// where a ray grazes a voxel edge within rounding (the tests and the benchmark count differing
// (view, target) pairs; on the benchmark's 1000 views there are none).
//
// Pure and deterministic; not thread-safe across calls that share a stats object.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "octomap/OcTree.h"
#include "offboard/views/target_distribution.h"
#include "offboard/views/view_geometry.h"

namespace avs::offboard::views {

enum class CoverageMethod { kNaiveCastRay, kDenseGrid };
const char* CoverageMethodName(CoverageMethod method);

struct ViewCoverage {
  std::vector<uint32_t> targets;  // indices into distribution.cells(), ascending
  double weight = 0.0;            // sum of their weights: eq. (4)'s sum over p(c_i) S(c_i, j), / p(O)
};

struct CoverageStats {
  int64_t frustum_targets = 0;  // (view, target) pairs inside a frustum and range
  int64_t rays_cast = 0;        // visibility tests actually computed
  int64_t grid_cells = 0;       // kDenseGrid: cells of the dense occupancy array
  int64_t cells_visited = 0;    // kDenseGrid: voxels the rays stepped through
};

// Coverage of every view, in the order given. Targets of zero weight are never covered.
// InvalidArgument: no views, a non-finite view or one outside the octree's range (naming its
// index), a bad camera model, an empty tree, or a tree whose resolution differs from the
// distribution's; ResourceExhausted if the views and targets span more than 2^28 cells
// (kDenseGrid). The distribution must have been spread over this tree.
absl::StatusOr<std::vector<ViewCoverage>> ScoreViews(const octomap::OcTree& tree,
                                                     const TargetDistribution& distribution,
                                                     std::span<const View> views, const CameraModel& camera,
                                                     CoverageMethod method = CoverageMethod::kDenseGrid,
                                                     CoverageStats* stats = nullptr);

}  // namespace avs::offboard::views
