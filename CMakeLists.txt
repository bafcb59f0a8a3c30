cmake_minimum_required(VERSION 3.25)
project(lauv_hil VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(LAUV_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(LAUV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LAUV_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(LAUV_FULL_DEBUG_INFO "RelWithDebInfo with full debug info (-g); off: line tables only (-g1), backtraces keep file:line and the build is 30 % faster" OFF)
option(LAUV_UNITY_BUILD "Compile the libraries and programs (not the tests) as unity batches: the first build in half the time" ON)
option(LAUV_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; a build directory of its own: tools/fuzz)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# No build path in the binaries (__FILE__, debug info): the same bytes from any checkout, and the
# package embeds nothing of the machine that built it.
add_compile_options(-ffile-prefix-map=${PROJECT_BINARY_DIR}=build -ffile-prefix-map=${PROJECT_SOURCE_DIR}=.)
if(NOT LAUV_FULL_DEBUG_INFO)
  add_compile_options($<$<CONFIG:RelWithDebInfo>:-g1>)  # after CMake's -g, so it wins
endif()
# Static libraries do not wait for the libraries they link to: more of the build runs on both cores.
set(CMAKE_OPTIMIZE_DEPENDENCIES ON)
if(LAUV_WERROR)
  add_compile_options(-Werror)
endif()
if(LAUV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LAUV_FUZZ needs clang (CXX=clang++): libFuzzer is part of clang")
  endif()
  # Everything instrumented for coverage and checked by ASan/UBSan; the targets add libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency is a Debian package (tools/install-deps installs them); nothing is downloaded.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# The one version (project(VERSION) above) as a header every binary's --version includes.
configure_file(cmake/lauv_version.h.in ${PROJECT_BINARY_DIR}/generated/lauv_version.h @ONLY)
add_library(lauv_version INTERFACE)
target_include_directories(lauv_version INTERFACE ${PROJECT_BINARY_DIR}/generated)

# Unity batches share the Asio/Eigen/json headers and their instantiations among 8 sources; the
# fuzz build (tools/fuzz) turns them off, so the sources of the libraries it links (all but the
# commands and the programs' own files) still compile on their own in CI.
if(LAUV_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()
add_subdirectory(sim-core)
add_subdirectory(can-defs)
add_subdirectory(firmware-shim)
add_subdirectory(tools/wmm-convert)
add_subdirectory(bridge)
add_subdirectory(tools)
include(cmake/install.cmake)
set(CMAKE_UNITY_BUILD OFF)

if(LAUV_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LAUV_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
