# tools/bench: whole-system benchmarks (DESIGN.md §9) and `tools/avs bench` (report.py, figures.json).
avs_cc_benchmark(NAME link_benchmark SRCS link_benchmark.cc DEPS avs::service avs::protos avs::test_process gRPC::grpc++)
add_dependencies(link_benchmark avs-server avs-onboard)
add_subdirectory(plot)
add_subdirectory(search)
