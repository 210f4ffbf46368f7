# tools/bench/search: avs-bench — whole object searches in-process on simulated time
# (DESIGN.md §7, §8). The library runs one trial (bench robot + world model + executive,
# or the oracle on ground truth) and batches of them; the binary plans and runs
# experiments and writes JSON lines, a summary and figures (SVG and PNG).
avs_cc_library(NAME bench_search
  SRCS bench_robot.cc sim_environment.cc oracle.cc trial.cc experiment.cc summary.cc json.cc figures.cc known_maps.cc
  HDRS bench_robot.h sim_environment.h oracle.h trial.h experiment.h summary.h json.h profile.h figures.h known_maps.h
  DEPS avs::bench_plot avs::executive avs::place_properties avs::world_model avs::world_model_sim_telemetry avs::sim_hardware avs::camera_rig avs::perception_pipeline
       avs::robot_config avs::control avs::link avs::perception avs::spsc_queue avs::sim_world avs::sim_worldgen avs::sim_render
       avs::sim_engine avs::knowledge avs::mapping avs::views avs::config avs::proto_checks avs::status avs::protos
       absl::strings absl::str_format absl::status absl::statusor octomap octomath Threads::Threads ${OpenCV_LIBS})

avs_cc_binary(NAME avs-bench SRCS bench_main.cc DEPS avs::bench_search avs::flags_parser avs::sim_world avs::sim_worldgen
  absl::strings)

avs_cc_test(NAME bench_search_figures_test SRCS figures_test.cc DEPS avs::bench_search avs::sim_world avs::test_process)
# Ground truth, views and paths of the oracle, and one oracle search (seconds).
avs_cc_test(NAME bench_search_oracle_test SRCS oracle_test.cc DEPS avs::bench_search avs::sim_world TIMEOUT 300)
avs_cc_test(NAME bench_search_summary_test SRCS summary_test.cc DEPS avs::bench_search protobuf::libprotobuf)
avs_cc_test(NAME bench_search_experiment_test SRCS experiment_test.cc DEPS avs::bench_search avs::sim_world)
avs_cc_test(NAME bench_search_robot_test SRCS bench_robot_test.cc DEPS avs::bench_search avs::sim_world TIMEOUT 300)
# The program: presets, flags, bad input; the generated worlds regenerate with avs-worldgen byte for byte.
avs_cc_test(NAME bench_search_main_test SRCS bench_main_test.cc DEPS avs::test_process TIMEOUT 300)
if(TARGET bench_search_main_test)
  add_dependencies(bench_search_main_test avs-bench avs-worldgen)
endif()
# A short informed search in three_rooms with the cereal box on the kitchen table:
# FOUND, within 0.5 m of where it is; the oracle on the same episode no longer.
avs_cc_test(NAME bench_search_trial_test SRCS trial_test.cc DEPS avs::bench_search
  LABELS integration TIMEOUT 300)
# Known maps: the mapping run of three_rooms (frontier exploration, ~40 s), reuse and
# refusal of its archive, and a known-map trial of the quick episode against the unknown one.
avs_cc_test(NAME bench_search_known_maps_test SRCS known_maps_test.cc DEPS avs::bench_search avs::sim_world
  LABELS integration TIMEOUT 600)
# The paper's qualitative runs (§VIII-C, Fig. 11 d, e, f), in-process on simulated time.
avs_cc_test(NAME bench_search_fig11_test SRCS fig11_test.cc DEPS avs::bench_search avs::sim_world absl::strings
  absl::str_format LABELS integration TIMEOUT 900)
