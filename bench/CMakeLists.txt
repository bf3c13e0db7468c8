# SPDX-License-Identifier: GPL-3.0-or-later
find_package(benchmark REQUIRED)
add_executable(flatten_bench flatten_bench.cpp)
target_link_libraries(flatten_bench PRIVATE kerf::kerf benchmark::benchmark kerf_warnings)
target_compile_options(flatten_bench PRIVATE -ffp-contract=off)
if(KERF_BUILD_TESTS)
  # Keeps the benchmark from rotting; its figures come from a real run (see README).
  add_test(NAME bench.flatten.smoke COMMAND flatten_bench --benchmark_min_time=0.01 --benchmark_filter=/64)
endif()
