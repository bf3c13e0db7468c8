// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file offset.h
/// Fit offsets: every piece shrinks inward by the fit tolerance δ with mitered (sharp) corners,
/// so neighbouring pieces end up 2δ apart along their whole shared boundary; and a validator that
/// measures the result by signed distance. docs/offset.md has the method and the argument.

#include <kerf/error.h>
#include <kerf/geometry.h>
#include <kerf/pieces.h>

#include <string>
#include <vector>

namespace kerf {

/// Options for `offset_pieces`.
struct OffsetOptions {
  /// The fit tolerance δ in mm: each piece shrinks by this, so neighbours are 2δ apart.
  double fit_mm = 0.1;
  /// Largest distance, in units of δ, between a reflex corner of a piece and the mitered corner of
  /// its cut. Sharper reflex corners (slits, needles pointing into the piece) are capped with a
  /// flat end at this distance instead of a long spike. Convex corners are never capped: their
  /// miter is exact. Must be at least √2 (so right angles are always sharp).
  double miter_limit = 4.0;
  /// Pieces are offset (and `validate_offsets` checks cuts) on up to this many threads (0: one
  /// per hardware thread; at most 256). The result is the same for every value.
  unsigned threads = 1;
};

/// One cut: the outline a machine follows for (part of) a piece, a polygon with holes on the
/// grid (valid as doubles): outer counter-clockwise, holes clockwise.
struct Cut {
  std::uint32_t piece = 0;  ///< Piece::id
  std::vector<Point> outer;
  std::vector<std::vector<Point>> holes;
  double area = 0;  ///< mm²
};

/// The pieces' own outlines as cuts, one per piece: what a machine cuts when there is no fit
/// offset (the cuts to pass `check_machinability` then).
inline std::vector<Cut> outline_cuts(const std::vector<Piece>& pieces) {
  std::vector<Cut> cuts;
  cuts.reserve(pieces.size());
  for (const Piece& p : pieces) cuts.push_back({p.id, p.outer, p.holes, p.area});
  return cuts;
}

/// A finding of offsetting or of its validation.
struct OffsetIssue {
  std::string kind;      ///< "vanished", "split", "miter-capped"; validation: "outside-piece",
                         ///< "too-close", "not-at-fit", "neighbour-gap", "overlap", "self-intersection"
  std::string severity;  ///< "info", "warning" or "error"
  std::uint32_t piece = 0;
  Point at;              ///< where, in mm
  double measured = 0;   ///< the measured value (mm, a count, or for "miter-capped" the uncapped
                         ///< miter's distance from the corner `at` in units of δ)
  double limit = 0;      ///< the value it was compared with
};

/// Result of `offset_pieces`.
struct Offsets {
  std::vector<Cut> cuts;  ///< grouped by piece, in piece order
  std::vector<OffsetIssue> issues;
};

/// Shrinks every piece inward by `options.fit_mm` (holes grow by it) with mitered corners.
/// Method: the raw mitered offset of every ring is arranged in the exact planar map and the faces
/// of positive winding number are kept, so necks narrower than 2δ split the piece, pieces
/// narrower than 2δ vanish, and self-contacts are resolved exactly; both outcomes are reported.
/// InvalidArgument for a non-positive or non-finite fit or a miter limit below √2.
Expected<Offsets> offset_pieces(const std::vector<Piece>& pieces, const OffsetOptions& options = {});

/// What `validate_offsets` measured.
struct OffsetReport {
  std::vector<OffsetIssue> issues;
  double fit_mm = 0;
  double min_boundary_distance = 0;  ///< smallest distance from any cut to its piece's boundary
  double max_fit_deviation = 0;      ///< largest |distance − δ| along straight stretches
  double min_neighbour_gap = 0;      ///< smallest distance between cuts of different pieces
  std::size_t cuts = 0, straight_samples = 0, neighbour_pairs = 0;
  bool ok() const { return issues.empty(); }
};

/// Measures offsets by signed distance: every cut inside its piece; every cut vertex and edge at
/// distance ≥ δ from the piece boundary, and = δ (within 2 grid steps) from the boundary along
/// straight stretches away from corners; cuts of different pieces ≥ 2δ apart and not
/// overlapping; cut rings simple. Returns measurements and issues, never a bare bool; it is also
/// run against deliberately broken offsets in the tests. Slack for output rounding: 2 grid steps.
OffsetReport validate_offsets(const std::vector<Piece>& pieces, const std::vector<Cut>& cuts, double fit_mm,
                              unsigned threads = 1);

}  // namespace kerf
