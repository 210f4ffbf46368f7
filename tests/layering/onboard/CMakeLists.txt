avs_cc_library(NAME robot_core HDRS robot.h DEPS avs::planner_core)
