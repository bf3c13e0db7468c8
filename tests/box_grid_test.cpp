// SPDX-License-Identifier: GPL-3.0-or-later
// The planar map's broad phase (src/box_grid.h) against brute force on boxes of wildly
// different sizes: every overlapping pair exactly once, every containing box, every overlapping
// box, and at most kSpan² registered cells per box however large the box is against the cells.

#include "box_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <utility>

namespace kerf::detail {
namespace {

struct Case {
  std::vector<std::pair<IPoint, IPoint>> segs;
};

// Segments of log-uniform length from 1 grid step to 2^34 (16 mm to 16 km at kerf's grid),
// most short, some very long and slanted; plus repeats and axis-parallel ones.
Case random_case(unsigned seed, std::size_t n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  Case c;
  for (std::size_t i = 0; i < n; ++i) {
    const double len = std::exp2(uni(rng) < 0.9 ? 12 * uni(rng) : 34 * uni(rng));
    const double th = 2 * 3.141592653589793 * uni(rng);
    const IPoint a{static_cast<std::int64_t>((uni(rng) - 0.5) * 1e6), static_cast<std::int64_t>((uni(rng) - 0.5) * 1e6)};
    IPoint b{a.x + static_cast<std::int64_t>(len * std::cos(th)), a.y + static_cast<std::int64_t>(len * std::sin(th))};
    if (i % 17 == 0) b.y = a.y;                      // horizontal
    if (i % 23 == 0 && i > 0) b = c.segs.back().second;  // shares an end point
    c.segs.push_back({a, b});
  }
  return c;
}

TEST(BoxGrid, PairsContainingAndOverlappingMatchBruteForce) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const Case c = random_case(seed, 1500);
    const std::size_t n = c.segs.size();
    auto seg = [&](std::uint32_t i) { return c.segs[i]; };
    for (std::int64_t cell : {std::int64_t{16}, std::int64_t{4096}, std::int64_t{1} << 20}) {
      const BoxGrid g(n, cell, 1, seg);
      // Registered cells stay within kSpan² per box (without levels, one box 2^34 long and
      // slanted would take (2^34 / cell)² cells).
      EXPECT_LE(g.entries(), static_cast<std::size_t>(BoxGrid::kSpan * BoxGrid::kSpan) * n);
      EXPECT_GT(g.levels(), 1u);
      std::set<std::pair<std::uint32_t, std::uint32_t>> expected, got;
      for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t j = i + 1; j < n; ++j)
          if (g.box(i).overlaps(g.box(j))) expected.insert({i, j});
      std::size_t calls = 0;
      g.pairs([&](std::uint32_t i, std::uint32_t j) {
        ASSERT_LT(i, j);
        got.insert({i, j});
        ++calls;
      });
      EXPECT_EQ(calls, got.size()) << "a pair reported twice";
      EXPECT_EQ(got, expected) << "seed " << seed << " cell " << cell;

      std::mt19937_64 rng(seed + 100);
      std::uniform_int_distribution<std::int64_t> coord(-700000, 700000);
      for (int q = 0; q < 200; ++q) {
        const IPoint p{coord(rng), coord(rng)};
        std::set<std::uint32_t> want, have;
        for (std::uint32_t i = 0; i < n; ++i)
          if (g.box(i).contains(p)) want.insert(i);
        g.containing(p, [&](std::uint32_t i) { have.insert(i); });
        EXPECT_EQ(have, want);
        const std::int64_t r = std::int64_t{1} << (q % 30);
        const IBox b{p.x - r, p.y - r, p.x + r, p.y + 2 * r};
        want.clear(), have.clear();
        for (std::uint32_t i = 0; i < n; ++i)
          if (g.box(i).overlaps(b)) want.insert(i);
        g.overlapping(b, [&](std::uint32_t i) { have.insert(i); });
        EXPECT_EQ(have, want);
      }
    }
  }
}

}  // namespace
}  // namespace kerf::detail
