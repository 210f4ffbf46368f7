# The switching planner (paper §VII-B; DESIGN.md §3 step 6): a generic planner over grounded
# tasks with assumptions (sequential session), the object-search domain grounded on it, the
# room-level view-ordering POMDP (contingent session) and the replanning API.
# Pure C++: no gRPC, no threads, no clock.
avs_cc_library(NAME planner
  SRCS task.cc task_planner.cc object_search_domain.cc view_search.cc switching_planner.cc
  HDRS task.h task_planner.h object_search_domain.h view_search.h switching_planner.h
  DEPS avs::status absl::status absl::statusor absl::strings absl::flat_hash_map absl::flat_hash_set)

avs_cc_test(NAME planner_task_planner_test SRCS task_planner_test.cc DEPS avs::planner)

# Hand-made and random worlds for the tests and the benchmark.
set(PLANNER_TEST_WORLDS planner_test_worlds.cc planner_test_worlds.h)
avs_cc_test(NAME planner_object_search_domain_test SRCS object_search_domain_test.cc ${PLANNER_TEST_WORLDS}
  DEPS avs::planner)
avs_cc_test(NAME planner_view_search_test SRCS view_search_test.cc ${PLANNER_TEST_WORLDS} DEPS avs::planner)
avs_cc_test(NAME planner_switching_planner_test SRCS switching_planner_test.cc ${PLANNER_TEST_WORLDS}
  DEPS avs::planner)

avs_cc_benchmark(NAME planner_benchmark SRCS planner_benchmark.cc ${PLANNER_TEST_WORLDS} DEPS avs::planner)
