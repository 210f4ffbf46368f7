# View planning (paper §VI-D, §VII-A CALCULATEVIEWS; DESIGN.md §3 step 5): the room's object
# probability over its OctoMap cells, candidate views, coverage by ray casting with occlusion
# (naive castRay and a fast dense-grid walk), greedy selection (eq. 4) and the update after a
# view without a detection (β). Pure C++: no gRPC, no threads, no clock.
avs_cc_library(NAME views
  SRCS view_geometry.cc room_octree.cc target_distribution.cc coverage.cc candidates.cc greedy_selection.cc
       sensor_update.cc view_planner.cc synthetic_room.cc
  HDRS view_geometry.h room_octree.h target_distribution.h coverage.h candidates.h greedy_selection.h
       sensor_update.h view_planner.h synthetic_room.h octree_util.h
  DEPS avs::status absl::status absl::statusor absl::strings absl::flat_hash_map absl::flat_hash_set
       octomap octomath)

avs_cc_test(NAME views_view_geometry_test SRCS view_geometry_test.cc DEPS avs::views)
avs_cc_test(NAME views_room_octree_test SRCS room_octree_test.cc DEPS avs::views)
avs_cc_test(NAME views_target_distribution_test SRCS target_distribution_test.cc DEPS avs::views)
avs_cc_test(NAME views_coverage_test SRCS coverage_test.cc DEPS avs::views)
avs_cc_test(NAME views_candidates_test SRCS candidates_test.cc DEPS avs::views)
avs_cc_test(NAME views_greedy_selection_test SRCS greedy_selection_test.cc DEPS avs::views)
avs_cc_test(NAME views_sensor_update_test SRCS sensor_update_test.cc DEPS avs::views)
avs_cc_test(NAME views_view_planner_test SRCS view_planner_test.cc DEPS avs::views)

avs_cc_benchmark(NAME views_benchmark SRCS views_benchmark.cc DEPS avs::views)
