// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file art.h
/// The artist's drawing as kerf models it: shapes (one per drawn SVG element, carrying paint)
/// made of curves (one per subpath, carrying Bézier segments in millimetres). Curves keep the
/// document's paint order. Every curve has a stable id that later stages report against.

#include <kerf/bezier.h>
#include <kerf/error.h>
#include <kerf/geometry.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace kerf {

/// An sRGB colour with 8-bit channels; `a` is opacity (255 = opaque).
struct Color {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  /// "#rrggbb", or "#rrggbbaa" when not opaque.
  std::string hex() const;
  friend bool operator==(Color, Color) = default;
};

/// SVG's fill-rule.
enum class FillRule : std::uint8_t { NonZero, EvenOdd };

/// Paint and geometry attributes of a drawn element, after inheritance and `currentColor`.
struct Style {
  std::optional<Color> fill = Color{};  ///< absent for fill="none"; SVG's default is black
  std::optional<Color> stroke;          ///< absent for stroke="none" (SVG's default)
  double stroke_width_mm = 0;           ///< display only: kerf cuts along the median line
  FillRule fill_rule = FillRule::NonZero;
  friend bool operator==(const Style&, const Style&) = default;
};

/// One drawn element (path, rect, circle, ... or one instance of it through <use>).
/// Its curves are `Art::curves[first_curve .. first_curve + curve_count)`; fill rules apply to
/// them together (a path's subpaths form one filled region).
struct ArtShape {
  std::string id;       ///< element id if unique, else its document path (e.g. "svg/g[2]/path[5]")
  std::string element;  ///< element name: "path", "rect", ...
  Style style;
  std::uint32_t first_curve = 0;
  std::uint32_t curve_count = 0;
  Location where;  ///< position of the element in the source
};

/// One subpath: a chain of segments where each segment starts exactly where the previous ends.
struct ArtCurve {
  std::string id;           ///< shape id + "#" + subpath index, e.g. "leaf#0", "svg/path[3]#1"
  std::uint32_t shape = 0;  ///< index into Art::shapes
  std::vector<Segment> segments;
  /// True when the subpath was closed (Z, or a closed basic shape). A closed curve ends exactly
  /// at its start point (kerf adds the closing line when Z needs one).
  bool closed = false;
  /// True when the subpath was open but its shape is filled: SVG fills it as if closed by a
  /// straight line, so the reader adds that line as the last segment (a cut that bounds the
  /// fill, though not stroked) and sets `closed`.
  bool implied_close = false;
};

/// A document read into millimetres.
struct Art {
  std::vector<ArtShape> shapes;
  std::vector<ArtCurve> curves;  ///< in paint order (later curves are drawn on top)
  double width_mm = 0;           ///< viewport size, for previews and stock checks
  double height_mm = 0;
  std::vector<Warning> warnings;

  /// Total number of Bézier segments over all curves.
  std::size_t segment_count() const;
  /// Bounds of all control points (contains the drawing).
  Box control_bounds() const;
};

}  // namespace kerf
