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

namespace kerf::bench {

/// Polylines as Linework (each a separate curve), from point lists.
inline void add_polyline(Linework& lw, const std::vector<Point>& pts, bool closed) {
  Polyline p;
  p.curve = static_cast<std::uint32_t>(lw.polylines.size());
  p.closed = closed;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    p.points.push_back(pts[k]);
    p.provenance.push_back({static_cast<std::uint32_t>(k == 0 ? 0 : k - 1), k == 0 ? 0.0 : 1.0});
  }
  lw.polylines.push_back(std::move(p));
}

/// Degenerate families (docs/benchmarks.md), each with a perturbed twin (`jitter` > 0 moves
/// every vertex by up to that many mm, seeded), so the cost of degeneracy reads as a ratio:
/// 0: n collinear, heavily overlapping segments on a few lines, inside a frame;
/// 1: min(n, 200) lines through one common point, closed by a circle (perturbed, they cross
///    pairwise near the centre: quadratic in the line count, hence the cap);
/// 2: n/64 pairs of near-tangent circles (64 chords each), touching or 1 µm apart.
inline Linework degenerate(int family, std::size_t n, double jitter, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), u01(0, 1);
  auto j = [&](Point p) { return jitter > 0 ? Point{p.x + jitter * u(rng), p.y + jitter * u(rng)} : p; };
  Linework lw;
  lw.tolerance_mm = 0.001;
  if (family == 0) {
    const Point corner = j({0, 0});
    add_polyline(lw, {corner, j({100, 0}), j({100, 100}), j({0, 100}), corner}, true);
    for (std::size_t i = 0; i < n; ++i) {
      const double y = 10.0 * static_cast<double>(1 + i % 9);
      const double a = std::floor(80 * u01(rng)), b = a + 1 + std::floor((99 - a) * u01(rng));
      add_polyline(lw, {j({a, y}), j({b, y})}, false);
    }
  } else if (family == 1) {
    std::vector<Point> circle;
    for (int k = 0; k < 256; ++k) {
      const double t = 6.283185307179586 * k / 256;
      circle.push_back(j({50 + 45 * std::cos(t), 50 + 45 * std::sin(t)}));
    }
    circle.push_back(circle.front());  // closed exactly, perturbed or not
    add_polyline(lw, circle, true);
    const std::size_t lines = std::min<std::size_t>(n, 200);
    for (std::size_t i = 0; i < lines; ++i) {
      const double t = 3.141592653589793 * (static_cast<double>(i) + 0.5) / static_cast<double>(lines);
      const double x = std::ldexp(std::round(std::ldexp(48 * std::cos(t), 20)), -20), y = std::ldexp(std::round(std::ldexp(48 * std::sin(t), 20)), -20);
      add_polyline(lw, {j({50 + x, 50 + y}), j({50 - x, 50 - y})}, false);
    }
  } else {
    const std::size_t pairs = std::max<std::size_t>(1, n / 128);
    const std::size_t side = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(pairs))));
    for (std::size_t i = 0; i < pairs; ++i) {
      const double cx = 30.0 * static_cast<double>(i % side), cy = 30.0 * static_cast<double>(i / side), r = 6;
      for (int c = 0; c < 2; ++c) {
        std::vector<Point> circle;
        const double ox = cx + (c == 0 ? -r : r + (i % 2 ? 0.001 : 0.0));
        for (int k = 0; k < 64; ++k) {
          const double t = 6.283185307179586 * k / 64;
          circle.push_back(j({ox + r * std::cos(t), cy + r * std::sin(t)}));
        }
        circle.push_back(circle.front());
        add_polyline(lw, circle, true);
      }
    }
  }
  return lw;
}

/// `lines` straight lines through (50, 50), 96 mm long, each end moved by up to `jitter` mm
/// (seeded): nearly every pair crosses, within jitter / sin(angle) of the centre, so the
/// crossings crowd into a few micrometres (docs/planar_map.md, step 4).
inline Linework crowded_star(int lines, double jitter, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Linework lw;
  lw.tolerance_mm = 0.001;
  for (int i = 0; i < lines; ++i) {
    const double t = 3.141592653589793 * (i + 0.5) / lines, c = 48 * std::cos(t), s = 48 * std::sin(t);
    add_polyline(lw, {{50 + c + jitter * u(rng), 50 + s + jitter * u(rng)}, {50 - c + jitter * u(rng), 50 - s + jitter * u(rng)}}, false);
  }
  return lw;
}

}  // namespace kerf::bench
