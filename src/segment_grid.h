// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Uniform grid over segments in double coordinates, for "what is near here" queries in the
// inference and measurement code (snapping, offset validation). Private to src/.

#include <kerf/geometry.h>

#include <cmath>
#include <cstdint>
#include <algorithm>
#include <vector>

namespace kerf::detail {

/// `Seg` is any type with `Point a, b`. Segments are registered in every cell their box touches.
/// Layout: the (cell, segment) pairs sorted by cell, and an open-addressing table from each
/// occupied cell to its run of pairs, so a query costs one probe per cell and reads contiguous
/// memory (a node-based hash map of vectors cost more than the distance tests it served).
template <class Seg>
class SegmentGrid {
 public:
  SegmentGrid(std::vector<Seg> segs, double cell) : segs_(std::move(segs)), cell_(cell), stamp_(segs_.size(), 0) {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> pairs;
    pairs.reserve(segs_.size() * 2);
    for (std::uint32_t i = 0; i < segs_.size(); ++i) {
      const Seg& s = segs_[i];
      cells(std::min(s.a.x, s.b.x), std::min(s.a.y, s.b.y), std::max(s.a.x, s.b.x), std::max(s.a.y, s.b.y),
            [&](std::uint64_t k) { pairs.push_back({k, i}); });
    }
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
  const std::vector<Seg>& segs() const { return segs_; }

  /// Calls f(index) once for every segment whose cells meet the box of ab grown by r.
  template <class F>
  void near(Point a, Point b, double r, F&& f) const {
    ++query_;
    cells(std::min(a.x, b.x) - r, std::min(a.y, b.y) - r, std::max(a.x, b.x) + r, std::max(a.y, b.y) + r, [&](std::uint64_t k) {
      for (std::size_t h = hash(k) & mask_; table_[h].end != 0; h = (h + 1) & mask_) {
        if (table_[h].key != k) continue;
        for (std::uint32_t j = table_[h].begin; j < table_[h].end; ++j) {
          const std::uint32_t i = items_[j];
          if (stamp_[i] != query_) stamp_[i] = query_, f(i);
        }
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

  template <class F>
  void cells(double x0, double y0, double x1, double y1, F&& f) const {
    const auto cx0 = static_cast<std::int64_t>(std::floor(x0 / cell_)), cx1 = static_cast<std::int64_t>(std::floor(x1 / cell_));
    const auto cy0 = static_cast<std::int64_t>(std::floor(y0 / cell_)), cy1 = static_cast<std::int64_t>(std::floor(y1 / cell_));
    for (std::int64_t x = cx0; x <= cx1; ++x)
      for (std::int64_t y = cy0; y <= cy1; ++y) f((static_cast<std::uint64_t>(x) << 32) ^ (static_cast<std::uint64_t>(y) & 0xffffffffu));
  }

  std::vector<Seg> segs_;
  double cell_;
  std::vector<std::uint32_t> items_;
  std::vector<Slot> table_;
  std::size_t mask_ = 0;
  mutable std::vector<std::uint32_t> stamp_;
  mutable std::uint32_t query_ = 0;
};

}  // namespace kerf::detail
