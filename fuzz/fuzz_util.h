// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Oracle shared by the fuzz targets: a violated invariant aborts, which libFuzzer and the replay
// test both report as a failure.

#include <cstdio>
#include <cstdlib>

#define KERF_FUZZ_CHECK(cond)                                                     \
  do {                                                                            \
    if (!(cond)) {                                                                \
      std::fprintf(stderr, "fuzz invariant failed: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                               \
    }                                                                             \
  } while (0)
