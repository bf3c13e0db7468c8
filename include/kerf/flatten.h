// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file flatten.h
/// Certified flattening: curves to polylines whose Hausdorff distance to the curve is at most a
/// tolerance, guaranteed (docs/flatten.md gives the proof), with close to the fewest vertices.
/// Every vertex remembers the segment and parameter it came from.

#include <kerf/art.h>
#include <kerf/bezier.h>
#include <kerf/error.h>
#include <kerf/tolerance.h>

#include <cstdint>
#include <span>
#include <vector>

namespace kerf {

/// Where a polyline vertex lies on its art curve: `eval(curve.segments[segment], t)` is the
/// vertex, exactly (the vertex is computed by that very call).
struct Provenance {
  std::uint32_t segment = 0;
  double t = 0;
  friend bool operator==(Provenance, Provenance) = default;
};

/// The flattening of one art curve. `points[i]` lies on the curve at `provenance[i]`, except
/// at the vertices listed in `on_chord`. Consecutive segments share their joint vertex once,
/// recorded as (next segment, t = 0). A closed curve's polyline ends with a copy of its first
/// point, recorded as (last, t = 1).
struct Polyline {
  std::uint32_t curve = 0;  ///< index into Art::curves
  bool closed = false;
  /// A junction connector added by `snap`: a straight piece from an open end of `curve`; both
  /// vertices carry that end's provenance (the far vertex is not on the curve).
  bool connector = false;
  std::vector<Point> points;
  std::vector<Provenance> provenance;
  /// Vertices `snap` inserted where an end or a connector meets a chord inside it (sorted
  /// indices; empty after flattening): each lies on the chord it split (within a quarter grid
  /// step, for an end that touched it), so within the flattening tolerance of the curve (plus
  /// that), and its provenance is interpolated along the chord as the planar map does for any
  /// point of a chord.
  std::vector<std::uint32_t> on_chord;
};

/// All curves of a drawing, flattened.
struct Linework {
  double tolerance_mm = 0;  ///< the Hausdorff bound every polyline satisfies
  std::vector<Polyline> polylines;  ///< one per art curve with segments, in curve order
  std::size_t vertex_count() const;
};

/// Appends the flattening of one segment to `points` and `ts`, excluding its start point
/// (t = 0) and including its end point (t = 1). Precondition: `tolerance` > 0 and large enough
/// for double rounding (checked by `flatten`). Deterministic and allocation-free apart from the
/// appends. About 70 ns per emitted point on a 2020s core.
void flatten_segment(const Segment& s, double tolerance, std::vector<Point>& points,
                     std::vector<double>& ts);

/// Flattens every curve of `art` so that the Hausdorff distance between each curve and its
/// polyline is at most `tolerance_mm`.
/// InvalidArgument when the tolerance is not finite, not positive, or smaller than double
/// rounding allows for this drawing (kMinRelativeFlattenTolerance × its largest coordinate);
/// LimitExceeded when the polylines would have more than `max_vertices` vertices in all.
Expected<Linework> flatten(const Art& art, double tolerance_mm, std::size_t max_vertices = kMaxPolylineVertices);

/// Certified upper bound on the Hausdorff distance between `s` restricted to [t0, t1] and the
/// chord from eval(s, t0) to eval(s, t1), including a bound on the rounding error of the
/// computation itself. Used by the flattener; exposed so tests and tools can audit polylines.
double chord_deviation_bound(const Segment& s, double t0, double t1);

}  // namespace kerf
