# SPDX-License-Identifier: GPL-3.0-or-later
# Each target defines LLVMFuzzerTestOneInput. Under clang with KERF_LIBFUZZER=ON it links
# libFuzzer; otherwise it links replay_main.cpp, which feeds it the seed corpus under ctest so
# the targets never rot.

find_package(nlohmann_json 3.10 REQUIRED)  # fab_fuzz reads the report back, as the tests do
set(KERF_FUZZ_TARGETS svg path_data flatten planar_map sanitize snap fab offset_checks)
# The list for dev.sh's bounded runs (one name a line), so that it is written only here.
list(JOIN KERF_FUZZ_TARGETS "\n" kerf_fuzz_lines)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/targets.txt "${kerf_fuzz_lines}\n")
foreach(name IN LISTS KERF_FUZZ_TARGETS)
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE kerf::kerf kerf_warnings)
  if(KERF_LIBFUZZER AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    target_compile_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
    target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(${name}_fuzz PRIVATE replay_main.cpp)
  endif()
endforeach()
target_link_libraries(fab_fuzz PRIVATE nlohmann_json::nlohmann_json)

if(KERF_BUILD_TESTS AND NOT KERF_LIBFUZZER)
  set(seeds ${CMAKE_SOURCE_DIR}/tests/data ${KERF_CORPUS_DIR}/parser-resvg ${KERF_CORPUS_DIR}/parser-w3c-svg11
            ${KERF_CORPUS_DIR}/lineart-stroke-icons ${CMAKE_CURRENT_SOURCE_DIR}/seeds)
  add_test(NAME fuzz.svg.replay COMMAND svg_fuzz ${seeds})
  add_test(NAME fuzz.path_data.replay COMMAND path_data_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${CMAKE_SOURCE_DIR}/tests/data)
  # tests/data/regressions holds every input a fuzzer ever failed on; all targets replay it.
  add_test(NAME fuzz.flatten.replay COMMAND flatten_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${CMAKE_SOURCE_DIR}/tests/data)
  add_test(NAME fuzz.planar_map.replay COMMAND planar_map_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${CMAKE_SOURCE_DIR}/tests/data)
  add_test(NAME fuzz.sanitize.replay COMMAND sanitize_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${CMAKE_SOURCE_DIR}/tests/data)
  add_test(NAME fuzz.snap.replay COMMAND snap_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${CMAKE_SOURCE_DIR}/tests/data)
  add_test(NAME fuzz.fab.replay COMMAND fab_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${CMAKE_SOURCE_DIR}/tests/data)
  add_test(NAME fuzz.offset_checks.replay COMMAND offset_checks_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${CMAKE_SOURCE_DIR}/tests/data/regressions)
endif()
