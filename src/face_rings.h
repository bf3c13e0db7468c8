// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Simple rings of a planar-map face, shared by pieces and offsets. Private to src/.

#include <kerf/planar_map.h>

#include <vector>

namespace kerf::detail {

/// The face's boundary as simple rings (cycles split where they touch themselves at a vertex):
/// ring 0 is the outer ring (positive area), the rest are holes; `areas` gets their signed areas
/// in mm². Empty when the face has no positive ring.
std::vector<std::vector<HalfEdge>> face_rings(const PlanarMap& map, std::uint32_t f, std::vector<double>& areas);

}  // namespace kerf::detail
