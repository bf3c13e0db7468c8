// SPDX-License-Identifier: GPL-3.0-or-later
// White-box tests of the exact grid predicates the planar map builds on (src/exact.h).
#include "exact.h"
#include "segment_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

namespace kerf::detail {
namespace {

// Closed segments ab and cd share a point (exact, small integers).
bool closed_segments_meet(IPoint a, IPoint b, IPoint c, IPoint d) {
  auto on = [](IPoint p, IPoint q, IPoint r) {  // r on closed segment pq, given collinear
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y && r.y <= std::max(p.y, q.y);
  };
  const int o1 = sign(orient(a, b, c)), o2 = sign(orient(a, b, d)), o3 = sign(orient(c, d, a)), o4 = sign(orient(c, d, b));
  if (o1 != o2 && o3 != o4 && o1 * o2 <= 0 && o3 * o4 <= 0 && (o1 != 0 || o2 != 0)) return true;
  return (o1 == 0 && on(a, b, c)) || (o2 == 0 && on(a, b, d)) || (o3 == 0 && on(c, d, a)) || (o4 == 0 && on(c, d, b));
}

// The reference: an end point inside the closed square, or the segment meets one of its sides.
bool meets_square_reference(IPoint a, IPoint b, IPoint g, std::int64_t h) {
  auto inside = [&](IPoint p) { return std::abs(p.x - g.x) <= h && std::abs(p.y - g.y) <= h; };
  if (inside(a) || inside(b)) return true;
  const IPoint c[4] = {{g.x - h, g.y - h}, {g.x + h, g.y - h}, {g.x + h, g.y + h}, {g.x - h, g.y + h}};
  for (int k = 0; k < 4; ++k)
    if (closed_segments_meet(a, b, c[k], c[(k + 1) % 4])) return true;
  return false;
}

// segment_meets_pixel as first written: all four perturbed corners tested.
bool meets_pixel_reference(IPoint a, IPoint b, IPoint g) {
  const std::int64_t lox = 2 * g.x - 1, hix = 2 * g.x + 1, loy = 2 * g.y - 1, hiy = 2 * g.y + 1;
  const std::int64_t ax = 2 * a.x, ay = 2 * a.y, bx = 2 * b.x, by = 2 * b.y;
  if (std::max(ax, bx) < lox || std::min(ax, bx) >= hix) return false;
  if (std::max(ay, by) < loy || std::min(ay, by) >= hiy) return false;
  const i128 dx = bx - ax, dy = by - ay;
  auto side = [&](std::int64_t cx, std::int64_t cy, int shift_x, int shift_y) {
    const i128 o = dx * (cy - ay) - dy * (cx - ax);
    if (o != 0) return sign(o);
    return sign(dy * shift_x - dx * shift_y);
  };
  const int s0 = side(lox, loy, 0, 0), s1 = side(hix, loy, 1, 0), s2 = side(lox, hiy, 0, 1), s3 = side(hix, hiy, 1, 1);
  return !(s0 > 0 && s1 > 0 && s2 > 0 && s3 > 0) && !(s0 < 0 && s1 < 0 && s2 < 0 && s3 < 0);
}

TEST(ExactPredicates, SegmentMeetsPixelMatchesTheFourCornerTest) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::int64_t> u(-6, 6), big(-(std::int64_t{1} << 40), std::int64_t{1} << 40);
  int met = 0, corner_cases = 0;
  for (int trial = 0; trial < 400000; ++trial) {
    IPoint a{u(rng), u(rng)}, b{u(rng), u(rng)}, g{u(rng), u(rng)};
    if (trial % 4 == 3) {  // far from the origin: the same configuration shifted
      const IPoint s{big(rng), big(rng)};
      a = {a.x + s.x, a.y + s.y}, b = {b.x + s.x, b.y + s.y}, g = {g.x + s.x, g.y + s.y};
    }
    const bool got = segment_meets_pixel(a, b, g);
    ASSERT_EQ(got, meets_pixel_reference(a, b, g)) << a.x << "," << a.y << " " << b.x << "," << b.y << " g " << g.x << "," << g.y;
    met += got;
    // Lines through a pixel corner: where the perturbation decides.
    const i128 dx = 2 * (b.x - a.x), dy = 2 * (b.y - a.y), oc = dx * (2 * g.y - 2 * a.y) - dy * (2 * g.x - 2 * a.x);
    corner_cases += oc == (dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy) || oc == -((dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy));
  }
  EXPECT_GT(met, 10000);  // both outcomes well represented
  EXPECT_GT(corner_cases, 1000);
}

TEST(ExactPredicates, SegmentMeetsSquareMatchesTheReference) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::int64_t> u(-9, 9);
  int met = 0;
  for (int trial = 0; trial < 200000; ++trial) {
    const IPoint a{u(rng), u(rng)}, b{u(rng), u(rng)}, g{u(rng) / 2, u(rng) / 2};
    const std::int64_t h = 1 + trial % 3;
    const bool got = segment_meets_square(a, b, g, h);
    ASSERT_EQ(got, meets_square_reference(a, b, g, h)) << a.x << "," << a.y << " " << b.x << "," << b.y << " g " << g.x << "," << g.y << " h " << h;
    met += got;
  }
  EXPECT_GT(met, 20000);  // both outcomes well represented
  EXPECT_LT(met, 180000);
}

// The lemma behind step 5's shortcut (src/planar_map.cpp): a segment whose end points lie within
// L-infinity distance 2 of a chord meets only pixels whose centres lie within 3 of that chord.
TEST(ExactPredicates, PixelsMetNearAChordAreWithinItsTube) {
  std::mt19937 rng(9);
  std::uniform_int_distribution<std::int64_t> u(-40, 40), v(-6, 6);
  int checked = 0;
  for (int trial = 0; trial < 100000; ++trial) {
    const IPoint a{u(rng), u(rng)}, b{u(rng), u(rng)};
    const IPoint p{u(rng) / 4 + v(rng), u(rng) / 4 + v(rng)}, q{u(rng) / 4 + v(rng), u(rng) / 4 + v(rng)};
    if (!segment_meets_square(a, b, p, 2) || !segment_meets_square(a, b, q, 2)) continue;
    for (std::int64_t gx = std::min(p.x, q.x) - 1; gx <= std::max(p.x, q.x) + 1; ++gx)
      for (std::int64_t gy = std::min(p.y, q.y) - 1; gy <= std::max(p.y, q.y) + 1; ++gy) {
        if (!segment_meets_pixel(p, q, {gx, gy})) continue;
        ++checked;
        const IPoint g{gx, gy};
        ASSERT_TRUE(segment_meets_square(a, b, g, 3));
        // ... hence within L-infinity distance 3 of ab's line (the tube step 4 collects), and
        // projected on b - a within |dx| + |dy| of pq's projections (the stretch step 5 tests).
        const i128 l1 = std::abs(b.x - a.x) + std::abs(b.y - a.y);
        const i128 o = orient(a, b, g);
        ASSERT_LE(o < 0 ? -o : o, 3 * l1);
        const i128 pp = dot(a, b, p), pq = dot(a, b, q), pg = dot(a, b, g);
        ASSERT_GE(pg, std::min(pp, pq) - l1);
        ASSERT_LE(pg, std::max(pp, pq) + l1);
      }
  }
  EXPECT_GT(checked, 10000);
}

// Whether segment ab meets the closed box [x0, x1] x [y0, y1] (Liang-Barsky clipping).
bool segment_meets_box(Point a, Point b, double x0, double y0, double x1, double y1) {
  double t0 = 0, t1 = 1;
  const double dx = b.x - a.x, dy = b.y - a.y;
  for (const auto& [p, q] : {std::pair{-dx, a.x - x0}, {dx, x1 - a.x}, {-dy, a.y - y0}, {dy, y1 - a.y}}) {
    if (p == 0) {
      if (q < 0) return false;
    } else {
      const double t = q / p;
      if (p < 0) t0 = std::max(t0, t);
      else t1 = std::min(t1, t);
    }
  }
  return t0 <= t1;
}

// Distance between segments ab and cd in doubles (0 where they cross), for the test below.
double segment_distance(Point a, Point b, Point c, Point d) {
  auto side = [](Point p, Point q, Point r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
  const double s1 = side(a, b, c), s2 = side(a, b, d), s3 = side(c, d, a), s4 = side(c, d, b);
  if (((s1 < 0 && s2 > 0) || (s1 > 0 && s2 < 0)) && ((s3 < 0 && s4 > 0) || (s3 > 0 && s4 < 0))) return 0;
  return std::min({distance_to_segment(a, c, d), distance_to_segment(b, c, d), distance_to_segment(c, a, b), distance_to_segment(d, a, b)});
}

// SegmentGrid (src/segment_grid.h) reports every segment near a query, once: for a point query
// every segment that meets the box around it, for a segment query every segment within the
// query's distance (it walks the cells along the query, not over its bounding box). Compact
// sets use the dense table, spread-out ones the hashed cells; both against brute force,
// including queries far outside the segments, degenerate (point) segments, long slanted
// segments (registered along their cells, not over their whole box) and long slanted queries.
TEST(SegmentGrid, ReportsEverySegmentNearAQueryOnceInBothLayouts) {
  struct S {
    Point a, b;
  };
  std::mt19937 rng(5);
  std::size_t long_queries_meeting = 0;
  for (const double spread : {10.0, 1e6}) {  // one cluster, then clusters far apart
    std::uniform_real_distribution<double> u(0, 10), pick(0, 1);
    LargeVector<S> segs;
    for (int i = 0; i < 400; ++i) {
      const double ox = pick(rng) < 0.5 ? 0 : spread, oy = pick(rng) < 0.5 ? 0 : -spread;
      const Point a{ox + u(rng), oy + u(rng)};
      const double reach = i % 7 == 0 ? 12 : 1;  // every seventh long: many cells either way
      const Point b = i % 10 == 0 ? a : Point{a.x + reach * (u(rng) / 5 - 1), a.y + reach * (u(rng) / 5 - 1)};
      segs.push_back({a, b});
    }
    const SegmentGrid<S> grid(segs, 0.7);
    for (int q = 0; q < 3000; ++q) {
      const double ox = pick(rng) < 0.5 ? 0 : spread, oy = pick(rng) < 0.5 ? 0 : -spread;
      const double far = q % 50 == 0 ? 1e12 : 0;  // far outside every cell
      const Point a{ox + far + 14 * pick(rng) - 2, oy + 14 * pick(rng) - 2};
      const int kind = q % 3;  // a point, a short segment, a long slanted one across the cluster
      const double reach = kind == 0 ? 0 : kind == 1 ? 1 : 14;
      const double angle = 6.283185307179586 * pick(rng);
      const Point b{a.x + reach * std::cos(angle), a.y + reach * std::sin(angle)};
      const double r = 2 * pick(rng);
      std::multiset<std::uint32_t> got;
      grid.near(a, b, r, [&](std::uint32_t i) { got.insert(i); });
      for (std::uint32_t i = 0; i < segs.size(); ++i) {
        const S& s = segs[i];
        const bool meets = kind == 0 ? segment_meets_box(s.a, s.b, a.x - r, a.y - r, a.x + r, a.y + r)
                                     : segment_distance(s.a, s.b, a, b) <= r * (1 - 1e-9);
        if (meets) ASSERT_EQ(got.count(i), 1u) << "spread " << spread << " query " << q << " segment " << i;
        else ASSERT_LE(got.count(i), 1u);
        long_queries_meeting += meets && kind == 2;
      }
    }
  }
  EXPECT_GT(long_queries_meeting, 1000u);  // the long queries did meet segments
}

// Segments of very different lengths go to levels of coarser cells, so none registers in more
// than a few hundred cells, and queries still report every segment near them exactly once.
TEST(SegmentGrid, LongSegmentsAmongShortOnesGoToCoarserLevels) {
  struct S {
    Point a, b;
  };
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  LargeVector<S> segs;
  for (int i = 0; i < 2000; ++i) {  // short chords in a 20 x 20 patch, and a few long slanted lines
    const bool long_one = i % 100 == 0;
    const Point a{20 * u(rng), 20 * u(rng)};
    const double len = long_one ? 50 + 5000 * u(rng) : 0.2 * u(rng), angle = 6.283185307179586 * u(rng);
    segs.push_back({a, {a.x + len * std::cos(angle), a.y + len * std::sin(angle)}});
  }
  const SegmentGrid<S> grid(segs, 0.05);
  EXPECT_GE(grid.levels(), 3u);
  EXPECT_LE(grid.entries(), 3 * 70 * segs.size());  // one level: ~5000 / 0.05 cells for each long line
  for (int q = 0; q < 3000; ++q) {
    const Point a{30 * u(rng) - 5, 30 * u(rng) - 5};
    const double reach = q % 3 == 0 ? 0 : q % 3 == 1 ? 0.5 : 40, angle = 6.283185307179586 * u(rng);
    const Point b{a.x + reach * std::cos(angle), a.y + reach * std::sin(angle)};
    // Every fifth a wide search (a nearest-distance search far from the segments): its box has
    // more cells than the levels have occupied ones, which the grid then scans instead.
    const double r = q % 5 == 0 ? 40 * u(rng) : 0.3 * u(rng);
    std::multiset<std::uint32_t> got;
    grid.near(a, b, r, [&](std::uint32_t i) { got.insert(i); });
    for (std::uint32_t i = 0; i < segs.size(); ++i) {
      if (segment_distance(segs[i].a, segs[i].b, a, b) <= r * (1 - 1e-9)) ASSERT_EQ(got.count(i), 1u) << "query " << q << " segment " << i;
      else ASSERT_LE(got.count(i), 1u);
    }
  }
}

}  // namespace
}  // namespace kerf::detail
