// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Simple rings of a planar-map face, shared by pieces and offsets. Private to src/.

#include <kerf/planar_map.h>

#include <vector>

namespace kerf::detail {

/// Boundary cycles as simple rings (cycles split where they touch themselves at a vertex):
/// ring 0 is the outer ring (positive area), the rest are holes; `areas` gets their signed areas
/// in mm². Empty when there is no positive ring. Keeps per-vertex marks between calls, so one
/// object serves all faces of a map in time linear in their cycles.
class FaceRings {
 public:
  explicit FaceRings(const PlanarMap& map) : map_(map), mark_(map.vertices.size(), 0) {}
  std::vector<std::vector<HalfEdge>> operator()(const std::vector<std::vector<HalfEdge>>& cycles, std::vector<double>& areas);
  std::vector<std::vector<HalfEdge>> operator()(std::uint32_t face, std::vector<double>& areas) {
    return (*this)(map_.faces[face].cycles, areas);
  }

 private:
  std::vector<std::vector<HalfEdge>> split_simple(const std::vector<HalfEdge>& cycle);
  const PlanarMap& map_;
  std::vector<std::uint32_t> mark_;
  std::uint32_t stamp_ = 0;
};

}  // namespace kerf::detail
