avs_cc_library(NAME planner_core HDRS planner.h)
