# SPDX-License-Identifier: GPL-3.0-or-later
find_package(GTest REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)  # the tests read reports back with an independent JSON parser
include(GoogleTest)

add_executable(kerf_tests
  bezier_test.cpp
  path_data_test.cpp
  svg_test.cpp
  flatten_test.cpp
  report_test.cpp
  file_test.cpp
  corpus_test.cpp
  planar_map_test.cpp
  snap_test.cpp
  offset_test.cpp
  morphology_test.cpp
  machining_test.cpp
  rectangle_fit_test.cpp
  box_grid_test.cpp
  exact_test.cpp
  json_writer_test.cpp
  large_alloc_test.cpp
  peer_data_test.cpp)
target_link_libraries(kerf_tests PRIVATE kerf::kerf GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json kerf_warnings)
# exact_test.cpp tests internal predicates: the library's private headers.
target_include_directories(kerf_tests PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_compile_definitions(kerf_tests PRIVATE
  KERF_CORPUS_DIR="${KERF_CORPUS_DIR}"
  KERF_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(kerf_tests DISCOVERY_TIMEOUT 60)

if(KERF_BUILD_APPS)
  add_test(NAME cli.flatten COMMAND ${CMAKE_COMMAND}
    -DKERF=$<TARGET_FILE:kerf_cli> -DSRC=${CMAKE_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cmake)
endif()

# Build a tiny consumer against the installed package: find_package(kerf) + kerf::kerf.
add_test(NAME install.consumer COMMAND ${CMAKE_COMMAND}
  -DBUILD=${CMAKE_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
  -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer-work -DGENERATOR=${CMAKE_GENERATOR}
  -DCC_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data
  -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
set_tests_properties(install.consumer PROPERTIES TIMEOUT 600)

# kerf's reading of the corpus against librsvg's rendering (render_test.cpp): rsvg-convert
# (librsvg2-bin) at run time, libpng to read its images; both test-only.
find_package(PNG)
if(PNG_FOUND)
  add_executable(kerf_render_tests render_test.cpp)
  target_link_libraries(kerf_render_tests PRIVATE kerf::kerf PNG::PNG pugixml::pugixml GTest::gtest GTest::gtest_main kerf_warnings)
  target_compile_definitions(kerf_render_tests PRIVATE KERF_CORPUS_DIR="${KERF_CORPUS_DIR}")
  gtest_discover_tests(kerf_render_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 1800)
else()
  message(WARNING "libpng not found: the rendering comparison is not built (apt-get install libpng-dev)")
endif()

# The CGAL reference cross-check lives in its own binary: it is the one test translation unit
# that includes CGAL (slow to compile), and it needs CGAL only as a test dependency.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(kerf_cgal_tests cgal_reference_test.cpp)
  target_link_libraries(kerf_cgal_tests PRIVATE kerf::kerf CGAL::CGAL GTest::gtest GTest::gtest_main)
  target_compile_definitions(kerf_cgal_tests PRIVATE KERF_CORPUS_DIR="${KERF_CORPUS_DIR}")
  gtest_discover_tests(kerf_cgal_tests DISCOVERY_TIMEOUT 60)
else()
  message(WARNING "CGAL not found: the CGAL reference tests are not built (apt-get install libcgal-dev)")
endif()
