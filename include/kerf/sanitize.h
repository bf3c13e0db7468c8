// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file sanitize.h
/// Cleaning a planar map under explicit, physical thresholds: dangling edges (tails, overshoots,
/// open strokes that enclose nothing) are removed, and faces below a minimum area or mean width
/// are merged into a neighbour. Every removal is reported.

#include <kerf/geometry.h>
#include <kerf/planar_map.h>

#include <string>
#include <vector>

namespace kerf {

/// Thresholds for `sanitize`; 0 disables a rule.
struct SanitizeOptions {
  /// Faces with area below this (mm²) are merged into the neighbour sharing the longest boundary.
  double min_area_mm2 = 0;
  /// Faces whose mean width 2·area/perimeter is below this (mm) are merged the same way. For a
  /// sliver of width w and length L the measure is w·L/(L + w) ≈ w.
  double min_width_mm = 0;
  /// Slivers: faces with mean width below this (mm) that are bounded by two or more distinct art
  /// curves, by a junction connector, or by only part of one curve (two near-coincident strokes,
  /// strokes overshooting each other at a junction, a stroke crossing its own start) are merged
  /// the same way. A thin shape drawn as one closed curve is not a sliver and stays: it has all
  /// of the curve on its boundary but for less than this length in all (where the curve crosses
  /// itself in a tiny loop, or a stretch collapsed on the grid).
  /// `fabricate` sets it to the snapping gap.
  double sliver_width_mm = 0;
};

/// One thing `sanitize` removed.
struct Removal {
  std::string kind;  ///< "dangling-edges", "small-piece", "thin-piece" or "sliver"
  Point at;          ///< a vertex of the removed item, in mm
  double size = 0;   ///< length (mm) for edges, area (mm²) for pieces
  double width = 0;  ///< mean width (mm) for pieces
  /// Pieces: true when the piece went into a bounded neighbour, false when it was dropped into
  /// the outside (alone, or with the neighbour it merged into in the same round). A neighbour
  /// dropped in a later round is reported then, its size including what had merged into it.
  bool merged = false;
  std::vector<std::uint32_t> curves;  ///< art curves involved (indices into Art::curves)
  std::vector<std::vector<Point>> paths;  ///< the removed geometry (edges, or the piece's outer ring)
};

/// Result of `sanitize`.
struct Sanitized {
  PlanarMap map;
  std::vector<Removal> removed;
};

/// Removes dangling edges (both sides on the same face) and merges small or thin faces, repeating
/// until none is left. Faces only grow, so the loop ends after at most as many rounds as faces.
Sanitized sanitize(PlanarMap map, const SanitizeOptions& options = {});

}  // namespace kerf
