# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.20)
project(kerf VERSION 0.1.0 DESCRIPTION "Vector art to CNC-cuttable intarsia pieces" LANGUAGES CXX)

option(KERF_BUILD_TESTS "Build the unit tests" ON)
option(KERF_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(KERF_BUILD_FUZZERS "Build the fuzz targets (libFuzzer under clang, replay mains otherwise)" ON)
option(KERF_BUILD_APPS "Build the kerf command-line tool" ON)
option(KERF_LIBFUZZER "Link fuzz targets with libFuzzer and instrument the library (clang only)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)

find_package(pugixml REQUIRED)

# Warnings for kerf's own targets only.
add_library(kerf_warnings INTERFACE)
target_compile_options(kerf_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

add_library(kerf
  src/svg.cpp
  src/path_data.cpp
  src/flatten.cpp
  src/report.cpp
  src/preview.cpp
  src/file.cpp
  src/planar_map.cpp
  src/sanitize.cpp
  src/pieces.cpp
  src/fabricate.cpp
  src/snap.cpp
  src/offset.cpp
  src/winding.cpp
  src/morphology.cpp
  src/machining.cpp
  src/rectangle_fit.cpp
  src/memory.cpp)
add_library(kerf::kerf ALIAS kerf)
target_include_directories(kerf PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(kerf PUBLIC cxx_std_20)
# Deterministic floating point: no fused multiply-add contraction (same output on every build).
target_compile_options(kerf PRIVATE -ffp-contract=off)
find_package(Threads REQUIRED)  # the checks' optional worker threads (CheckOptions::threads)
target_link_libraries(kerf
  PUBLIC Threads::Threads
  PRIVATE pugixml::pugixml $<BUILD_INTERFACE:kerf_warnings>)
if(KERF_LIBFUZZER)
  target_compile_options(kerf PRIVATE -fsanitize=fuzzer-no-link)  # coverage for the fuzzers
endif()
set_target_properties(kerf PROPERTIES VERSION ${PROJECT_VERSION} POSITION_INDEPENDENT_CODE ON)

if(KERF_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  add_executable(kerf_cli apps/kerf/main.cpp)
  set_target_properties(kerf_cli PROPERTIES OUTPUT_NAME kerf)
  target_link_libraries(kerf_cli PRIVATE kerf::kerf CLI11::CLI11 kerf_warnings)
  install(TARGETS kerf_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# Installation and the CMake package for find_package(kerf).
include(CMakePackageConfigHelpers)
install(TARGETS kerf EXPORT kerfTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/kerf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT kerfTargets NAMESPACE kerf:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kerf)
configure_package_config_file(cmake/kerfConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/kerfConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kerf)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/kerfConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kerfConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/kerfConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kerf)

set(KERF_CORPUS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/corpus" CACHE PATH "Shared test corpus")

if(KERF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KERF_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(KERF_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
