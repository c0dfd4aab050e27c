cmake_minimum_required(VERSION 3.25)
project(g0lab VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(G0LAB_NATIVE "Optimise for the build machine's CPU" ON)
option(G0LAB_WERROR "Treat warnings in g0lab's own code as errors (CI)" OFF)
option(G0LAB_TESTS "Build the tests" ON)
option(G0LAB_BENCHMARKS "Build the Google Benchmark kernels" ON)
# AddressSanitizer and UndefinedBehaviorSanitizer on everything (scripts/sanitize.sh): -O1 keeps
# the tests' preparations affordable, and any report stops the process with an error.
option(G0LAB_SANITIZE "Build with ASan and UBSan" OFF)
if(G0LAB_SANITIZE)
  add_compile_options(-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(ZLIB REQUIRED) # CRC-32 of the specimen files
# SuiteSparse (Debian libsuitesparse-dev) for the linear-response solve, through Eigen: CHOLMOD
# for the symmetric part, UMFPACK for the non-symmetric tangent of many sliding contacts.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)

file(GLOB_RECURSE G0LAB_SOURCES CONFIGURE_DEPENDS src/g0lab/*.cpp)
add_library(g0lab_core STATIC ${G0LAB_SOURCES})
target_include_directories(g0lab_core PUBLIC src)
# Third-party headers are system headers: their warnings are not ours to fix.
target_include_directories(g0lab_core SYSTEM PUBLIC ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(g0lab_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus
                                        nlohmann_json::nlohmann_json fmt::fmt ZLIB::ZLIB
                                        ${CHOLMOD_LIBRARY} ${UMFPACK_LIBRARY})
# No errno from sqrt and friends (nothing reads it): a square root is then one instruction, and
# loops over contacts can run it in SIMD lanes.
target_compile_options(g0lab_core PUBLIC -Wall -Wextra -fno-math-errno)
# No floating-point traps in the pair kernel (nothing enables them): without masked arithmetic
# (AVX2) the compiler turns the branches of the batched pair law into selects only if it may
# compute both sides, and otherwise left that loop scalar on every AVX2 build (57 % of a
# pour-spheres step). Only this file: elsewhere the option moves result bits.
# The pair kernel's own flag, and no precompiled header: the header's inline functions (std::sqrt)
# keep the flags they were compiled with, and with trapping math the batched law's loop is not
# vectorized with AVX2 (GCC 12: "control flow in loop"; pour-spheres 37 % slower).
set_source_files_properties(src/g0lab/contact/contact_forces.cpp PROPERTIES COMPILE_OPTIONS
                            -fno-trapping-math SKIP_PRECOMPILE_HEADERS ON)
if(G0LAB_WERROR)
  # GCC 12 reports -Wmaybe-uninitialized inside its own AVX-512 intrinsics (the `__Y = __Y` of
  # _mm512_undefined_pd) wherever Eigen's AVX-512 kernels inline them, so on an AVX-512 build
  # machine that warning stays a warning.
  target_compile_options(g0lab_core PUBLIC -Werror -Wno-error=maybe-uninitialized)
endif()
if(G0LAB_NATIVE)
  target_compile_options(g0lab_core PUBLIC -march=native)
endif()
# Scalar code for fixed-size 3-vectors: Eigen's mixed packet+scalar Vector3d code stalls store
# forwarding in the contact kernel (measured ~12 % slower there).
target_compile_definitions(g0lab_core PUBLIC G0LAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             EIGEN_UNALIGNED_VECTORIZE=0)
# The headers that nearly every file includes, parsed once per target rather than once per file
# (most of a file's compile time was parsing them).
set(G0LAB_COMMON_HEADERS <Eigen/Dense> <Eigen/Geometry> <fmt/format.h> <nlohmann/json.hpp>
                         <algorithm> <cmath> <filesystem> <fstream> <optional> <string> <vector>)
target_precompile_headers(g0lab_core PRIVATE ${G0LAB_COMMON_HEADERS})

file(GLOB G0LAB_APP_SOURCES CONFIGURE_DEPENDS apps/*.cpp)
add_executable(g0lab ${G0LAB_APP_SOURCES})
target_link_libraries(g0lab PRIVATE g0lab_core CLI11::CLI11)

if(G0LAB_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB_RECURSE G0LAB_TEST_SOURCES CONFIGURE_DEPENDS tests/*.cpp)
  add_executable(g0lab_tests ${G0LAB_TEST_SOURCES})
  target_link_libraries(g0lab_tests PRIVATE g0lab_core GTest::gtest_main)
  # The kill-and-resume test runs the real command line.
  target_compile_definitions(g0lab_tests PRIVATE G0LAB_BINARY="$<TARGET_FILE:g0lab>")
  target_precompile_headers(g0lab_tests PRIVATE ${G0LAB_COMMON_HEADERS} <gtest/gtest.h>)
  add_dependencies(g0lab_tests g0lab)
  include(GoogleTest)
  gtest_discover_tests(g0lab_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2")
  # `g0lab submit` against a real one-node Slurm that the test starts (root, slurm-wlm, munge).
  add_test(NAME slurm_cluster COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/cluster/test_slurm.py
                                      $<TARGET_FILE:g0lab>)
  set_tests_properties(slurm_cluster PROPERTIES TIMEOUT 900)
endif()

if(G0LAB_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(g0lab_kernels bench/kernels.cpp)
  target_link_libraries(g0lab_kernels PRIVATE g0lab_core benchmark::benchmark)
endif()
