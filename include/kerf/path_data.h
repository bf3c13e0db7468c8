// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file path_data.h
/// SVG path data (the `d` attribute) parsed into Bézier subpaths, in the path's own user units.
/// The grammar is SVG 1.1/2's: all of M L H V C S Q T A Z in both cases, implicit command
/// repetition, numbers such as "1.5.5" and "-1-2", exponents, and arc flags without separators.
/// Elliptical arcs become cubic Béziers within a stated distance (see `append_arc`).

#include <kerf/bezier.h>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace kerf {

/// One subpath in user units. Segments chain exactly: each starts at the previous one's end.
/// Zero-length segments (all control points equal) are dropped, so a subpath may be empty.
struct Subpath {
  std::vector<Segment> segments;
  bool closed = false;  ///< closed by Z; a closing line is added when the end is not the start
  Point start;          ///< where the subpath began (its M point)
};

/// Where path data stopped being valid.
struct PathDataError {
  std::size_t offset = 0;  ///< byte offset into the `d` string
  std::string message;
};

/// Result of parsing. Following SVG's error rule, `subpaths` holds everything parsed before the
/// first error, which is reported in `error`.
struct PathData {
  std::vector<Subpath> subpaths;
  std::optional<PathDataError> error;
};

/// Options for `parse_path_data`.
struct PathDataOptions {
  /// Maximum distance between an arc and its cubic replacement, in the path's user units.
  double arc_tolerance = 1e-4;
  /// Parsing stops with an error after this many segments (a guard against absurd input).
  std::size_t max_segments = 10'000'000;
};

/// Parses SVG path data. Never throws; never reads past `d`. Linear in the length of `d`.
PathData parse_path_data(std::string_view d, const PathDataOptions& options = {});

/// Appends cubic Béziers for the SVG elliptical arc from `from` to `to` (SVG's endpoint
/// parametrisation, with its out-of-range radius correction) to `out`. Each cubic stays within
/// `tolerance` of the true arc: arcs are cut into pieces of angle θ small enough that the
/// classical bound (2/27)·r·sin⁶(θ/4)/cos²(θ/4) on the radial error of the tangent-length
/// approximation, with r the larger radius, is at most `tolerance`. Zero radius gives a line;
/// from == to gives nothing.
void append_arc(Point from, double rx, double ry, double x_axis_rotation_deg, bool large_arc,
                bool sweep, Point to, double tolerance, std::vector<Segment>& out);

}  // namespace kerf
