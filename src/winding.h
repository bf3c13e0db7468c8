// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Regions of positive winding number of closed point chains, decided in the exact planar map.
// Shared by fit offsets and morphology. Private to src/.

#include <kerf/error.h>
#include <kerf/morphology.h>

#include <vector>

namespace kerf::detail {

/// Crossing-number test: true when `p` lies inside the closed ring (its first point not
/// repeated); points on the ring may come out either way.
inline bool inside_ring(const std::vector<Point>& ring, Point p) {
  bool in = false;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
    const Point a = ring[i], b = ring[(i + 1) % n];
    if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (b.x - a.x) * (p.y - a.y) / (b.y - a.y)) in = !in;
  }
  return in;
}

/// Crossing parity over all rings of a region: true strictly inside; points on its boundary may
/// come out either way (contains() decides those by distance).
inline bool inside_region(const Region& region, Point p) {
  bool in = inside_ring(region.outer, p);
  for (const auto& h : region.holes) in ^= inside_ring(h, p);
  return in;
}

/// The set of points whose winding number with respect to `rings` (closed chains, the first
/// point not repeated; any orientation, self-crossings allowed) is at least `min_winding` (>= 1), as regions on the
/// grid. Exact: the winding number of every face of the planar map of the chains is counted from
/// the direction in which each chain passes each edge.
Expected<std::vector<Region>> positive_regions(const std::vector<std::vector<Point>>& rings, int min_winding = 1);

}  // namespace kerf::detail
