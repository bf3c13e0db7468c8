// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file pieces.h
/// Fabrication pieces: the bounded faces of a planar map as polygons with holes, each knowing
/// the art curves that bound it (boundary runs) and its fill.

#include <kerf/art.h>
#include <kerf/flatten.h>
#include <kerf/planar_map.h>
#include <kerf/sanitize.h>

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace kerf {

/// A maximal stretch of a piece boundary along one art curve (or one snap connector). `ring` 0
/// is the outer ring, 1.. the holes. `t0` -> `t1` is the traversal direction along the ring, in
/// the curve's normalised parameter (see EdgeSource); t1 < t0 where the ring runs against the
/// curve. The end parameters are on the true curve: the point nearest the run's end vertex on
/// the stretch of curve the vertex's polyline chord flattens, so within the flattening tolerance
/// (+ grid rounding) of that vertex.
struct Run {
  std::uint32_t ring = 0;
  std::uint32_t curve = 0;  ///< index into Art::curves
  double t0 = 0, t1 = 0;
  std::uint32_t first_vertex = 0;  ///< index into the ring where the run starts
  std::uint32_t vertex_count = 0;  ///< ring vertices covered, including both ends
  /// Along a junction connector from snapping (a straight line from the end of `curve` at
  /// parameter t0 = t1), not along the drawn curve.
  bool connector = false;
};

/// One fabrication piece. Rings are exact grid points (valid as doubles), without repeating the
/// first vertex; `outer` is counter-clockwise (positive area), holes clockwise. Rings are simple.
struct Piece {
  std::uint32_t id = 0;                    ///< 1-based, ordered by the outer ring's lowest vertex
  std::uint32_t face = 0;                  ///< index into PlanarMap::faces
  std::vector<Point> outer;
  std::vector<std::vector<Point>> holes;
  double area = 0;                         ///< mm², outer minus holes, exact on the grid
  std::optional<Color> fill;               ///< fill of the topmost filled shape covering it
  std::vector<Run> runs;
  std::vector<std::uint32_t> curves;       ///< every art curve along its boundary, sorted
};

/// Options for `extract_pieces`.
struct PieceOptions {
  /// Keep only pieces covered by some filled shape (for fill-based art).
  bool filled_only = false;
};

/// Every bounded face of `map` as a Piece. The fill follows Live Paint: the fill of the topmost
/// (last painted) shape with a visible fill whose interior, under its fill rule, contains the
/// piece; shapes with fill none or fully transparent are skipped. `lines` must be the linework
/// the map was built from (the shapes' regions are taken from its polylines). Every boundary of
/// a filled region is an edge of the map (filled curves are closed, see ArtCurve), so the fill
/// is the same all over a face. `merged` are the removals `sanitize` merged into neighbouring
/// faces: a face that absorbed them takes the fill of its own part, sampled outside them.
std::vector<Piece> extract_pieces(const PlanarMap& map, const Art& art, const Linework& lines,
                                  const PieceOptions& options = {}, std::span<const Removal> merged = {});

/// The piece's rings as the original Bézier curves: for each ring, a closed chain of art
/// segments split at the runs' end parameters, with each run's ends replaced by the ring's own
/// vertices so consecutive runs meet at identical points; a connector run is a straight line.
/// Each chain stays within twice the flattening tolerance (+ grid rounding) of the ring's
/// polygon: the curve is within the tolerance, and moving a run's end onto its vertex (at most
/// the tolerance away) shifts the end segment by at most as much. Rings are listed as in the
/// piece: outer first, then holes.
std::vector<std::vector<Segment>> piece_curves(const Piece& piece, const Art& art);

/// Signed area of a ring (shoelace), in mm².
double ring_area(const std::vector<Point>& ring);

}  // namespace kerf
