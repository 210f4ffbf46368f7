cmake_minimum_required(VERSION 3.25)
project(avs VERSION 0.1.0 DESCRIPTION "Active visual object search" LANGUAGES C CXX)

option(AVS_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(AVS_BUILD_TESTS "Build unit and integration tests" ON)
option(AVS_BUILD_BENCHMARKS "Build Google Benchmark programs" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(yaml-cpp CONFIG REQUIRED)
find_package(GTest CONFIG REQUIRED)
find_package(benchmark CONFIG REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d flann ml)
find_package(octomap CONFIG REQUIRED)  # imported targets octomap, octomath

include(tools/cmake/avs.cmake)

enable_testing()
add_subdirectory(protos)
add_subdirectory(onboard)
add_subdirectory(offboard)
add_subdirectory(tools)
add_subdirectory(tests)
