# Place-property classifiers (paper §VI-B; DESIGN.md §3 step 3): scan-polygon and appearance
# features of a place, one-vs-rest SVMs (OpenCV ml) with Platt calibration per property, the
# committed model files in models/, and the tool that trains them on generated worlds
# (README.md). The library links no simulator; the training data generator (training_data.*)
# is compiled into the tool and the tests.
avs_cc_library(NAME place_properties
  SRCS scan_features.cc appearance_features.cc calibration.cc classifier.cc trainer.cc
  HDRS scan_features.h appearance_features.h calibration.h classifier.h trainer.h
  DEPS avs::mapping avs::knowledge avs::perception avs::config avs::protos avs::status absl::status
       absl::statusor absl::strings absl::str_format opencv_core opencv_ml)

set(PLACE_TRAINING_DATA training_data.cc training_data.h)
set(PLACE_TRAINING_DEPS avs::place_properties avs::sim_worldgen avs::sim_render avs::sim_world)

avs_cc_binary(NAME avs-train-place-classifiers
  SRCS train_place_classifiers_main.cc ${PLACE_TRAINING_DATA}
  DEPS ${PLACE_TRAINING_DEPS} avs::flags_parser)

avs_cc_test(NAME place_scan_features_test SRCS scan_features_test.cc DEPS avs::place_properties)
avs_cc_test(NAME place_calibration_test SRCS calibration_test.cc DEPS avs::place_properties)
avs_cc_test(NAME place_classifier_test SRCS classifier_test.cc DEPS avs::place_properties)
# The committed models on held-out generated worlds (renders images: a few seconds).
avs_cc_test(NAME place_committed_models_test SRCS committed_models_test.cc ${PLACE_TRAINING_DATA}
  DEPS ${PLACE_TRAINING_DEPS} TIMEOUT 300)
# The tool as a program: --help, bad usage and bad model directories exit 2, a small run.
avs_cc_test(NAME avs_train_place_classifiers_test SRCS train_place_classifiers_main_test.cc
  DEPS avs::place_properties avs::test_process TIMEOUT 600)
if(TARGET avs_train_place_classifiers_test)
  add_dependencies(avs_train_place_classifiers_test avs-train-place-classifiers)
endif()
