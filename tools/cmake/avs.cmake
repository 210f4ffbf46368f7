# Build helpers shared by every folder: one library per folder with an avs::<name>
# alias (Abseil's absl_cc_library), compiler flags on one INTERFACE target, tests
# registered with CTest, protobuf/gRPC code generation, and the layering rule of
# DESIGN.md §2 (onboard never links offboard) enforced at configure time.

find_program(AVS_CCACHE ccache)
if(AVS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${AVS_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${AVS_CCACHE})
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
include(GoogleTest)

add_library(avs_flags INTERFACE)
add_library(avs::flags ALIAS avs_flags)
target_compile_features(avs_flags INTERFACE cxx_std_20)
target_compile_options(avs_flags INTERFACE
  -Wall -Wextra -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual -Wimplicit-fallthrough
  # GCC 12 reports false -Wrestrict/-Wstringop-overflow in libstdc++ string code at -O3 (GCC PR 105329).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict -Wno-stringop-overflow>
  $<$<BOOL:${AVS_WERROR}>:-Werror>)
target_include_directories(avs_flags INTERFACE ${PROJECT_SOURCE_DIR})

# Records which top-level part (onboard, offboard, tools, tests, protos) owns a target.
function(_avs_register TARGET)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  string(REGEX REPLACE "/.*" "" part "${rel}")
  set_property(TARGET ${TARGET} PROPERTY AVS_PART "${part}")
  set_property(GLOBAL APPEND PROPERTY AVS_TARGETS ${TARGET})
endfunction()

# avs_cc_library(NAME name SRCS a.cc HDRS a.h DEPS avs::x ...)
# Creates avs_<name> with alias avs::<name>; header-only when SRCS is empty.
function(avs_cc_library)
  cmake_parse_arguments(A "" "NAME" "SRCS;HDRS;DEPS;PRIVATE_DEPS" ${ARGN})
  set(target avs_${A_NAME})
  if(A_SRCS)
    add_library(${target} STATIC ${A_SRCS} ${A_HDRS})
    target_link_libraries(${target} PUBLIC avs::flags ${A_DEPS} PRIVATE ${A_PRIVATE_DEPS})
  else()
    add_library(${target} INTERFACE ${A_HDRS})
    target_link_libraries(${target} INTERFACE avs::flags ${A_DEPS})
  endif()
  add_library(avs::${A_NAME} ALIAS ${target})
  _avs_register(${target})
endfunction()

# avs_cc_binary(NAME avs-server SRCS main.cc DEPS ...): a program in build/bin.
function(avs_cc_binary)
  cmake_parse_arguments(A "" "NAME" "SRCS;DEPS" ${ARGN})
  add_executable(${A_NAME} ${A_SRCS})
  target_link_libraries(${A_NAME} PRIVATE avs::flags ${A_DEPS})
  _avs_register(${A_NAME})
endfunction()

# avs_cc_test(NAME foo_test SRCS foo_test.cc DEPS ... [LABELS ...] [TIMEOUT s])
# A GoogleTest program whose cases CTest discovers when the tests run.
function(avs_cc_test)
  if(NOT AVS_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(A "" "NAME;TIMEOUT" "SRCS;DEPS;LABELS" ${ARGN})
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 120)
  endif()
  add_executable(${A_NAME} ${A_SRCS})
  target_link_libraries(${A_NAME} PRIVATE avs::flags ${A_DEPS} GTest::gmock GTest::gtest_main)
  _avs_register(${A_NAME})
  # One ENVIRONMENT entry only: a ';' here would split the PROPERTIES list.
  # Tests run from the repo root, so they find sources relative to it.
  set(props TIMEOUT ${A_TIMEOUT} ENVIRONMENT "AVS_BIN_DIR=${PROJECT_BINARY_DIR}/bin")
  if(A_LABELS)
    list(APPEND props LABELS "${A_LABELS}")
  endif()
  gtest_discover_tests(${A_NAME}
    DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES ${props})
endfunction()

# avs_cc_benchmark(NAME foo_benchmark SRCS ... DEPS ...): a Google Benchmark program.
function(avs_cc_benchmark)
  if(NOT AVS_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(A "" "NAME" "SRCS;DEPS" ${ARGN})
  add_executable(${A_NAME} ${A_SRCS})
  target_link_libraries(${A_NAME} PRIVATE avs::flags ${A_DEPS} benchmark::benchmark)
  _avs_register(${A_NAME})
  set_property(GLOBAL APPEND PROPERTY AVS_BENCHMARKS ${A_NAME})
endfunction()

# avs_proto_library(NAME name ROOT dir PROTOS a.proto ... [GRPC] [DEPS ...])
# Generates C++ (and with GRPC, service stubs) into the build tree; include as
# "<path under ROOT without .proto>.pb.h".
function(avs_proto_library)
  cmake_parse_arguments(A "GRPC" "NAME;ROOT" "PROTOS;DEPS" ${ARGN})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/gen_${A_NAME})
  file(MAKE_DIRECTORY ${out})
  set(srcs)
  set(abs_protos)
  foreach(proto ${A_PROTOS})
    string(REGEX REPLACE "\\.proto$" "" stem ${proto})
    list(APPEND srcs ${out}/${stem}.pb.cc ${out}/${stem}.pb.h)
    if(A_GRPC)
      list(APPEND srcs ${out}/${stem}.grpc.pb.cc ${out}/${stem}.grpc.pb.h)
    endif()
    list(APPEND abs_protos ${A_ROOT}/${proto})
  endforeach()
  set(plugin_args)
  if(A_GRPC)
    set(plugin_args --grpc_out=${out} --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>)
  endif()
  add_custom_command(
    OUTPUT ${srcs}
    COMMAND protobuf::protoc -I ${A_ROOT} -I ${Protobuf_INCLUDE_DIR} --cpp_out=${out} ${plugin_args} ${A_PROTOS}
    DEPENDS ${abs_protos} protobuf::protoc
    WORKING_DIRECTORY ${A_ROOT}
    COMMENT "protoc ${A_NAME}"
    VERBATIM)
  set(target avs_${A_NAME})
  add_library(${target} STATIC ${srcs})
  target_include_directories(${target} SYSTEM PUBLIC ${out})
  target_link_libraries(${target} PUBLIC protobuf::libprotobuf ${A_DEPS})
  if(A_GRPC)
    target_link_libraries(${target} PUBLIC gRPC::grpc++)
  endif()
  add_library(avs::${A_NAME} ALIAS ${target})
  _avs_register(${target})
endfunction()

# DESIGN.md §2: the link graph is the architecture. No target under onboard/ may
# link, directly or transitively, a target under offboard/.
function(_avs_collect_deps TARGET OUT)
  set(seen ${${OUT}})
  foreach(prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(libs ${TARGET} ${prop})
    if(NOT libs)
      continue()
    endif()
    foreach(lib ${libs})
      if(NOT TARGET ${lib})
        continue()
      endif()
      get_target_property(aliased ${lib} ALIASED_TARGET)
      if(aliased)
        set(lib ${aliased})
      endif()
      if(NOT lib IN_LIST seen)
        list(APPEND seen ${lib})
        _avs_collect_deps(${lib} seen)
      endif()
    endforeach()
  endforeach()
  set(${OUT} ${seen} PARENT_SCOPE)
endfunction()

function(avs_check_layering)
  get_property(targets GLOBAL PROPERTY AVS_TARGETS)
  foreach(t ${targets})
    get_target_property(part ${t} AVS_PART)
    if(NOT part STREQUAL "onboard")
      continue()
    endif()
    set(deps)
    _avs_collect_deps(${t} deps)
    foreach(d ${deps})
      get_target_property(dpart ${d} AVS_PART)
      if(dpart STREQUAL "offboard")
        message(FATAL_ERROR "Layering violation (DESIGN.md §2): onboard target '${t}' links offboard target '${d}'.")
      endif()
    endforeach()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL avs_check_layering)

# The benchmark programs, one name per line, for `tools/avs bench`.
function(avs_write_benchmark_list)
  get_property(benchmarks GLOBAL PROPERTY AVS_BENCHMARKS)
  list(SORT benchmarks)
  list(JOIN benchmarks "\n" text)
  file(WRITE ${PROJECT_BINARY_DIR}/bench/benchmarks.txt "${text}\n")
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL avs_write_benchmark_list)
