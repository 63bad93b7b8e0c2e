# Flight-pipeline system: predictor, safety monitor and route planner for a
# capsule recovery range (Zou et al. 2024).  See README.md and docs/.
cmake_minimum_required(VERSION 3.20)
project(flight_pipeline VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
set(SANITIZER "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
option(FP_FUZZ "Build the libFuzzer targets of tests/fuzz (CC=clang; tools/fuzz)" OFF)

# -O3 for optimised builds: the batched right-hand side and vector kernels
# vectorise (about 40 % fewer instructions than -O2, docs/performance.md).
# Compile options come after CMAKE_C_FLAGS_<CONFIG>, so this one wins.
add_compile_options($<$<CONFIG:RelWithDebInfo,Release>:-O3>)

include(cmake/Warnings.cmake)
include(cmake/Testing.cmake)
include(cmake/Fuzz.cmake)

find_package(PkgConfig REQUIRED)
find_package(SUNDIALS 6.4 REQUIRED)
find_package(CycloneDDS 0.10 REQUIRED)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(LIBCONFIG REQUIRED IMPORTED_TARGET libconfig)
pkg_check_modules(JSONC REQUIRED IMPORTED_TARGET json-c)
pkg_check_modules(MHD REQUIRED IMPORTED_TARGET libmicrohttpd)
find_library(MATH_LIBRARY m REQUIRED)

enable_testing()

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(predictor)
add_subdirectory(safety_monitor)
add_subdirectory(route_planner)
add_subdirectory(situation_display)
add_subdirectory(tools)
add_subdirectory(tests)
add_subdirectory(deploy)
