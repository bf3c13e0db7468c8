// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Whether two Arts draw the same, bit for bit: the page, every curve's segments and flags, and
// the paint of each curve's shape. What art_svg's plain SVG must read back as; used by
// tests/corpus_test.cpp and fuzz/svg_fuzz.cpp.

#include <kerf/art.h>

#include <string>

namespace kerf::test {

/// The first difference between a and b, described; empty when they draw the same.
inline std::string art_difference(const Art& a, const Art& b) {
  if (a.width_mm != b.width_mm || a.height_mm != b.height_mm) return "the page differs";
  if (a.curves.size() != b.curves.size())
    return std::to_string(a.curves.size()) + " curves against " + std::to_string(b.curves.size());
  for (std::size_t k = 0; k < a.curves.size(); ++k) {
    const ArtCurve &x = a.curves[k], &y = b.curves[k];
    const std::string where = "curve " + x.id + ": ";
    if (!(x.segments == y.segments)) return where + "the segments differ";
    if (x.closed != y.closed || x.implied_close != y.implied_close) return where + "closed or implied_close differs";
    const Style &sx = a.shapes[x.shape].style, &sy = b.shapes[y.shape].style;
    if (!(sx.fill == sy.fill) || !(sx.stroke == sy.stroke) || sx.fill_rule != sy.fill_rule) return where + "the paint differs";
    if (sx.stroke && sx.stroke_width_mm != sy.stroke_width_mm) return where + "the stroke width differs";
  }
  return {};
}

}  // namespace kerf::test
