# Self-test of the layering rule (DESIGN.md §2): configuring this project must
# fail because an onboard target links an offboard one. Run by ctest.
cmake_minimum_required(VERSION 3.25)
project(avs_layering_selftest LANGUAGES CXX)
include(${AVS_SOURCE_DIR}/tools/cmake/avs.cmake)
add_subdirectory(offboard)
add_subdirectory(onboard)
