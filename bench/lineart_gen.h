// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Seeded generator of realistic line art as kerf Linework: closed blobs (wobbly rings) and long
// wavy strokes, at a density that keeps a few crossings per segment whatever the size.

#include <kerf/flatten.h>

#include <cmath>
#include <random>

namespace kerf::bench {

inline Linework synthetic_lineart(std::size_t segments, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  // Canvas side grows with sqrt(n) so density (and crossings per segment) stays constant.
  const double side = 20 * std::sqrt(static_cast<double>(segments) / 100.0);
  Linework lw;
  lw.tolerance_mm = 0.001;
  std::size_t made = 0;
  std::uint32_t curve = 0;
  while (made < segments) {
    Polyline p;
    p.curve = curve++;
    if (u(rng) < 0.7) {  // a blob of 48 segments
      const double cx = side * u(rng), cy = side * u(rng), r = 1.5 + 6 * u(rng);
      const double w1 = u(rng), w2 = u(rng);
      const int n = 48;
      for (int k = 0; k <= n; ++k) {
        const double a = 2 * 3.141592653589793 * (k % n) / n;
        const double rr = r * (1 + 0.25 * std::sin(3 * a + 6 * w1) + 0.1 * std::sin(7 * a + 6 * w2));
        p.points.push_back({cx + rr * std::cos(a), cy + rr * std::sin(a)});
        p.provenance.push_back({static_cast<std::uint32_t>(k == 0 ? 0 : k - 1), k == 0 ? 0.0 : 1.0});
      }
      p.closed = true;
    } else {  // a wavy stroke of 256 segments
      const double x0 = side * u(rng), y0 = side * u(rng), ang = 2 * 3.141592653589793 * u(rng);
      const double len = side * (0.2 + 0.3 * u(rng)), amp = 1 + 3 * u(rng), waves = 2 + 6 * u(rng);
      const int n = 256;
      for (int k = 0; k <= n; ++k) {
        const double s = len * k / n, off = amp * std::sin(waves * 6.283185307179586 * k / n);
        p.points.push_back({x0 + s * std::cos(ang) - off * std::sin(ang), y0 + s * std::sin(ang) + off * std::cos(ang)});
        p.provenance.push_back({static_cast<std::uint32_t>(k == 0 ? 0 : k - 1), k == 0 ? 0.0 : 1.0});
      }
    }
    made += p.points.size() - 1;
    lw.polylines.push_back(std::move(p));
  }
  return lw;
}

}  // namespace kerf::bench
