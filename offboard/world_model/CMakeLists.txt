avs_cc_library(NAME world_model
  SRCS world_model.cc depth_map.cc place_evidence.cc room_regions.cc known_map.cc
  HDRS world_model.h depth_map.h place_evidence.h room_regions.h known_map.h
  DEPS avs::place_properties avs::mapping avs::place_map avs::semantics avs::knowledge avs::protos avs::proto_checks avs::status
       avs::views avs::map_export avs::config absl::strings absl::str_format octomap octomath)

# Map exports in standard formats (map_server PGM + YAML, OctoMap .bt); avsctl links it too.
avs_cc_library(NAME map_export
  SRCS map_export.cc octree_io.cc
  HDRS map_export.h octree_io.h
  DEPS avs::mapping avs::protos avs::status absl::strings absl::str_format octomap octomath)

avs_cc_library(NAME place_map_svg
  SRCS place_map_svg.cc
  HDRS place_map_svg.h
  DEPS avs::protos absl::strings absl::str_format)

# Tests and benchmarks only: the simulated robot's telemetry as avs-onboard sends it.
avs_cc_library(NAME world_model_sim_telemetry
  SRCS sim_telemetry.cc
  HDRS sim_telemetry.h
  DEPS avs::protos avs::sim_engine avs::sim_world avs::robot_config avs::sim_hardware avs::camera_rig)

avs_cc_test(NAME world_model_test SRCS world_model_test.cc
  DEPS avs::world_model avs::map_export avs::world_model_sim_telemetry avs::views TIMEOUT 300)
avs_cc_test(NAME world_model_room_regions_test SRCS room_regions_test.cc
  DEPS avs::world_model avs::views avs::sim_world)
avs_cc_test(NAME world_model_depth_map_test SRCS depth_map_test.cc DEPS avs::world_model)
avs_cc_test(NAME world_model_map_export_test SRCS map_export_test.cc DEPS avs::map_export avs::mapping)
avs_cc_test(NAME world_model_known_map_test SRCS known_map_test.cc
  DEPS avs::world_model avs::map_export avs::world_model_sim_telemetry avs::semantics TIMEOUT 600)
avs_cc_test(NAME world_model_octree_io_test SRCS octree_io_test.cc DEPS avs::map_export)
avs_cc_test(NAME place_map_svg_test SRCS place_map_svg_test.cc DEPS avs::place_map_svg)

avs_cc_benchmark(NAME world_model_benchmark SRCS world_model_benchmark.cc
  DEPS avs::world_model avs::map_export avs::world_model_sim_telemetry)

# libFuzzer target for the known-map archive's decoders (DESIGN.md §10): manifest and
# places YAML, grid.logodds, .bt/.ot; needs clang. Seed corpus: a saved archive's files.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(known_map_fuzz known_map_fuzz.cc)
  target_compile_options(known_map_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(known_map_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(known_map_fuzz PRIVATE avs::flags avs::world_model)
endif()
