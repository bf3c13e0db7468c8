// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file fabricate.h
/// The whole fabrication job as one call: read → flatten → snap → planar map → sanitize → pieces
/// (→ fit offsets, validated).
/// Each stage is also callable on its own; this facade only chains them and times them.

#include <kerf/art.h>
#include <kerf/flatten.h>
#include <kerf/machining.h>
#include <kerf/offset.h>
#include <kerf/pieces.h>
#include <kerf/planar_map.h>
#include <kerf/sanitize.h>
#include <kerf/snap.h>
#include <kerf/svg.h>
#include <kerf/tolerance.h>

#include <string>
#include <utility>
#include <vector>

namespace kerf {

/// Options of the fabrication job; lengths in mm.
struct FabOptions {
  double flatten_tolerance_mm = kDefaultFlattenToleranceMm;
  SvgOptions svg;
  /// Snapping; with gap > 0, sanitize also merges slivers thinner than the gap (between
  /// near-coincident strokes, or where strokes overshoot each other): see sliver_width_mm.
  SnapOptions snap;
  PlanarMapOptions map;
  SanitizeOptions sanitize;
  PieceOptions pieces;
  /// Fit offsets: computed when `fit` is true, with `offset.fit_mm` as δ.
  bool fit = false;
  OffsetOptions offset;
  /// Machinability checks: run when `check` is true, on the cuts (the pieces' outlines without
  /// `fit`; a piece that vanished under the fit has nothing to check but its concave curvature).
  /// `checks.fit_mm` is set from the offset when `fit` is on.
  bool check = false;
  Tool tool;
  Stock stock;
  CheckOptions checks;
};

/// Everything the job produced, stage by stage.
struct FabResult {
  Art art;
  Linework lines;  ///< after snapping (connectors included)
  std::vector<Junction> junctions;
  std::vector<Point> snap_borderline;  ///< open ends snapping decided on the threshold (Snapped::borderline)
  PlanarMap map;  ///< after sanitizing
  PlanarMapStats map_stats;
  std::vector<Piece> pieces;
  std::vector<Removal> removed;
  std::vector<Cut> cuts;                 ///< with FabOptions::fit
  std::vector<OffsetIssue> issues;       ///< offsetting findings and validation issues
  MachiningReport machining;             ///< with FabOptions::check
  std::vector<std::pair<std::string, double>> timings_ms;  ///< per stage, in order
  /// The stages' warnings (the reader's are art.warnings); reports list the reader's first.
  /// "snap-borderline": some open ends were measured within a grid step of the snapping gap;
  /// "veto-unmatched": a vetoed junction id that blocked nothing (one warning per id).
  std::vector<Warning> warnings;
};

/// Runs the job on SVG text. Errors from any stage are returned unchanged.
Expected<FabResult> fabricate(std::string_view svg_text, const FabOptions& options = {});

/// Runs the job on art already read.
Expected<FabResult> fabricate(Art art, const FabOptions& options = {});

}  // namespace kerf
