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
/// segment_cells).
/// Layout: each cell's run of segment indices (in index order) stored contiguously, so a query
/// reads contiguous memory (a node-based hash map of vectors cost more than the distance tests
/// it served). Where the segments' cells span a rectangle of at most a few cells per segment,
/// the runs are found by a dense table over that rectangle (built by counting, no sorting);
/// otherwise by an open-addressing table from each occupied cell to its run.
/// Cells are `cell` wide, or 1/64 of the segments' mean length where that is larger, so the
/// entries stay below about 90 per segment: a drawing metres across has chords of centimetres,
/// and cells far smaller than its segments would register each in thousands of cells. Not
/// wider: the caller knows its queries, and with cells of the mean length a drawing of long
/// crossing strokes 100 mm across was four cells, every query a scan of a quarter of all
/// segments (20,000 random lines took 44 s to snap).
template <class Seg>
class SegmentGrid {
 public:
  SegmentGrid(LargeVector<Seg> segs, double cell) : segs_(std::move(segs)), cell_(cell), own_{LargeVector<std::uint32_t>(segs_.size(), 0), 0} {
    if (segs_.empty()) return;
    double total = 0;
    for (const Seg& s : segs_) total += distance(s.a, s.b);
    cell_ = std::max(cell_, total / (64 * static_cast<double>(segs_.size())));
    std::int64_t x0 = INT64_MAX, y0 = INT64_MAX, x1 = INT64_MIN, y1 = INT64_MIN;
    for (const Seg& s : segs_) {
      x0 = std::min(x0, cell_of(std::min(s.a.x, s.b.x))), x1 = std::max(x1, cell_of(std::max(s.a.x, s.b.x)));
      y0 = std::min(y0, cell_of(std::min(s.a.y, s.b.y))), y1 = std::max(y1, cell_of(std::max(s.a.y, s.b.y)));
    }
    const double span = (static_cast<double>(x1) - static_cast<double>(x0) + 1) * (static_cast<double>(y1) - static_cast<double>(y0) + 1);
    if (span <= 4.0 * static_cast<double>(segs_.size()) + 64) {
      build_dense(x0, y0, x1, y1);
    } else {
      build_hashed();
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
  /// r in x and y): every segment within distance r of ab, and perhaps some near it. Cost: the
  /// cells along ab (about (|ab| / cell + 1)(2r / cell + 3)), not those of its bounding box,
  /// which for a long slanted query were millions. Not safe to call from several threads at
  /// once; the overload taking Visits is, with one Visits per thread.
  template <class F>
  void near(Point a, Point b, double r, F&& f) const {
    near(a, b, r, f, own_);
  }
  template <class F>
  void near(Point a, Point b, double r, F&& f, Visits& seen) const {
    if (segs_.empty()) return;
    ++seen.query;
    auto run = [&](std::uint32_t begin, std::uint32_t end) {
      for (std::uint32_t j = begin; j < end; ++j) {
        const std::uint32_t i = items_[j];
        if (seen.stamp[i] != seen.query) seen.stamp[i] = seen.query, f(i);
      }
    };
    const double qx0 = std::min(a.x, b.x) - r, qy0 = std::min(a.y, b.y) - r, qx1 = std::max(a.x, b.x) + r, qy1 = std::max(a.y, b.y) + r;
    if (dense_) {
      // Cells outside the table's rectangle hold nothing. (Compared as doubles: a far query box
      // must not overflow the cell index.)
      const double fx0 = std::floor(qx0 / cell_), fx1 = std::floor(qx1 / cell_), fy0 = std::floor(qy0 / cell_), fy1 = std::floor(qy1 / cell_);
      if (!(fx1 >= static_cast<double>(x0_) && fx0 <= static_cast<double>(x1_) && fy1 >= static_cast<double>(y0_) && fy0 <= static_cast<double>(y1_))) return;
      cells_near(a, b, r, {x0_, y0_, x1_, y1_}, [&](std::int64_t x, std::int64_t y) {
        const std::size_t c = static_cast<std::size_t>((x - x0_) * height_ + (y - y0_));
        run(start_[c], start_[c + 1]);
      });
      return;
    }
    cells_near(a, b, r, {INT64_MIN, INT64_MIN, INT64_MAX, INT64_MAX}, [&](std::int64_t x, std::int64_t y) {
      const std::uint64_t k = key(x, y);
      for (std::size_t h = hash(k) & mask_; table_[h].end != 0; h = (h + 1) & mask_) {
        if (table_[h].key != k) continue;
        run(table_[h].begin, table_[h].end);
        return;
      }
    });
  }

 private:
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t begin = 0, end = 0;  // end == 0: empty (every run has at least one item)
  };
  static std::size_t hash(std::uint64_t k) { return static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> 20); }
  std::int64_t cell_of(double v) const { return static_cast<std::int64_t>(std::floor(v / cell_)); }

  void build_dense(std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1) {
    dense_ = true;
    x0_ = x0, y0_ = y0, x1_ = x1, y1_ = y1, height_ = y1 - y0 + 1;
    const auto ncells = static_cast<std::size_t>((x1 - x0 + 1) * height_);
    start_.assign(ncells + 1, 0);
    auto each_cell = [&](const Seg& s, auto&& f) {
      segment_cells(s, [&](std::int64_t x, std::int64_t y) { f(static_cast<std::size_t>((x - x0_) * height_ + (y - y0_))); });
    };
    for (const Seg& s : segs_) each_cell(s, [&](std::size_t c) { ++start_[c + 1]; });
    for (std::size_t c = 0; c < ncells; ++c) start_[c + 1] += start_[c];
    items_.resize(start_[ncells]);
    LargeVector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::uint32_t i = 0; i < segs_.size(); ++i) each_cell(segs_[i], [&](std::size_t c) { items_[fill[c]++] = i; });
  }

  void build_hashed() {
    LargeVector<std::pair<std::uint64_t, std::uint32_t>> pairs;
    pairs.reserve(segs_.size() * 2);
    for (std::uint32_t i = 0; i < segs_.size(); ++i)
      segment_cells(segs_[i], [&](std::int64_t x, std::int64_t y) { pairs.push_back({key(x, y), i}); });
    std::sort(pairs.begin(), pairs.end());
    items_.resize(pairs.size());
    std::size_t occupied = 0;
    for (std::size_t j = 0; j < pairs.size(); ++j) {
      items_[j] = pairs[j].second;
      occupied += j == 0 || pairs[j].first != pairs[j - 1].first;
    }
    std::size_t size = 16;
    while (size < 2 * occupied) size *= 2;
    mask_ = size - 1;
    table_.assign(size, Slot{});
    for (std::size_t j = 0; j < pairs.size();) {
      std::size_t e = j;
      while (e < pairs.size() && pairs[e].first == pairs[j].first) ++e;
      std::size_t h = hash(pairs[j].first) & mask_;
      while (table_[h].end != 0) h = (h + 1) & mask_;
      table_[h] = {pairs[j].first, static_cast<std::uint32_t>(j), static_cast<std::uint32_t>(e)};
      j = e;
    }
  }

  static std::uint64_t key(std::int64_t x, std::int64_t y) {
    return (static_cast<std::uint64_t>(x) << 32) ^ (static_cast<std::uint64_t>(y) & 0xffffffffu);
  }
  // f(cx, cy) for every cell the box [x0, x1] x [y0, y1] meets.
  template <class F>
  void cells(double x0, double y0, double x1, double y1, F&& f) const {
    const std::int64_t cx0 = cell_of(x0), cx1 = cell_of(x1), cy0 = cell_of(y0), cy1 = cell_of(y1);
    for (std::int64_t x = cx0; x <= cx1; ++x)
      for (std::int64_t y = cy0; y <= cy1; ++y) f(x, y);
  }
  // f(cx, cy) for every cell segment s is registered in: those its box meets, or for a long
  // slanted segment (whose box would span many more cells than the segment crosses) the cells
  // along it, column by column (or row by row) over its longer extent, each with one more cell
  // on either side so that rounding cannot lose a cell it passes through. Either way every cell
  // the segment meets is included, which is all `near` needs.
  template <class F>
  void segment_cells(const Seg& s, F&& f) const {
    const double xa = std::min(s.a.x, s.b.x), xb = std::max(s.a.x, s.b.x), ya = std::min(s.a.y, s.b.y), yb = std::max(s.a.y, s.b.y);
    const std::int64_t cx0 = cell_of(xa), cx1 = cell_of(xb), cy0 = cell_of(ya), cy1 = cell_of(yb);
    const std::int64_t w = cx1 - cx0 + 1, h = cy1 - cy0 + 1;
    if (w <= 3 || h <= 3) {
      cells(xa, ya, xb, yb, f);
      return;
    }
    const bool by_column = w >= h;
    // Along the major axis u from p to q; v is the other coordinate.
    auto u = [&](Point pt) { return by_column ? pt.x : pt.y; };
    auto v = [&](Point pt) { return by_column ? pt.y : pt.x; };
    const Point p = u(s.a) <= u(s.b) ? s.a : s.b, q = u(s.a) <= u(s.b) ? s.b : s.a;
    const double slope = (v(q) - v(p)) / (u(q) - u(p));  // u(q) > u(p): the extent spans > 3 cells
    const std::int64_t c0 = by_column ? cx0 : cy0, c1 = by_column ? cx1 : cy1;
    const std::int64_t lo_lim = by_column ? cy0 : cx0, hi_lim = by_column ? cy1 : cx1;
    for (std::int64_t c = c0; c <= c1; ++c) {
      const double lo = std::max(u(p), static_cast<double>(c) * cell_), hi = std::min(u(q), static_cast<double>(c + 1) * cell_);
      const double v0 = v(p) + (lo - u(p)) * slope, v1 = v(p) + (hi - u(p)) * slope;
      const std::int64_t r0 = std::max(lo_lim, cell_of(std::min(v0, v1)) - 1), r1 = std::min(hi_lim, cell_of(std::max(v0, v1)) + 1);
      for (std::int64_t r = r0; r <= r1; ++r) by_column ? f(c, r) : f(r, c);
    }
  }

  struct CellRect {
    std::int64_t x0, y0, x1, y1;
  };
  // f(cx, cy) for every cell within `lim` that meets ab ⊕ [-r, r]²: the cells of its box where
  // that spans at most 3 cells in x or in y; otherwise column by column (or row by row) along
  // the segment's longer extent, each column's cells from the lowest to the highest point of ab
  // within r of the column (in u), widened by r and one more cell either side for rounding.
  template <class F>
  void cells_near(Point a, Point b, double r, CellRect lim, F&& f) const {
    const double xa = std::min(a.x, b.x) - r, xb = std::max(a.x, b.x) + r, ya = std::min(a.y, b.y) - r, yb = std::max(a.y, b.y) + r;
    const std::int64_t cx0 = std::max(lim.x0, cell_of(xa)), cx1 = std::min(lim.x1, cell_of(xb));
    const std::int64_t cy0 = std::max(lim.y0, cell_of(ya)), cy1 = std::min(lim.y1, cell_of(yb));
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
      double lo = std::max(u(p), static_cast<double>(c) * cell_ - r), hi = std::min(u(q), static_cast<double>(c + 1) * cell_ + r);
      if (lo > hi) lo = hi = std::clamp(lo, u(p), u(q));  // rounding at the ends
      const double v0 = du > 0 ? v(p) + (lo - u(p)) * slope : std::min(v(p), v(q));
      const double v1 = du > 0 ? v(p) + (hi - u(p)) * slope : std::max(v(p), v(q));
      const std::int64_t r0 = std::max(lo_lim, cell_of(std::min(v0, v1) - r) - 1), r1 = std::min(hi_lim, cell_of(std::max(v0, v1) + r) + 1);
      for (std::int64_t rr = r0; rr <= r1; ++rr) by_column ? f(c, rr) : f(rr, c);
    }
  }

  LargeVector<Seg> segs_;
  double cell_;
  LargeVector<std::uint32_t> items_;
  // Dense: cell (x, y) of the rectangle [x0_, x1_] x [y0_, y1_] holds items_[start_[c], start_[c + 1]).
  bool dense_ = false;
  std::int64_t x0_ = 0, y0_ = 0, x1_ = -1, y1_ = -1, height_ = 0;
  LargeVector<std::uint32_t> start_;
  // Hashed: occupied cells only.
  LargeVector<Slot> table_;
  std::size_t mask_ = 0;
  mutable Visits own_;
};

}  // namespace kerf::detail
