// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file svg.h
/// Reading SVG documents into `Art` in millimetres. docs/svg.md lists what is supported, what is
/// skipped (always with a warning that says what) and the limits that bound time and memory.

#include <kerf/art.h>
#include <kerf/error.h>
#include <kerf/tolerance.h>

#include <cstddef>
#include <string>
#include <string_view>

namespace kerf {

/// Options and limits for `read_svg`. Every limit, when passed, is a LimitExceeded error.
struct SvgOptions {
  /// Maximum distance between an elliptical arc (path `A`, rounded rect corners, circles,
  /// ellipses) and the cubic Béziers that replace it, in mm after all transforms.
  double arc_tolerance_mm = kDefaultArcToleranceMm;
  /// Largest accepted |coordinate| in mm of any control point after transforms (InvalidInput).
  double max_coordinate_mm = kMaxCoordinateMm;
  std::size_t max_bytes = kMaxSvgBytes;
  std::size_t max_elements = kMaxSvgElements;
  std::size_t max_segments = kMaxArtSegments;
  int max_depth = kMaxSvgDepth;
  /// The reader's language for `systemLanguage` conditions (a BCP 47 tag; "en" matches "en" and
  /// "en-GB"); empty matches none. <switch> draws its first child whose conditions hold.
  std::string language = "en";
};

/// Reads an SVG document from memory.
///
/// Geometry: path, line, polyline, polygon, rect (rx/ry), circle, ellipse; nested g/svg/a/switch
/// with `transform`; `use` of elements (also from `defs`/`symbol`), cycles rejected. Units: the
/// root's viewBox with width/height (mm, cm, in, pt, pc, px, Q) and preserveAspectRatio map user
/// units to mm; without a physical size the document is taken as px at 96/in, with a warning.
/// Paint: fill, stroke, stroke-width, fill-rule from attributes, <style> sheets (type, class, id,
/// universal and attribute selectors, descendant and child combinators, specificity, !important)
/// and `style`, inherited through groups, with `none`, `currentColor`, named/hex/rgb() colours.
/// Conditional processing (requiredExtensions, systemLanguage, <switch>) as SVG 2 defines it.
///
/// Errors: Parse for XML that is not well-formed (with line and column), InvalidInput for NaN/inf
/// or out-of-range coordinates and documents without an <svg> root, LimitExceeded for the
/// limits in `options`. Malformed path data and attributes are not errors: as SVG prescribes,
/// what parsed before the fault is kept, and a warning gives its position.
/// Time and memory are linear in the input and the output, both bounded by the limits.
Expected<Art> read_svg(std::string_view text, const SvgOptions& options = {});

/// Reads an SVG file. Io error when it cannot be read; otherwise as `read_svg`.
Expected<Art> read_svg_file(const std::string& path, const SvgOptions& options = {});

}  // namespace kerf
