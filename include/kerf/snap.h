// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file snap.h
/// Gap-tolerant snapping, in millimetres: stroke ends that nearly meet another stroke are joined
/// before the planar map is built, and every inferred junction is reported (with an id an editor
/// can veto). Overshoots past a crossing are left to `sanitize`, which trims them as dangling
/// edges; slivers and tiny faces narrower than the gap are merged there too (`fabricate` passes
/// the gap on as `min_width`). docs/snap.md has the rules.

#include <kerf/flatten.h>
#include <kerf/geometry.h>
#include <kerf/tolerance.h>

#include <string>
#include <vector>

namespace kerf {

/// Options for `snap`.
struct SnapOptions {
  /// Largest gap (mm) that is closed; 0 disables snapping. Must exceed twice the flattening
  /// tolerance, so that flattening can never decide a near miss (docs/snap.md).
  double gap_mm = kDefaultGapMm;
  /// Junction ids not to apply (as reported in an earlier run).
  std::vector<std::string> veto;
};

/// One inferred junction.
struct Junction {
  /// Stable id from the kind and the end's position, e.g. "extend@12.345,67.890" (µm precision):
  /// independent of curve order and of edits elsewhere in the drawing.
  std::string id;
  std::string kind;  ///< "join-ends", "extend" (along the end tangent) or "join-curve" (nearest point)
  std::vector<std::uint32_t> curves;  ///< art curves joined: the end's curve first
  Point at;          ///< the open end that was joined, mm
  Point to;          ///< where the connector ends, mm
  double distance = 0;  ///< connector length, mm
};

/// Result of `snap`: the linework with connector polylines added, and the junctions.
struct Snapped {
  Linework lines;
  std::vector<Junction> junctions;  ///< sorted by id
  /// Open ends whose decision sat on the threshold: a rule that looked at the end measured it
  /// within one grid step (kGridQuantumMm, ~1 nm) of the gap, so rounding decides whether it is
  /// joined (the drawing, turned or rescaled, can give other pieces). Drawn gaps exactly as wide
  /// as `gap` are the usual cause; a gap clearly below or above them settles it. Sorted.
  std::vector<Point> borderline;
};

/// Joins open ends within `gap` of something: first each end whose tangent meets a curve within
/// the gap is extended to it; then remaining ends within the gap of each other are joined in
/// pairs (closest first); then each remaining end goes to the nearest curve point within the
/// gap. Ends already on a curve, and ends that overshoot a crossing or a new junction by less
/// than the gap, are left alone (sanitize trims them as tails). Where a connector lands inside
/// a chord, or an end touches one (within a quarter grid step), that point is inserted into the
/// chord's polyline as a vertex (listed in `Polyline::on_chord`), so the planar map joins them
/// at one grid point whatever the rounding; with gap 0 only the touching ends are made exact.
/// Deterministic and independent of the order of the polylines. Spatially indexed: about O(n)
/// for line art.
/// InvalidArgument when gap is negative or not more than twice the flattening tolerance.
/// Takes the linework by value: pass an rvalue to reuse it for the result without a copy.
Expected<Snapped> snap(Linework lines, const SnapOptions& options = {});

}  // namespace kerf
