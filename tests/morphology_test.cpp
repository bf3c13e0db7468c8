// SPDX-License-Identifier: GPL-3.0-or-later
// Morphology by a polygonal disk, checked against distances measured directly.
#include <kerf/morphology.h>
#include <kerf/pieces.h>
#include <kerf/tolerance.h>

#include "morphology_cycles.h"  // white-box: the second step of the checks' closing
#include "winding.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <queue>
#include <random>

namespace kerf {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<Point> on_grid(std::vector<Point> ring) {
  for (Point& p : ring) p = {std::round(p.x / kGridQuantumMm) * kGridQuantumMm, std::round(p.y / kGridQuantumMm) * kGridQuantumMm};
  return ring;
}

// A random star-shaped ring (counter-clockwise) around c.
std::vector<Point> star(std::mt19937_64& rng, Point c, double r0, double r1, int n) {
  std::uniform_real_distribution<double> rad(r0, r1);
  std::vector<Point> ring;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    const double r = rad(rng);
    ring.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
  return on_grid(ring);
}

Region region_of(std::vector<Point> outer, std::vector<std::vector<Point>> holes = {}) {
  Region r{std::move(outer), std::move(holes), 0};
  r.area = ring_area(r.outer);
  for (const auto& h : r.holes) r.area += ring_area(h);
  return r;
}

bool in_set(const std::vector<Region>& rs, Point p) {
  for (const Region& r : rs)
    if (contains(r, p)) return true;
  return false;
}
// Distance from p to the set (0 inside).
double set_distance(const std::vector<Region>& rs, Point p) {
  if (in_set(rs, p)) return 0;
  double d = INFINITY;
  for (const Region& r : rs) d = std::min(d, distance_to_boundary(r, p));
  return d;
}
// Distance from p to the complement of the set (0 outside).
double depth_in(const std::vector<Region>& rs, Point p) {
  if (!in_set(rs, p)) return 0;
  double d = INFINITY;
  for (const Region& r : rs) d = std::min(d, distance_to_boundary(r, p));
  return d;
}
double total_area(const std::vector<Region>& rs) {
  double a = 0;
  for (const Region& r : rs) a += r.area;
  return a;
}

// A star with a star hole, or a star alone; with `small`, also holes and islands that fit
// inside the disk (the cases where a convolution's winding alone would be wrong).
std::vector<Region> random_shape(std::mt19937_64& rng, bool hole, bool small = false) {
  auto outer = star(rng, {0, 0}, 4, 10, 24);
  if (!hole) return {region_of(outer)};
  auto h = star(rng, {0, 0}, small ? 0.3 : 1, small ? 1.2 : 3.5, 12);
  std::reverse(h.begin(), h.end());
  std::vector<Region> out{region_of(outer, {h})};
  if (small) {
    auto h2 = star(rng, {5, 0}, 0.3, 0.9, 9);
    std::reverse(h2.begin(), h2.end());
    out[0].holes.push_back(h2);
    out[0].area += ring_area(h2);
    out.push_back(region_of(star(rng, {13, 13}, 0.2, 0.8, 7)));  // an island far off
  }
  return out;
}

TEST(Morphology, DiskPolygonIsWithinToleranceOnTheRightSide) {
  for (double r : {0.05, 0.5, 1.5875, 20.0})
    for (double tol : {1e-4, 1e-3, 1e-2}) {
      const auto in = disk_polygon(r, tol, DiskBound::Inside), out = disk_polygon(r, tol, DiskBound::Outside);
      ASSERT_EQ(in.size(), out.size());
      EXPECT_EQ(in.size() % 4, 0u);
      const double m = static_cast<double>(in.size());
      for (const Vec2& v : in) EXPECT_NEAR(length(v), r, 1e-12 * r);
      for (const Vec2& v : out) EXPECT_NEAR(length(v), r / std::cos(kPi / m), 1e-12 * r);
      // Inscribed: edge midpoints within tol of the circle; circumscribed: vertices within tol.
      EXPECT_LE(r - r * std::cos(kPi / m), tol);
      EXPECT_LE(r / std::cos(kPi / m) - r, tol * (1 + 1e-12));
    }
}

// The contract, measured directly: Outside dilation contains every point within r of the shape
// and nothing farther than r + tol; Inside dilation contains nothing farther than r and
// everything within r - tol. Erosion likewise on depth.
TEST(Morphology, DilateAndErodeAgreeWithDistances) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coord(-14, 14);
  const double slack = 4 * kGridQuantumMm;
  int checked = 0;
  for (int trial = 0; trial < 16; ++trial) {
    const auto shape = random_shape(rng, trial % 2 == 1, trial >= 12);
    const double r = trial < 6 ? 0.8 : trial < 12 ? 2.5 : 1.6, tol = 0.01;
    auto dout = dilate(shape, r, tol, DiskBound::Outside), din = dilate(shape, r, tol, DiskBound::Inside);
    auto eout = erode(shape, r, tol, DiskBound::Outside), ein = erode(shape, r, tol, DiskBound::Inside);
    ASSERT_TRUE(dout && din && eout && ein);
    for (int k = 0; k < 3000; ++k) {
      const Point p{coord(rng), coord(rng)};
      const double d = set_distance(shape, p), e = depth_in(shape, p);
      if (d <= r - slack) {
        EXPECT_TRUE(in_set(*dout, p)) << "trial " << trial << " d " << d;
      }
      if (d > r + tol + slack) {
        EXPECT_FALSE(in_set(*dout, p)) << "trial " << trial << " d " << d;
      }
      if (d > r + slack) {
        EXPECT_FALSE(in_set(*din, p)) << "trial " << trial << " d " << d;
      }
      if (d <= r - tol - slack) {
        EXPECT_TRUE(in_set(*din, p)) << "trial " << trial << " d " << d;
      }
      if (e >= r + slack) {
        EXPECT_TRUE(in_set(*ein, p)) << "trial " << trial << " e " << e;
      }
      if (e < r - tol - slack) {
        EXPECT_FALSE(in_set(*ein, p)) << "trial " << trial << " e " << e;
      }
      if (e < r - slack) {
        EXPECT_FALSE(in_set(*eout, p)) << "trial " << trial << " e " << e;
      }
      if (e >= r + tol + slack) {
        EXPECT_TRUE(in_set(*eout, p)) << "trial " << trial << " e " << e;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 48000);
}

TEST(Morphology, SquareDilationAreaAndExactAxisOffsets) {
  const std::vector<Region> sq{region_of(on_grid({{0, 0}, {10, 0}, {10, 10}, {0, 10}}))};
  auto d = dilate(sq, 1, 1e-4, DiskBound::Outside);
  ASSERT_TRUE(d);
  ASSERT_EQ(d->size(), 1u);
  EXPECT_NEAR((*d)[0].area, 100 + 40 + kPi, 1e-3);
  auto e = erode(sq, 1, 1e-4, DiskBound::Inside);
  ASSERT_TRUE(e);
  ASSERT_EQ(e->size(), 1u);
  EXPECT_NEAR((*e)[0].area, 64, 1e-9);  // axis-parallel edges move by exactly r
  // A convex shape is its own closing; the closing errs outward, by at most 2 tol.
  auto c = closing(sq, 1, 1e-4);
  ASSERT_TRUE(c);
  ASSERT_EQ(c->size(), 1u);
  EXPECT_GE((*c)[0].area, 100 - 1e-9);
  EXPECT_LE((*c)[0].area, 100 + 40 * 2e-4 + kPi * 4e-8);
  // Erosion by more than half the width empties it.
  auto gone = erode(sq, 5.01, 1e-3, DiskBound::Inside);
  ASSERT_TRUE(gone);
  EXPECT_TRUE(gone->empty());
}

TEST(Morphology, SmallHolesFillAndSmallRegionsVanish) {
  std::vector<Point> hole = on_grid({{4, 4}, {4, 5}, {5, 5}, {5, 4}});
  const std::vector<Region> plate{region_of(on_grid({{0, 0}, {10, 0}, {10, 10}, {0, 10}}), {hole})};
  auto d = dilate(plate, 1, 1e-3, DiskBound::Inside);
  ASSERT_TRUE(d);
  ASSERT_EQ(d->size(), 1u);
  EXPECT_TRUE((*d)[0].holes.empty());
  auto c = closing(plate, 1, 1e-3);  // the closing fills a hole the bit cannot enter
  ASSERT_TRUE(c);
  ASSERT_EQ(c->size(), 1u);
  EXPECT_TRUE((*c)[0].holes.empty());
  EXPECT_GE((*c)[0].area, 100 - 1e-9);
  EXPECT_LE((*c)[0].area, 100 + 40 * 2e-3 + kPi * 4e-6);
  // A region the disk swallows whole has an empty erosion.
  const std::vector<Region> dot{region_of(on_grid({{0, 0}, {1, 0}, {1, 1}, {0, 1}}))};
  auto e = erode(dot, 2, 1e-3, DiskBound::Outside);
  ASSERT_TRUE(e);
  EXPECT_TRUE(e->empty());
  auto o = opening(dot, 2, 1e-3);
  ASSERT_TRUE(o);
  EXPECT_TRUE(o->empty());
}

TEST(Morphology, ClosingContainsAndOpeningIsContained) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    const auto shape = random_shape(rng, trial % 2 == 0);
    auto c = closing(shape, 1.5, 0.005);
    auto o = opening(shape, 1.0, 0.005);
    ASSERT_TRUE(c && o);
    auto missing = difference(shape, *c);  // shape \ closing must be empty
    auto extra = difference(*o, shape);    // opening \ shape must be empty
    ASSERT_TRUE(missing && extra);
    // Up to the output grid: a boundary running along the shape may sit a grid step or two off.
    EXPECT_LT(total_area(*missing), 4 * kGridQuantumMm * 200) << trial;
    EXPECT_LT(total_area(*extra), 4 * kGridQuantumMm * 200) << trial;
    EXPECT_GE(total_area(*c), total_area(shape) - 1e-9);
    EXPECT_LE(total_area(*o), total_area(shape) + 1e-9);
    // Set identities: |A \ B| + |A ∩ B| = |A|.
    auto ab = difference(*c, *o), both = intersection(*c, *o);
    ASSERT_TRUE(ab && both);
    EXPECT_NEAR(total_area(*ab) + total_area(*both), total_area(*c), 1e-6);
  }
}

TEST(Morphology, CutReturnsRemovesOutAndBackSpikes) {
  // A square with a spike out of its right side and one out of its top left corner.
  std::vector<Point> ring{{0, 0}, {10, 0}, {10, 5}, {14, 5.0001}, {10, 5.0002}, {10, 10}, {0, 10}, {-3, 10}, {0, 10.0001}};
  detail::cut_returns(ring, 0.001);
  const std::vector<Point> want{{0, 0}, {10, 0}, {10, 5}, {10, 5.0002}, {10, 10}, {0, 10}, {0, 10.0001}};
  EXPECT_EQ(ring, want);
  std::vector<Point> seam{{14, 5}, {10, 5.0002}, {10, 10}, {0, 10}, {0, 0}, {10, 0}, {10, 5}};  // the tip first
  detail::cut_returns(seam, 0.001);
  EXPECT_EQ(seam, (std::vector<Point>{{10, 5.0002}, {10, 10}, {0, 10}, {0, 0}, {10, 0}, {10, 5}}));
  // A zigzag collapses step by step: each cut brings the next out-and-back together.
  std::vector<Point> nested{{0, 0}, {5, 0}, {9, 0.0001}, {5, 0.0002}, {9, 0.0003}, {5, 0.0004}, {5, 5}};
  detail::cut_returns(nested, 0.001);
  EXPECT_EQ(nested, (std::vector<Point>{{0, 0}, {5, 0}, {5, 0.0004}, {5, 5}}));
  std::vector<Point> wide{{0, 0}, {10, 0}, {10, 10}, {0, 10}};  // nothing comes back
  detail::cut_returns(wide, 0.001);
  EXPECT_EQ(wide.size(), 4u);
}

// The checks' closing cuts the spikes of its second step (detail::cut_returns): the result
// may differ from the uncut one only by slivers thinner than the grow polygon, which no depth
// measurement can tell apart (docs/machining.md, "Spikes of the second step").
TEST(Morphology, CutSpikesChangeTheClosingOnlyBySlivers) {
  std::mt19937_64 rng(29);
  std::size_t cut = 0, kept = 0;
  for (int trial = 0; trial < 12; ++trial) {
    auto shape = random_shape(rng, trial % 2 == 1, trial >= 8);
    if (trial % 3 == 2) {  // a flattened curve too: many small convex turns
      std::vector<Point> blob;
      for (int i = 0; i < 400; ++i) {
        const double a = 2 * kPi * i / 400;
        blob.push_back({20 + (6 + 1.5 * std::cos(5 * a)) * std::cos(a), (6 + 1.5 * std::cos(5 * a)) * std::sin(a)});
      }
      shape.push_back(region_of(on_grid(blob)));
    }
    // The regions of `cycles` against those with cycles [from, to) cut: parts of either one
    // outside the other are thinner than eps.
    auto only_slivers = [&](const std::vector<std::vector<Point>>& cycles, std::size_t from, std::size_t to, double eps) {
      auto spiked = cycles;
      for (std::size_t k = from; k < to; ++k) {
        kept += spiked[k].size();
        detail::cut_returns(spiked[k], eps);
        cut += spiked[k].size();
      }
      auto a = detail::positive_regions(cycles), b = detail::positive_regions(spiked);
      ASSERT_TRUE(a && b);
      auto ab = difference(*a, *b), ba = difference(*b, *a);
      ASSERT_TRUE(ab && ba);
      for (const auto* diff : {&*ab, &*ba})
        for (const Region& r : *diff) EXPECT_LE(largest_inscribed_circle(r, 1e-6).radius, eps + 4 * kGridQuantumMm) << trial;
    };
    // The closing's second step: erosion cycles of the first step's dilation (cut), then C ⊕ grow.
    const detail::MatchedDisks disks(1.5875, 0.002);
    auto D = detail::closing_first_step(shape, disks);
    ASSERT_TRUE(D);
    std::vector<std::vector<Point>> closing;
    detail::add_erosion_cycles(*D, disks.inner, closing);
    const std::size_t erosion_cycles = closing.size();
    detail::add_dilation_cycles(shape, disks.grow, true, closing);
    only_slivers(closing, 0, erosion_cycles, disks.grow_radius);
    // The opening's mirror image (the fragile check): C ⊖ grow minus the dilation of the first
    // step's erosion (cut), whose cycles go out and back along concave stretches.
    const detail::MatchedDisks half(0.5, 0.002);
    auto E = detail::opening_first_step(shape, half);
    ASSERT_TRUE(E);
    std::vector<std::vector<Point>> opening;
    detail::add_erosion_cycles(shape, half.grow, opening);
    const std::size_t first = opening.size();
    detail::add_dilation_cycles(*E, half.inner, true, opening);
    only_slivers(opening, first, opening.size(), half.grow_radius);
  }
  EXPECT_LT(cut, kept * 3 / 4);  // the spikes were there, and were cut
}

// The best disk of radius r about x: max over centres c of min(clearance(c) - r, r - |c - x|),
// by branch and bound (both terms are 1-Lipschitz in c), to `precision`. For the closing the
// clearance is the distance to the shape (a disk there is free and covers x: x is milled);
// for the opening it is the depth inside (a disk there lies inside and covers x).
template <class F>
double best_disk(Point x, double r, double precision, F&& clearance) {
  struct Cell {
    Point c;
    double h, v, bound;
  };
  auto make = [&](Point c, double h) {
    const double v = std::min(clearance(c) - r, r - distance(c, x));
    return Cell{c, h, v, v + h * 1.4142135623730951};
  };
  auto less = [](const Cell& a, const Cell& b) { return a.bound < b.bound; };
  std::priority_queue<Cell, std::vector<Cell>, decltype(less)> todo(less);
  todo.push(make(x, r));
  double best = -INFINITY;
  for (int budget = 200000; !todo.empty() && budget > 0; --budget) {
    const Cell c = todo.top();
    todo.pop();
    best = std::max(best, c.v);
    if (c.bound - best <= precision) break;
    for (int dx = -1; dx <= 1; dx += 2)
      for (int dy = -1; dy <= 1; dy += 2) todo.push(make({c.c.x + dx * c.h / 2, c.c.y + dy * c.h / 2}, c.h / 2));
  }
  return best;
}

// The closing and opening measured against the round tool itself, point by point: a point the
// closing leaves out is milled by some free disk of radius r (the closing contains the true
// closing), and a point it keeps is milled by no disk that clears the shape by more than 2 tol;
// dually for the opening. 6 shapes x 400 points, both operations.
TEST(Morphology, ClosingAndOpeningAgreeWithTheRoundTool) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> coord(-13, 13);
  const double r = 1.5, tol = 0.01, slack = 1e-4;
  int outside = 0, inside = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const auto shape = random_shape(rng, trial % 2 == 1);
    auto c = closing(shape, r, tol);
    auto o = opening(shape, r, tol);
    ASSERT_TRUE(c && o);
    for (int k = 0; k < 400; ++k) {
      const Point p{coord(rng), coord(rng)};
      const double d = set_distance(shape, p);
      if (d > 0 && d < r) {  // outside the shape, within reach of the closing
        const double b = best_disk(p, r, 1e-5, [&](Point q) { return set_distance(shape, q); });
        if (in_set(*c, p)) {
          EXPECT_LE(b, 2 * tol + slack) << "trial " << trial;
        } else {
          EXPECT_GE(b, -slack) << "trial " << trial;
        }
        ++outside;
      }
      const double e = depth_in(shape, p);
      if (e > 0 && e < r) {  // inside, where the opening can differ
        const double b = best_disk(p, r, 1e-5, [&](Point q) { return depth_in(shape, q); });
        if (in_set(*o, p)) {
          EXPECT_GE(b, -slack) << "trial " << trial;
        } else {
          EXPECT_LE(b, 2 * tol + slack) << "trial " << trial;
        }
        ++inside;
      }
    }
  }
  EXPECT_GT(outside, 100);
  EXPECT_GT(inside, 100);
}

// The closing of a convex polygon is the polygon, and the opening of the material around a
// convex hole is that material: the results may differ from them by the polygons' strip (within
// 2 tol), never by the second step's spikes — out and back along a disk edge, thinner than the
// grid or than tol, which random point samples (the test above) cannot hit and which until
// 2026-12-25 stood up to 0.16 mm out of the closing of 165 of 300 random convex polygons (on a
// ring, or as a needle region of their own). Every vertex is checked.
TEST(Morphology, ClosingAndOpeningOfConvexShapesHaveNoSpikes) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> u(0, 1);
  int bad_closing = 0, bad_opening = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double a = 0.2 + 3 * u(rng), b = 0.2 + 3 * u(rng), turn = 2 * kPi * u(rng);
    const Point c{200 * u(rng) - 100, 200 * u(rng) - 100};
    std::vector<double> angle(3 + static_cast<int>(200 * u(rng)));
    for (double& t : angle) t = 2 * kPi * u(rng);
    std::sort(angle.begin(), angle.end());
    std::vector<Point> ring;
    for (const double t : angle) {
      const double x = a * std::cos(t), y = b * std::sin(t);
      ring.push_back({c.x + x * std::cos(turn) - y * std::sin(turn), c.y + x * std::sin(turn) + y * std::cos(turn)});
    }
    ring = on_grid(ring);
    ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
    if (ring.size() < 3 || !(ring_area(ring) > 1e-6)) continue;
    const double r = 0.1 + 2 * u(rng), tol = 0.002, slack = 2 * tol + 4 * kGridQuantumMm;
    const Region convex = region_of(ring);
    auto k = closing({convex}, r, tol);
    ASSERT_TRUE(k);
    bool spiked = false;
    for (const Region& g : *k)
      for (const Point& p : g.outer) spiked |= !contains(convex, p) && distance_to_boundary(convex, p) > slack;
    bad_closing += spiked;
    // The material around it: a square 20 mm on a side with the polygon as a hole.
    std::vector<Point> hole(ring.rbegin(), ring.rend());
    const Region around = region_of(on_grid({{c.x - 10, c.y - 10}, {c.x + 10, c.y - 10}, {c.x + 10, c.y + 10}, {c.x - 10, c.y + 10}}), {hole});
    auto o = opening({around}, r, tol);
    ASSERT_TRUE(o);
    spiked = false;
    for (const Region& g : *o)
      for (const auto& h : g.holes)
        for (const Point& p : h) spiked |= contains(convex, p) && distance_to_boundary(convex, p) > slack;
    bad_opening += spiked;
  }
  EXPECT_EQ(bad_closing, 0);
  EXPECT_EQ(bad_opening, 0);
}

TEST(Morphology, LargestInscribedCircle) {
  const Region slot = region_of(on_grid({{0, 0}, {10, 0}, {10, 2}, {0, 2}}));
  const auto ic = largest_inscribed_circle(slot, 1e-5);
  EXPECT_NEAR(ic.radius, 1, 2e-5);
  EXPECT_NEAR(ic.centre.y, 1, 1e-3);
  // With a hole the circle avoids it.
  std::vector<Point> hole = on_grid({{4, 4}, {4, 6}, {6, 6}, {6, 4}});
  const Region ring = region_of(on_grid({{0, 0}, {10, 0}, {10, 10}, {0, 10}}), {hole});
  const auto ic2 = largest_inscribed_circle(ring, 1e-5);
  EXPECT_FALSE(contains(Region{hole, {}, 4}, ic2.centre));
  EXPECT_NEAR(ic2.radius, distance_to_boundary(ring, ic2.centre), 1e-12);
  EXPECT_GT(ic2.radius, 2.0);
}

TEST(Morphology, RejectsBadRadius) {
  const std::vector<Region> sq{region_of({{0, 0}, {1, 0}, {1, 1}, {0, 1}})};
  EXPECT_FALSE(dilate(sq, 0, 0.01, DiskBound::Inside));
  EXPECT_FALSE(erode(sq, NAN, 0.01, DiskBound::Inside));
  EXPECT_FALSE(closing(sq, 1, 0));
  EXPECT_FALSE(opening(sq, INFINITY, 0.01));
}

}  // namespace
}  // namespace kerf
