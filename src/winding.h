// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Regions of positive winding number of closed point chains, decided in the exact planar map.
// Shared by fit offsets and morphology. Private to src/.

#include <kerf/error.h>
#include <kerf/morphology.h>

#include <vector>

namespace kerf::detail {

/// The set of points whose winding number with respect to `rings` (closed chains, the first
/// point not repeated; any orientation, self-crossings allowed) is at least `min_winding` (>= 1), as regions on the
/// grid. Exact: the winding number of every face of the planar map of the chains is counted from
/// the direction in which each chain passes each edge.
Expected<std::vector<Region>> positive_regions(const std::vector<std::vector<Point>>& rings, int min_winding = 1);

}  // namespace kerf::detail
