// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file planar_map.h
/// The exact planar map of flattened art: every polyline chord is snap-rounded onto a
/// power-of-two grid (iterated snap rounding with exact integer predicates), so the map's
/// vertices are exactly representable doubles, edges meet only at shared vertices, and the faces
/// kerf emits are valid when read back as doubles. docs/planar_map.md has the argument.

#include <kerf/error.h>
#include <kerf/flatten.h>
#include <kerf/geometry.h>
#include <kerf/tolerance.h>

#include <cstdint>
#include <span>
#include <vector>

namespace kerf {

/// Where an edge came from: a stretch of an art curve. `t0` and `t1` are the curve parameters at
/// the edge's vertices v0 and v1, normalised to [0, 1] over the whole curve
/// (segment k, local t  ->  (k + t) / segment count).
struct EdgeSource {
  double t0 = 0, t1 = 0;
  std::uint32_t curve = 0;  ///< index into Art::curves
  bool connector = false;   ///< from a junction connector added by snapping (not drawn art)
  friend bool operator==(const EdgeSource&, const EdgeSource&) = default;
};

/// An undirected edge between two grid vertices. Several sources mean coincident art
/// (a boundary drawn twice): they collapse onto one edge.
/// Its sources are `PlanarMap::sources_of(edge)`: stored flat in the map, not one allocation
/// per edge.
struct MapEdge {
  std::uint32_t v0 = 0, v1 = 0;
  std::uint32_t source_begin = 0, source_count = 0;  ///< range in PlanarMap::sources; count >= 1
};

/// Half-edge h = 2 e + d runs along edge e from v0 to v1 (d = 0) or from v1 to v0 (d = 1);
/// its face lies on its left.
using HalfEdge = std::uint32_t;

/// A face: `cycles[0]` is the outer boundary of a bounded face (counter-clockwise, positive area)
/// and the rest are the boundaries of its holes (clockwise). The unbounded face (index 0) has
/// only hole cycles. Cycles are listed as half-edges in traversal order.
struct MapFace {
  std::vector<std::vector<HalfEdge>> cycles;
  bool bounded = false;
};

/// The planar map. Vertices are on the grid (multiples of `quantum_mm`), so they are exact as
/// doubles. Edges never cross and never pass through a vertex; they meet only at end points.
struct PlanarMap {
  double quantum_mm = kGridQuantumMm;
  std::vector<Point> vertices;
  std::vector<MapEdge> edges;
  std::vector<EdgeSource> sources;        ///< the edges' sources, each edge's sorted by curve
  std::vector<MapFace> faces;             ///< faces[0] is the unbounded face
  std::vector<std::uint32_t> half_face;   ///< face of each half-edge (size 2 × edges)
  std::vector<HalfEdge> half_next;        ///< next half-edge around its face
  std::size_t components = 0;             ///< connected components of the edge graph

  std::span<const EdgeSource> sources_of(const MapEdge& e) const { return {sources.data() + e.source_begin, e.source_count}; }
  std::span<const EdgeSource> sources_of(std::uint32_t edge) const { return sources_of(edges[edge]); }
  std::uint32_t from(HalfEdge h) const { return h & 1 ? edges[h >> 1].v1 : edges[h >> 1].v0; }
  std::uint32_t to(HalfEdge h) const { return h & 1 ? edges[h >> 1].v0 : edges[h >> 1].v1; }
  /// V − E + F − (1 + C): 0 for every valid planar map (F counts the unbounded face).
  long long euler_defect() const;
};

/// Statistics of a build, for reports and benchmarks.
struct PlanarMapStats {
  std::size_t input_segments = 0;    ///< polyline chords offered
  std::size_t crossings = 0;         ///< proper crossings found between chords
  std::size_t hot_pixels = 0;        ///< grid points used as vertices
  std::size_t snap_rounds = 0;       ///< rounds of iterated snap rounding until stable
  std::size_t candidate_pairs = 0;   ///< chord pairs of different monotone chains with overlapping (grown) boxes
  std::size_t fragments = 0;         ///< fragments made by rerouting chords through hot pixels (all rounds)
  /// Contacts as drawn: (chord, vertex) pairs where a vertex lies within a quarter grid step of
  /// another chord as drawn; the chord is split at the vertex's grid point before rounding, so
  /// the contact survives it (docs/planar_map.md, step 3).
  std::size_t contacts = 0;
};

/// Options for `build_planar_map`.
struct PlanarMapOptions {
  /// Grid step in mm; must be a power of two. Crossings move by at most quantum·√2/2, input
  /// vertices by at most 0.71·quantum (one on a pixel side may take a coincident vertex's grid
  /// point), and edges stay within ~1.7·quantum of their polyline chords (1.6 nm by default):
  /// add that to the flattening tolerance for the total bound.
  double quantum_mm = kGridQuantumMm;
  /// Work limits: LimitExceeded (naming the limit) as soon as one is passed, instead of time and
  /// memory growing with the square of the input on segment soups.
  std::size_t max_crossings = kMaxMapCrossings;
  std::size_t max_candidate_pairs = kMaxMapCandidatePairs;
  std::size_t max_fragments = kMaxMapFragments;  ///< at most 2^31 - 1 are ever allowed
};

/// Builds the planar map of all polylines. Exact: crossings, touching and overlaps are decided
/// with integer arithmetic on the grid. Duplicate and zero-length chords are merged or dropped.
/// InvalidInput when a coordinate lies beyond kMaxCoordinateMm; InvalidArgument for a quantum
/// that is not a power of two in [2^-30, 2^-4] mm; LimitExceeded past a work limit. About O(n log n) for line art with few
/// crossings per chord.
Expected<PlanarMap> build_planar_map(const Linework& lines, const PlanarMapOptions& options = {},
                                     PlanarMapStats* stats = nullptr);

/// Rebuilds faces and half-edge links after `edges` (or `vertices`) changed. Edges must still
/// satisfy the map's invariant (meeting only at end points); unused vertices are dropped.
void rebuild_topology(PlanarMap& map);

/// Signed area of a cycle in mm² (positive when counter-clockwise), summed exactly on the grid
/// and rounded once.
double cycle_area(const PlanarMap& map, const std::vector<HalfEdge>& cycle);

}  // namespace kerf
