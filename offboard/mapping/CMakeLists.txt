# Offboard 2-D mapping (DESIGN.md §3 step 2): occupancy grid, scan-to-map pose
# correction, inflated costmap and global paths, frontiers, map_server files.
avs_cc_library(NAME mapping
  SRCS geometry.cc occupancy_grid.cc laser_scan.cc distance_transform.cc scan_matcher.cc mapper.cc costmap.cc
       path_planner.cc frontiers.cc map_io.cc
  HDRS geometry.h cell_traversal.h occupancy_grid.h laser_scan.h distance_transform.h scan_matcher.h mapper.h
       costmap.h path_planner.h frontiers.h map_io.h
  DEPS avs::status avs::config absl::status absl::statusor absl::strings)

# Helpers for tests and the benchmark (the simulator's world, robot and laser).
set(MAPPING_TEST_SUPPORT mapping_test_support.cc mapping_test_support.h)

avs_cc_test(NAME mapping_mapper_sim_test SRCS mapper_sim_test.cc ${MAPPING_TEST_SUPPORT}
  DEPS avs::mapping avs::sim_world TIMEOUT 300)
avs_cc_test(NAME mapping_scan_matcher_test SRCS scan_matcher_test.cc ${MAPPING_TEST_SUPPORT}
  DEPS avs::mapping avs::sim_world)
avs_cc_test(NAME mapping_occupancy_grid_test SRCS occupancy_grid_test.cc DEPS avs::mapping)
avs_cc_test(NAME mapping_mapper_test SRCS mapper_test.cc ${MAPPING_TEST_SUPPORT} DEPS avs::mapping avs::sim_world)
avs_cc_test(NAME mapping_path_planner_test SRCS path_planner_test.cc ${MAPPING_TEST_SUPPORT} DEPS avs::mapping avs::sim_world)
avs_cc_test(NAME mapping_frontiers_test SRCS frontiers_test.cc ${MAPPING_TEST_SUPPORT} DEPS avs::mapping avs::sim_world)
avs_cc_test(NAME mapping_map_io_test SRCS map_io_test.cc ${MAPPING_TEST_SUPPORT} DEPS avs::mapping avs::sim_world)

avs_cc_benchmark(NAME mapping_benchmark SRCS mapping_benchmark.cc ${MAPPING_TEST_SUPPORT}
  DEPS avs::mapping avs::sim_world)
