// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file machining.h
/// Machinability checks for a round end mill profiling each cut from outside: material the bit
/// cannot remove (concave corners, slots), concave curvature on the art tighter than the bit,
/// fragile thin parts, pieces that do not fit the stock or are too small to handle, and an
/// optional fit compensation of neighbouring pieces. Every finding is located on the piece and
/// on the art curves responsible (curve, parameter range). docs/machining.md.

#include <kerf/art.h>
#include <kerf/error.h>
#include <kerf/morphology.h>
#include <kerf/offset.h>
#include <kerf/pieces.h>

#include <string>
#include <vector>

namespace kerf {

/// A flat end mill.
struct Tool {
  double diameter_mm = 3.175;  ///< 1/8 inch
};

/// The material pieces are cut from. A width or height of 0 means "no size limit".
struct Stock {
  double width_mm = 0, height_mm = 0;
  double thickness_mm = 0;  ///< carried for later stages (depths, G-code); not checked in 2D
};

/// Options for `check_machinability`; lengths in mm.
struct CheckOptions {
  /// Material the bit leaves behind is reported where it stands more than this far from the
  /// milled outline (the Hausdorff deviation of the milled piece from its cut).
  double max_deviation_mm = 0.05;
  /// Stretches narrower than this are fragile (they vanish in the opening by half of it). 0: off.
  double min_feature_mm = 0;
  /// Pieces with a smaller area (mm²) are too small to handle. 0: off.
  double min_area_mm2 = 0;
  /// Hausdorff distance between the disk and the polygon that stands in for it. Must be
  /// positive and at most max_deviation / 4 (so approximation never decides a finding).
  double arc_tolerance_mm = 0.002;
  /// Round each piece's convex corners where a neighbour's bit-rounded concave corner would
  /// otherwise come closer than 2 × fit_mm (see `MachiningReport::compensated`).
  bool compensate = false;
  /// The fit tolerance δ the cuts were offset by (the gap compensation keeps is 2δ).
  double fit_mm = 0;
  /// Cuts are checked on up to this many threads (0: one per hardware thread; at most 256).
  /// The report is the same for every value: each cut's findings are merged in cut order.
  unsigned threads = 1;
};

/// A stretch of an art curve, in its normalised parameter (EdgeSource). t0 <= t1, except on a
/// closed curve where a stretch across its start point has t0 > t1 (it wraps through 1 → 0).
struct CurveSpan {
  std::uint32_t curve = 0;  ///< index into Art::curves
  double t0 = 0, t1 = 0;
};

/// One finding.
struct MachiningIssue {
  /// "unreachable", "concave-curvature", "fragile", "oversize", "undersize", "compensated"
  std::string kind;
  std::string severity;   ///< "error", "warning" or "info"
  std::uint32_t piece = 0;
  Point at;               ///< the worst point, mm
  double measured = 0;    ///< depth, radius, width, scale or area, by kind (docs/machining.md)
  double limit = 0;       ///< what `measured` was compared with
  /// unreachable and fragile: width of the region (2 × inscribed radius); of a finding's several
  /// regions the widest (unreachable) or the narrowest (fragile, where it equals `measured`)
  double width = 0;
  std::vector<CurveSpan> curves;  ///< the art curves responsible
  /// The affected area on the piece, for display: one region, or several where parts of one
  /// place lie within 8 band (~15 µm) of each other (one finding per place, docs/machining.md)
  std::vector<Region> region;
  /// oversize: a suggested straight split, the line's first and last point on the cut, such
  /// that both sides fit the stock (the shortest such cut among those tried); empty when no
  /// single straight split makes both sides fit (docs/machining.md).
  std::vector<Point> split;
};

/// What `check_machinability` found.
struct MachiningReport {
  std::vector<MachiningIssue> issues;
  /// With CheckOptions::compensate: every cut after compensation (the input cuts otherwise).
  std::vector<Cut> compensated;
  double tool_radius_mm = 0;
  double arc_tolerance_mm = 0;
  std::size_t count(const std::string& severity) const;
};

/// Runs every check on the cuts: the outlines the machine follows, `offset_pieces`' cuts or,
/// without a fit offset, `outline_cuts(pieces)`. Unreachable material, fragile parts, size and
/// compensation are judged on the cuts, so a piece without one (it vanished under the fit, or
/// the list is empty) has none of those findings; concave curvature is judged on the pieces'
/// art curves. Morphology is conservative: material the bit cannot reach and thin parts are
/// never missed; the polygonal tool errs by at most arc_tolerance_mm.
/// InvalidArgument for a non-positive bit, negative limits or an arc tolerance out of range.
Expected<MachiningReport> check_machinability(const Art& art, const std::vector<Piece>& pieces,
                                              const std::vector<Cut>& cuts, const Tool& tool,
                                              const Stock& stock, const CheckOptions& options = {});

}  // namespace kerf
