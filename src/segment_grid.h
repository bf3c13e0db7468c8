// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Uniform grid over segments in double coordinates, for "what is near here" queries in the
// inference and measurement code (snapping, offset validation). Private to src/.

#include <kerf/geometry.h>

#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace kerf::detail {

/// `Seg` is any type with `Point a, b`. Segments are registered in every cell their box touches.
template <class Seg>
class SegmentGrid {
 public:
  SegmentGrid(std::vector<Seg> segs, double cell) : segs_(std::move(segs)), cell_(cell), stamp_(segs_.size(), 0) {
    for (std::uint32_t i = 0; i < segs_.size(); ++i) {
      const Seg& s = segs_[i];
      cells(std::min(s.a.x, s.b.x), std::min(s.a.y, s.b.y), std::max(s.a.x, s.b.x), std::max(s.a.y, s.b.y),
            [&](std::uint64_t k) { grid_[k].push_back(i); });
    }
  }
  const std::vector<Seg>& segs() const { return segs_; }

  /// Calls f(index) once for every segment whose cells meet the box of ab grown by r.
  template <class F>
  void near(Point a, Point b, double r, F&& f) const {
    ++query_;
    cells(std::min(a.x, b.x) - r, std::min(a.y, b.y) - r, std::max(a.x, b.x) + r, std::max(a.y, b.y) + r, [&](std::uint64_t k) {
      auto it = grid_.find(k);
      if (it == grid_.end()) return;
      for (std::uint32_t i : it->second)
        if (stamp_[i] != query_) stamp_[i] = query_, f(i);
    });
  }

 private:
  template <class F>
  void cells(double x0, double y0, double x1, double y1, F&& f) const {
    const auto cx0 = static_cast<std::int64_t>(std::floor(x0 / cell_)), cx1 = static_cast<std::int64_t>(std::floor(x1 / cell_));
    const auto cy0 = static_cast<std::int64_t>(std::floor(y0 / cell_)), cy1 = static_cast<std::int64_t>(std::floor(y1 / cell_));
    for (std::int64_t x = cx0; x <= cx1; ++x)
      for (std::int64_t y = cy0; y <= cy1; ++y) f((static_cast<std::uint64_t>(x) << 32) ^ (static_cast<std::uint64_t>(y) & 0xffffffffu));
  }

  std::vector<Seg> segs_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid_;
  mutable std::vector<std::uint32_t> stamp_;
  mutable std::uint32_t query_ = 0;
};

}  // namespace kerf::detail
