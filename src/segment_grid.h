// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Uniform grid over segments in double coordinates, for "what is near here" queries in the
// inference and measurement code (snapping, offset validation). Private to src/.

#include <kerf/geometry.h>

#include <cmath>
#include <cstdint>
#include <algorithm>
#include <vector>

#include "large_alloc.h"

namespace kerf::detail {

/// `Seg` is any type with `Point a, b`. Segments are registered in every cell they meet (see
/// segment_cells), at one of a few levels of cell size.
/// Layout: each cell's run of segment indices (in index order) stored contiguously, so a query
/// reads contiguous memory (a node-based hash map of vectors cost more than the distance tests
/// it served). Where a level's segments' cells span a rectangle of at most a few cells per
/// segment, the runs are found by a dense table over that rectangle (built by counting, no
/// sorting); otherwise by an open-addressing table from each occupied cell to its run.
/// Cells are `cell` wide, or 1/64 of the segments' mean length where that is larger, so the
/// entries stay below about 90 per segment: a drawing metres across has chords of centimetres,
/// and cells far smaller than its segments would register each in thousands of cells. Not
/// wider: the caller knows its queries, and with cells of the mean length a drawing of long
/// crossing strokes 100 mm across was four cells, every query a scan of a quarter of all
/// segments (20,000 random lines took 44 s to snap).
/// Levels: a segment longer than kLevelReach cells of the finest level goes to the first level
/// (cells kLevelRatio times wider each) where it spans at most kLevelReach cells, so no segment
/// registers in more than ~3 kLevelReach cells: a frame 290 m long among 20 mm chords, at 0.5 mm
/// cells, made 7 M entries at one level. A query visits every level that holds segments.
template <class Seg>
class SegmentGrid {
 public:
  static constexpr double kLevelReach = 64, kLevelRatio = 16;
  static constexpr int kMaxLevels = 16;

  SegmentGrid(LargeVector<Seg> segs, double cell) : segs_(std::move(segs)), own_{LargeVector<std::uint32_t>(segs_.size(), 0), 0} {
    if (segs_.empty()) return;
    double total = 0;
    for (const Seg& s : segs_) total += distance(s.a, s.b);
    const double fine = std::max(cell, total / (64 * static_cast<double>(segs_.size())));
    std::vector<LargeVector<std::uint32_t>> members(1);
    for (std::uint32_t i = 0; i < segs_.size(); ++i) {
      const double extent = std::max(std::abs(segs_[i].b.x - segs_[i].a.x), std::abs(segs_[i].b.y - segs_[i].a.y));
      std::size_t k = 0;
      for (double c = fine; extent > kLevelReach * c && k + 1 < kMaxLevels; c *= kLevelRatio) ++k;
      if (k >= members.size()) members.resize(k + 1);
      members[k].push_back(i);
    }
    double c = fine;
    for (auto& m : members) {
      if (!m.empty()) levels_.push_back(build_level(c, m));
      c *= kLevelRatio;
    }
  }
  const LargeVector<Seg>& segs() const { return segs_; }

  /// What `near` remembers to report a segment once per query: one per thread when several
  /// threads query one grid (the grid's own serves the overload without it).
  struct Visits {
    LargeVector<std::uint32_t> stamp;
    std::uint32_t query = 0;
  };
  Visits visits() const { return {LargeVector<std::uint32_t>(segs_.size(), 0), 0}; }

  /// Calls f(index) once for every segment whose cells meet ab ⊕ [-r, r]² (the segment grown by
  /// r in x and y): every segment within distance r of ab, and perhaps some near it. Cost: per
  /// level, the cells along ab (about (|ab| / cell + 1)(2r / cell + 3)), not those of its
  /// bounding box, which for a long slanted query were millions. Not safe to call from several
  /// threads at once; the overload taking Visits is, with one Visits per thread.
  template <class F>
  void near(Point a, Point b, double r, F&& f) const {
    near(a, b, r, f, own_);
  }
  template <class F>
  void near(Point a, Point b, double r, F&& f, Visits& seen) const {
    if (segs_.empty()) return;
    ++seen.query;
    for (const Level& lv : levels_) {
      auto run = [&](std::uint32_t begin, std::uint32_t end) {
        for (std::uint32_t j = begin; j < end; ++j) {
          const std::uint32_t i = lv.items[j];
          if (seen.stamp[i] != seen.query) seen.stamp[i] = seen.query, f(i);
        }
      };
      // The query box in cells, as doubles: a far query box must not overflow the cell index.
      const double fx0 = std::floor((std::min(a.x, b.x) - r) / lv.cell), fx1 = std::floor((std::max(a.x, b.x) + r) / lv.cell);
      const double fy0 = std::floor((std::min(a.y, b.y) - r) / lv.cell), fy1 = std::floor((std::max(a.y, b.y) + r) / lv.cell);
      if (lv.dense) {
        // Cells outside the table's rectangle hold nothing.
        if (!(fx1 >= static_cast<double>(lv.x0) && fx0 <= static_cast<double>(lv.x1) && fy1 >= static_cast<double>(lv.y0) &&
              fy0 <= static_cast<double>(lv.y1)))
          continue;
        cells_near(lv.cell, a, b, r, {lv.x0, lv.y0, lv.x1, lv.y1}, [&](std::int64_t x, std::int64_t y) {
          const std::size_t c = static_cast<std::size_t>((x - lv.x0) * lv.height + (y - lv.y0));
          run(lv.start[c], lv.start[c + 1]);
        });
        continue;
      }
      // A query box of more cells than the level has occupied ones (a nearest-distance search
      // far from every segment grows its radius to metres over millimetre cells: millions of
      // empty cells to look up) scans the occupied cells instead.
      if (lv.keys_decode && (fx1 - fx0 + 1) * (fy1 - fy0 + 1) > 2.0 * static_cast<double>(lv.occupied)) {
        for (const Slot& sl : lv.table) {
          if (sl.end == 0) continue;
          const auto x = static_cast<double>(static_cast<std::int32_t>(sl.key >> 32)), y = static_cast<double>(static_cast<std::int32_t>(sl.key & 0xffffffffu));
          if (x >= fx0 && x <= fx1 && y >= fy0 && y <= fy1) run(sl.begin, sl.end);
        }
        continue;
      }
      cells_near(lv.cell, a, b, r, kAnywhere, [&](std::int64_t x, std::int64_t y) {
        const std::uint64_t k = key(x, y);
        for (std::size_t h = hash(k) & lv.mask; lv.table[h].end != 0; h = (h + 1) & lv.mask) {
          if (lv.table[h].key != k) continue;
          run(lv.table[h].begin, lv.table[h].end);
          return;
        }
      });
    }
  }

  /// Levels holding segments, and entries in all (for tests and cost checks).
  std::size_t levels() const { return levels_.size(); }
  std::size_t entries() const {
    std::size_t n = 0;
    for (const Level& lv : levels_) n += lv.items.size();
    return n;
  }

 private:
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t begin = 0, end = 0;  // end == 0: empty (every run has at least one item)
  };
  struct Level {
    double cell = 1;
    LargeVector<std::uint32_t> items;
    // Dense: cell (x, y) of the rectangle [x0, x1] x [y0, y1] holds items[start[c], start[c + 1]).
    bool dense = false;
    std::int64_t x0 = 0, y0 = 0, x1 = -1, y1 = -1, height = 0;
    LargeVector<std::uint32_t> start;
    // Hashed: occupied cells only.
    LargeVector<Slot> table;
    std::size_t mask = 0, occupied = 0;
    bool keys_decode = false;  // every cell index fits 32 bits, so a key gives back its cell
  };
  struct CellRect {
    std::int64_t x0, y0, x1, y1;
  };
  static constexpr CellRect kAnywhere{INT64_MIN, INT64_MIN, INT64_MAX, INT64_MAX};
  static std::size_t hash(std::uint64_t k) { return static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> 20); }
  static std::int64_t cell_of(double cell, double v) { return static_cast<std::int64_t>(std::floor(v / cell)); }
  static std::uint64_t key(std::int64_t x, std::int64_t y) {
    return (static_cast<std::uint64_t>(x) << 32) ^ (static_cast<std::uint64_t>(y) & 0xffffffffu);
  }

  Level build_level(double cell, const LargeVector<std::uint32_t>& members) const {
    Level lv;
    lv.cell = cell;
    std::int64_t x0 = INT64_MAX, y0 = INT64_MAX, x1 = INT64_MIN, y1 = INT64_MIN;
    for (std::uint32_t i : members) {
      const Seg& s = segs_[i];
      x0 = std::min(x0, cell_of(cell, std::min(s.a.x, s.b.x))), x1 = std::max(x1, cell_of(cell, std::max(s.a.x, s.b.x)));
      y0 = std::min(y0, cell_of(cell, std::min(s.a.y, s.b.y))), y1 = std::max(y1, cell_of(cell, std::max(s.a.y, s.b.y)));
    }
    const double span = (static_cast<double>(x1) - static_cast<double>(x0) + 1) * (static_cast<double>(y1) - static_cast<double>(y0) + 1);
    lv.keys_decode = x0 >= INT32_MIN && x1 <= INT32_MAX && y0 >= INT32_MIN && y1 <= INT32_MAX;
    if (span <= 4.0 * static_cast<double>(members.size()) + 64) build_dense(lv, x0, y0, x1, y1, members);
    else build_hashed(lv, members);
    return lv;
  }

  void build_dense(Level& lv, std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1,
                   const LargeVector<std::uint32_t>& members) const {
    lv.dense = true;
    lv.x0 = x0, lv.y0 = y0, lv.x1 = x1, lv.y1 = y1, lv.height = y1 - y0 + 1;
    const auto ncells = static_cast<std::size_t>((x1 - x0 + 1) * lv.height);
    lv.start.assign(ncells + 1, 0);
    auto each_cell = [&](const Seg& s, auto&& f) {
      segment_cells(lv.cell, s, [&](std::int64_t x, std::int64_t y) { f(static_cast<std::size_t>((x - lv.x0) * lv.height + (y - lv.y0))); });
    };
    for (std::uint32_t i : members) each_cell(segs_[i], [&](std::size_t c) { ++lv.start[c + 1]; });
    for (std::size_t c = 0; c < ncells; ++c) lv.start[c + 1] += lv.start[c];
    lv.items.resize(lv.start[ncells]);
    LargeVector<std::uint32_t> fill(lv.start.begin(), lv.start.end() - 1);
    for (std::uint32_t i : members) each_cell(segs_[i], [&](std::size_t c) { lv.items[fill[c]++] = i; });
  }

  void build_hashed(Level& lv, const LargeVector<std::uint32_t>& members) const {
    LargeVector<std::pair<std::uint64_t, std::uint32_t>> pairs;
    pairs.reserve(members.size() * 2);
    for (std::uint32_t i : members)
      segment_cells(lv.cell, segs_[i], [&](std::int64_t x, std::int64_t y) { pairs.push_back({key(x, y), i}); });
    std::sort(pairs.begin(), pairs.end());
    lv.items.resize(pairs.size());
    std::size_t occupied = 0;
    for (std::size_t j = 0; j < pairs.size(); ++j) {
      lv.items[j] = pairs[j].second;
      occupied += j == 0 || pairs[j].first != pairs[j - 1].first;
    }
    std::size_t size = 16;
    while (size < 2 * occupied) size *= 2;
    lv.mask = size - 1;
    lv.occupied = occupied;
    lv.table.assign(size, Slot{});
    for (std::size_t j = 0; j < pairs.size();) {
      std::size_t e = j;
      while (e < pairs.size() && pairs[e].first == pairs[j].first) ++e;
      std::size_t h = hash(pairs[j].first) & lv.mask;
      while (lv.table[h].end != 0) h = (h + 1) & lv.mask;
      lv.table[h] = {pairs[j].first, static_cast<std::uint32_t>(j), static_cast<std::uint32_t>(e)};
      j = e;
    }
  }

  // f(cx, cy) for every cell segment s is registered in: the cells it meets, with the margin
  // cells_near gives against rounding (its query with r = 0).
  template <class F>
  static void segment_cells(double cell, const Seg& s, F&& f) {
    cells_near(cell, s.a, s.b, 0, kAnywhere, f);
  }

  // f(cx, cy) for every cell within `lim` that meets ab ⊕ [-r, r]²: the cells of its box where
  // that spans at most 3 cells in x or in y; otherwise column by column (or row by row) along
  // the segment's longer extent, each column's cells from the lowest to the highest point of ab
  // within r of the column (in u), widened by r and one more cell either side for rounding.
  template <class F>
  static void cells_near(double cell, Point a, Point b, double r, CellRect lim, F&& f) {
    const double xa = std::min(a.x, b.x) - r, xb = std::max(a.x, b.x) + r, ya = std::min(a.y, b.y) - r, yb = std::max(a.y, b.y) + r;
    const std::int64_t cx0 = std::max(lim.x0, cell_of(cell, xa)), cx1 = std::min(lim.x1, cell_of(cell, xb));
    const std::int64_t cy0 = std::max(lim.y0, cell_of(cell, ya)), cy1 = std::min(lim.y1, cell_of(cell, yb));
    if (cx0 > cx1 || cy0 > cy1) return;
    if (cx1 - cx0 < 3 || cy1 - cy0 < 3) {
      for (std::int64_t x = cx0; x <= cx1; ++x)
        for (std::int64_t y = cy0; y <= cy1; ++y) f(x, y);
      return;
    }
    const bool by_column = std::abs(b.x - a.x) >= std::abs(b.y - a.y);
    auto u = [&](Point pt) { return by_column ? pt.x : pt.y; };
    auto v = [&](Point pt) { return by_column ? pt.y : pt.x; };
    const Point p = u(a) <= u(b) ? a : b, q = u(a) <= u(b) ? b : a;
    const double du = u(q) - u(p);
    const double slope = du > 0 ? (v(q) - v(p)) / du : 0;  // |slope| <= 1: u is the longer extent
    const std::int64_t c0 = by_column ? cx0 : cy0, c1 = by_column ? cx1 : cy1;
    const std::int64_t lo_lim = by_column ? cy0 : cx0, hi_lim = by_column ? cy1 : cx1;
    for (std::int64_t c = c0; c <= c1; ++c) {
      // The part of ab whose u lies within r of column c's u range.
      double lo = std::max(u(p), static_cast<double>(c) * cell - r), hi = std::min(u(q), static_cast<double>(c + 1) * cell + r);
      if (lo > hi) lo = hi = std::clamp(lo, u(p), u(q));  // rounding at the ends
      const double v0 = du > 0 ? v(p) + (lo - u(p)) * slope : std::min(v(p), v(q));
      const double v1 = du > 0 ? v(p) + (hi - u(p)) * slope : std::max(v(p), v(q));
      const std::int64_t r0 = std::max(lo_lim, cell_of(cell, std::min(v0, v1) - r) - 1);
      const std::int64_t r1 = std::min(hi_lim, cell_of(cell, std::max(v0, v1) + r) + 1);
      for (std::int64_t rr = r0; rr <= r1; ++rr) by_column ? f(c, rr) : f(rr, c);
    }
  }

  LargeVector<Seg> segs_;
  std::vector<Level> levels_;  // finest first; only levels that hold segments
  mutable Visits own_;
};

}  // namespace kerf::detail
