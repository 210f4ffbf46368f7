# Cross-module tests (DESIGN.md §2): real processes on loopback, the wire contract
# lint, and the layering rule.
avs_cc_library(NAME test_process SRCS support/process.cc HDRS support/process.h)
avs_cc_library(NAME hand_robot SRCS support/hand_robot.cc HDRS support/hand_robot.h DEPS avs::protos gRPC::grpc++)

avs_cc_test(NAME server_integration_test
  SRCS server_integration_test.cc
  DEPS avs::test_process avs::hand_robot avs::protos avs::grpc_client_protos gRPC::grpc++
  LABELS integration TIMEOUT 300)
add_dependencies(server_integration_test avs-server avsctl)

# buf lint (DEFAULT/STANDARD rules) on protos/, with the buf that tools/avs setup installs.
find_program(AVS_BUF buf HINTS ${PROJECT_SOURCE_DIR}/tools/node_modules/.bin NO_DEFAULT_PATH)
if(AVS_BUF)
  add_test(NAME buf_lint COMMAND ${AVS_BUF} lint WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/protos)
else()
  add_test(NAME buf_lint COMMAND ${CMAKE_COMMAND} -E echo "buf not installed: run tools/avs setup")
  set_tests_properties(buf_lint PROPERTIES WILL_FAIL TRUE)
endif()

# Configuring a project where an onboard target links an offboard one must fail.
add_test(NAME layering_check_rejects_onboard_linking_offboard
  COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/layering -B ${CMAKE_CURRENT_BINARY_DIR}/layering
          -DAVS_SOURCE_DIR=${PROJECT_SOURCE_DIR})
set_tests_properties(layering_check_rejects_onboard_linking_offboard PROPERTIES
  PASS_REGULAR_EXPRESSION "Layering violation")

avs_cc_test(NAME robot_link_integration_test
  SRCS robot_link_integration_test.cc
  DEPS avs::test_process avs::protos avs::mcap gRPC::grpc++
  LABELS integration TIMEOUT 300)
add_dependencies(robot_link_integration_test avs-server avs-onboard)

avs_cc_test(NAME process_view_integration_test
  SRCS process_view_integration_test.cc
  DEPS avs::test_process avs::protos avs::sim_world gRPC::grpc++
  LABELS integration TIMEOUT 300)
add_dependencies(process_view_integration_test avs-onboard)

avs_cc_test(NAME shipped_configs_test
  SRCS shipped_configs_test.cc
  DEPS avs::robot_config avs::server_config avs::sim_world avs::knowledge avs::place_properties)

avs_cc_test(NAME base_on_can_test
  SRCS base_on_can_test.cc
  DEPS avs::drive_base avs::robot_config avs::control avs::sim_drives avs::can avs::spsc_queue)

avs_cc_test(NAME rt_noalloc_test
  SRCS rt_noalloc_test.cc
  DEPS avs::allocation_counter avs::drive_base avs::robot_config avs::control avs::sim_drives avs::can avs::spsc_queue)

avs_cc_test(NAME replay_integration_test
  SRCS replay_integration_test.cc
  DEPS avs::test_process avs::replay_hardware avs::protos gRPC::grpc++
  LABELS integration TIMEOUT 300)
add_dependencies(replay_integration_test avs-server avs-onboard)

# Saved maps (SaveMap, ListMaps, known-map StartSearch) on the real server with a simulated
# robot: statuses of bad requests, corrupt archives, avsctl map save / search start --map.
avs_cc_test(NAME known_map_server_test
  SRCS known_map_server_test.cc
  DEPS avs::test_process avs::hand_robot avs::protos gRPC::grpc++
  LABELS integration TIMEOUT 300)
add_dependencies(known_map_server_test avs-server avs-onboard avsctl)

# Whole searches with the real server and robot processes (the paper's Fig. 11 runs).
avs_cc_test(NAME search_scenario_test
  SRCS search_scenario_test.cc
  DEPS avs::test_process avs::protos gRPC::grpc++
  LABELS scenario TIMEOUT 900)
add_dependencies(search_scenario_test avs-server avs-onboard)

# Tests with recorded streams (DESIGN.md §10): the committed avs-onboard recording
# tests/data/recordings/three_rooms.mcap (made by tools/record/record_three_rooms.sh)
# replayed into the server's world model, and mutated into malformed telemetry.
avs_cc_library(NAME telemetry_feed
  SRCS support/telemetry_feed.cc
  HDRS support/telemetry_feed.h
  DEPS avs::world_model avs::knowledge avs::place_properties avs::mcap avs::recorder avs::protos avs::status
       absl::strings absl::str_format)

avs_cc_test(NAME recorded_stream_test
  SRCS recorded_stream_test.cc
  DEPS avs::telemetry_feed avs::world_model avs::sim_world avs::robot_config TIMEOUT 300)

# Fuzz seeds cut from a recording, for telemetry_fuzz.
avs_cc_binary(NAME telemetry_fuzz_corpus SRCS telemetry_fuzz_corpus_main.cc DEPS avs::telemetry_feed absl::strings absl::str_format)

# libFuzzer target for the telemetry decode path (bytes -> avs.v1.Telemetry -> WorldModel::Add),
# built only where the compiler supports -fsanitize=fuzzer (clang).
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS -fsanitize=fuzzer)
set(CMAKE_REQUIRED_LINK_OPTIONS -fsanitize=fuzzer)
check_cxx_source_compiles(
  "#include <cstddef>\n#include <cstdint>\nextern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }"
  AVS_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
if(AVS_HAVE_LIBFUZZER)
  add_executable(telemetry_fuzz telemetry_fuzz.cc)
  target_compile_options(telemetry_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(telemetry_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(telemetry_fuzz PRIVATE avs::flags avs::telemetry_feed)
endif()
