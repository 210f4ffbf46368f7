# Semantic inference (paper §VI-B, §VI-C; DESIGN.md §3 step 4): a discrete factor graph with
# loopy BP and exact variable elimination, and the chain-graph model built from the place map.
# Pure C++: no gRPC, no threads, no clock.
avs_cc_library(NAME semantics
  SRCS factor_graph.cc exact_inference.cc chain_graph_model.cc synthetic_floor.cc
  HDRS factor_graph.h exact_inference.h chain_graph_model.h place_map_description.h synthetic_floor.h
  DEPS avs::knowledge avs::status absl::status absl::statusor absl::strings absl::flat_hash_map absl::flat_hash_set)

avs_cc_test(NAME semantics_factor_graph_test SRCS factor_graph_test.cc DEPS avs::semantics)
avs_cc_test(NAME semantics_exact_inference_test SRCS exact_inference_test.cc DEPS avs::semantics)
avs_cc_test(NAME semantics_chain_graph_model_test SRCS chain_graph_model_test.cc DEPS avs::semantics avs::sim_world)

avs_cc_benchmark(NAME semantics_benchmark SRCS semantics_benchmark.cc DEPS avs::semantics)
