# The world generator: varied office floors as world files (DESIGN.md §6).
avs_cc_library(NAME sim_worldgen
  SRCS random.cc world_yaml.cc floor_plan.cc furnishing.cc worldgen.cc
  HDRS random.h world_yaml.h floor_plan.h furnishing.h worldgen.h
  DEPS avs::sim_world avs::status absl::status absl::statusor absl::strings)

avs_cc_binary(NAME avs-worldgen SRCS worldgen_main.cc DEPS avs::sim_worldgen avs::flags_parser)

avs_cc_test(NAME sim_world_yaml_test SRCS world_yaml_test.cc DEPS avs::sim_worldgen)
avs_cc_test(NAME sim_furnishing_test SRCS furnishing_test.cc DEPS avs::sim_worldgen)
avs_cc_test(NAME sim_worldgen_test SRCS worldgen_test.cc DEPS avs::sim_worldgen TIMEOUT 300)
avs_cc_test(NAME sim_worldgen_main_test SRCS worldgen_main_test.cc DEPS avs::sim_worldgen avs::test_process)
if(TARGET sim_worldgen_main_test)
  add_dependencies(sim_worldgen_main_test avs-worldgen)
endif()

avs_cc_benchmark(NAME sim_worldgen_benchmark SRCS worldgen_benchmark.cc DEPS avs::sim_worldgen)
