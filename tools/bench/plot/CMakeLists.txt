# tools/bench/plot: figures as SVG and PNG from one drawing API (DESIGN.md §7, §8;
# the paper's Fig. 9 bars and Fig. 10 trajectories) — a canvas of primitives
# written as SVG text and rasterised with OpenCV, grouped bar charts with
# confidence intervals, and a world's floor plan with robot paths.
avs_cc_library(NAME bench_plot
  SRCS canvas.cc charts.cc floor_plan.cc
  HDRS canvas.h charts.h floor_plan.h
  DEPS avs::sim_world absl::status absl::statusor absl::strings absl::str_format opencv_core opencv_imgproc
       opencv_imgcodecs)

set(BENCH_PLOT_TEST_SUPPORT plot_test_util.cc plot_test_util.h)
avs_cc_test(NAME bench_plot_canvas_test SRCS canvas_test.cc ${BENCH_PLOT_TEST_SUPPORT} DEPS avs::bench_plot avs::test_process)
avs_cc_test(NAME bench_plot_charts_test SRCS charts_test.cc ${BENCH_PLOT_TEST_SUPPORT} DEPS avs::bench_plot avs::test_process)
avs_cc_test(NAME bench_plot_floor_plan_test SRCS floor_plan_test.cc ${BENCH_PLOT_TEST_SUPPORT}
  DEPS avs::bench_plot avs::sim_world avs::test_process)
