# The simulator's world model: world files, validation, geometry, laser, robot motion.
avs_cc_library(NAME sim_world
  SRCS geometry2d.cc vocabulary.cc obstacle_map.cc world.cc world_file.cc laser.cc diff_drive.cc
  HDRS geometry2d.h vocabulary.h obstacle_map.h world.h world_file.h laser.h diff_drive.h
  DEPS avs::config avs::status absl::status absl::statusor absl::strings)

avs_cc_test(NAME sim_geometry2d_test SRCS geometry2d_test.cc DEPS avs::sim_world)
avs_cc_test(NAME sim_obstacle_map_test SRCS obstacle_map_test.cc DEPS avs::sim_world)
avs_cc_test(NAME sim_world_test SRCS world_test.cc DEPS avs::sim_world)
avs_cc_test(NAME sim_world_file_test SRCS world_file_test.cc DEPS avs::sim_world)
avs_cc_test(NAME sim_laser_test SRCS laser_test.cc DEPS avs::sim_world)
avs_cc_test(NAME sim_diff_drive_test SRCS diff_drive_test.cc DEPS avs::sim_world)
avs_cc_test(NAME sim_shipped_worlds_test SRCS shipped_worlds_test.cc DEPS avs::sim_world)

avs_cc_benchmark(NAME sim_world_benchmark SRCS world_benchmark.cc DEPS avs::sim_world)

# libFuzzer target for world files (DESIGN.md §10); needs clang.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(world_file_fuzz world_file_fuzz.cc)
  target_compile_options(world_file_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(world_file_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(world_file_fuzz PRIVATE avs::flags avs::sim_world)
endif()
