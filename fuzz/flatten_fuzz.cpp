// SPDX-License-Identifier: GPL-3.0-or-later
// Flattening: segments decoded from the bytes, biased toward degenerate configurations
// (repeated points, values a few ulps apart, small integers). Oracle: every chord certified
// within the tolerance, and a dense-sampling check of the curve-to-polyline distance.

#include <kerf/flatten.h>

#include "fuzz_util.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace {

struct Bytes {
  const std::uint8_t* p;
  std::size_t n;
  std::uint8_t byte() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
  double value(double prev) {
    switch (byte() % 4) {
      case 0: return static_cast<double>(static_cast<std::int8_t>(byte()));  // small integers
      case 1: return std::nextafter(prev, prev + 1 + byte());                // ulps apart
      case 2: return prev;                                                    // repeated
      default: {
        std::int32_t v = 0;
        for (int i = 0; i < 4; ++i) v = (v << 8) | byte();
        return v / 65536.0;
      }
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes b{data, size};
  double tol = std::ldexp(1.0, -static_cast<int>(b.byte() % 24));  // 1 .. 6e-8
  double prev = 0;
  kerf::Segment s;
  s.kind = static_cast<kerf::SegmentKind>(1 + b.byte() % 3);
  for (int i = 0; i <= s.degree(); ++i) {
    s.p[i].x = prev = b.value(prev);
    s.p[i].y = prev = b.value(prev);
  }
  // Bounded work per input: the tolerance is at least 2^-28 of the control polygon's extent
  // (a few thousand chords at most, where the uncapped ratio reached 2^38 and a million chords),
  // so executions go to new shapes rather than to the chords of one.
  double extent = 0;
  for (int i = 1; i <= s.degree(); ++i) extent = std::max({extent, std::abs(s.p[i].x - s.p[0].x), std::abs(s.p[i].y - s.p[0].y)});
  if (std::isfinite(extent)) tol = std::max(tol, std::ldexp(extent, -28));
  std::vector<kerf::Point> pts{s.start()};
  std::vector<double> ts{0.0};
  kerf::flatten_segment(s, tol, pts, ts);
  KERF_FUZZ_CHECK(ts.back() == 1.0);
  KERF_FUZZ_CHECK(pts.back() == s.end());
  for (std::size_t i = 1; i < pts.size(); ++i) {
    KERF_FUZZ_CHECK(ts[i] > ts[i - 1]);
    KERF_FUZZ_CHECK(kerf::chord_deviation_bound(s, ts[i - 1], ts[i]) <= tol);
    // Independent check: samples of the curve are within tol of their chord.
    for (int k = 1; k < 8; ++k) {
      const double t = ts[i - 1] + (ts[i] - ts[i - 1]) * k / 8;
      const double d = kerf::distance_to_segment(kerf::eval(s, t), pts[i - 1], pts[i]);
      KERF_FUZZ_CHECK(d <= tol * (1 + 1e-9));
    }
  }
  return 0;
}
