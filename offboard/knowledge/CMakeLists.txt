# Default knowledge for the semantic model (paper §VI-B): loader and validation, the
# property annotation rules and the counting that learned.yaml is generated with, and the
# avs-learn-knowledge tool. Data: commonsense.yaml, learned.yaml, training_floors/ (README.md).
avs_cc_library(NAME knowledge
  SRCS knowledge.cc annotate.cc learn.cc
  HDRS knowledge.h annotate.h learn.h
  DEPS avs::config avs::status absl::status absl::statusor absl::strings absl::str_format)

avs_cc_binary(NAME avs-learn-knowledge
  SRCS learn_knowledge_main.cc
  DEPS avs::knowledge avs::sim_world avs::flags_parser)

avs_cc_test(NAME knowledge_test SRCS knowledge_test.cc DEPS avs::knowledge avs::sim_world)
avs_cc_test(NAME knowledge_learn_test SRCS learn_test.cc DEPS avs::knowledge)
# Runs avs-learn-knowledge (AVS_BIN_DIR) on the shipped floor plans.
avs_cc_test(NAME avs_learn_knowledge_test SRCS learn_knowledge_main_test.cc DEPS absl::strings)
if(TARGET avs_learn_knowledge_test)
  add_dependencies(avs_learn_knowledge_test avs-learn-knowledge)
endif()
