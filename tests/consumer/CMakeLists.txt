# SPDX-License-Identifier: GPL-3.0-or-later
# A downstream project using the installed kerf package.
cmake_minimum_required(VERSION 3.20)
project(kerf_consumer LANGUAGES CXX)
find_package(kerf 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE kerf::kerf)
