# The simulator's cameras (DESIGN.md §6 "Sensors"): pinhole RGB camera on a
# pan-tilt unit, Kinect-like depth camera, a z-buffer renderer of worlds with
# room appearance and textured objects, and the detector's model images.
avs_cc_library(NAME sim_render
  SRCS camera.cc texture.cc label_texture.cc appearance.cc scene.cc renderer.cc rgb_camera.cc depth_camera.cc
       model_images.cc
  HDRS geometry3d.h camera.h texture.h label_texture.h appearance.h scene.h renderer.h rgb_camera.h depth_camera.h
       model_images.h
  DEPS avs::sim_world avs::status absl::status absl::statusor absl::strings opencv_core opencv_imgproc
       opencv_imgcodecs)

avs_cc_binary(NAME avs-modelgen SRCS modelgen_main.cc DEPS avs::sim_render avs::flags_parser)

avs_cc_test(NAME sim_render_camera_test SRCS camera_test.cc DEPS avs::sim_render)
avs_cc_test(NAME sim_render_texture_test SRCS texture_test.cc DEPS avs::sim_render opencv_features2d)
avs_cc_test(NAME sim_render_appearance_test SRCS appearance_test.cc DEPS avs::sim_render)
avs_cc_test(NAME sim_render_renderer_test SRCS renderer_test.cc
  DEPS avs::sim_render opencv_features2d opencv_calib3d)
avs_cc_test(NAME sim_render_depth_camera_test SRCS depth_camera_test.cc DEPS avs::sim_render)
avs_cc_test(NAME sim_render_model_images_test SRCS model_images_test.cc DEPS avs::sim_render yaml-cpp)

avs_cc_benchmark(NAME sim_render_benchmark SRCS render_benchmark.cc DEPS avs::sim_render)
