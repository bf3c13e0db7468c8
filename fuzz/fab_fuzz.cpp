// SPDX-License-Identifier: GPL-3.0-or-later
// The fabrication job end to end (read, flatten, snap, planar map, sanitize, pieces, trimmed
// Béziers, report and SVG writers) on drawings written from the bytes: up to 12 paths of one or
// two subpaths of lines, quadratics and cubics, open or closed, filled in one of four colours or
// not, either fill rule, with coordinates biased as in segment_sets.h (small integers, values a
// few grid steps apart, repeats); the gap, sanitize thresholds, `filled_only` and the flattening
// tolerance from the first two bytes. Oracle: an Error, or a result passing tests/fab_check.h
// (map and pieces exact, areas adding up, runs and trimmed Béziers on the polygon, the fill
// uniform over each piece) whose JSON report and fab SVG are valid text.

#include <kerf/fabricate.h>
#include <kerf/preview.h>
#include <kerf/report.h>

#include "fuzz_util.h"
#include "segment_sets.h"
#include "../tests/fab_check.h"

#include <cstdio>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kerf::fuzz::Bytes in{data, size};
  const std::uint8_t b0 = in.next(), b1 = in.next();
  static constexpr double kGaps[] = {0, 0.0025, 0.1, 0.5, 1.5, 0, 0.1, 0.1};  // mm; 0.1 is the default
  static constexpr double kAreas[] = {0, 0, 0.01, 1};                          // mm²
  static constexpr double kWidths[] = {0, 0, 0.01, 0.2};                       // mm
  kerf::FabOptions o;
  o.snap.gap_mm = kGaps[b0 & 7];
  o.sanitize.min_area_mm2 = kAreas[(b0 >> 3) & 3];
  o.sanitize.min_width_mm = kWidths[(b0 >> 5) & 3];
  o.pieces.filled_only = (b0 >> 7) != 0;
  o.flatten_tolerance_mm = (b1 & 1) ? 0.01 : 0.001;
  const bool curves = (b1 & 2) != 0;

  kerf::fuzz::Coords coord{in};
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, " %.17g", v);
    return std::string(buf);
  };
  auto point = [&]() {
    const double x = coord.next(), y = coord.next();
    return num(x) + num(y);
  };
  static const char* const kFills[] = {"none", "#000000", "#ff0000", "#0000ff"};
  std::string svg = R"(<svg xmlns="http://www.w3.org/2000/svg" width="64mm" height="64mm" viewBox="0 0 64 64">)";
  for (int shapes = 0; in.more() && shapes < 12; ++shapes) {
    const std::uint8_t style = in.next();
    std::string d;
    const int subpaths = 1 + (style >> 4 & 1);
    for (int s = 0; s < subpaths; ++s) {
      d += "M" + point();
      const int n = 1 + in.next() % 4;
      for (int k = 0; k < n; ++k) {
        switch (in.next() % 3) {
          case 0: d += " L" + point(); break;
          case 1: d += " Q" + point() + point(); break;
          default: d += " C" + point() + point() + point(); break;
        }
      }
      if (in.next() % 2) d += " Z";
    }
    svg += "<path d=\"" + d + "\" fill=\"" + kFills[style & 3] + "\" fill-rule=\"" + ((style >> 2 & 1) ? "evenodd" : "nonzero") +
           "\" stroke=\"black\"/>";
  }
  svg += "</svg>";

  auto r = kerf::fabricate(svg, o);
  if (!r) return 0;
  const kerf::test::FabValidity v = kerf::test::check_fab(*r, "fab_fuzz", true, o.pieces.filled_only);
  if (!v.ok()) {  // the drawing and options, to reproduce with kerf fab
    std::fprintf(stderr, "gap %g min-area %g min-width %g filled-only %d tolerance %g\n%s\n", o.snap.gap_mm, o.sanitize.min_area_mm2,
                 o.sanitize.min_width_mm, o.pieces.filled_only ? 1 : 0, o.flatten_tolerance_mm, svg.c_str());
    for (std::size_t k = 0; k < v.problems.size() && k < 8; ++k) std::fprintf(stderr, "%s\n", v.problems[k].c_str());
  }
  KERF_FUZZ_CHECK(v.ok());
  KERF_FUZZ_CHECK(kerf::fuzz::valid_text(kerf::fab_report_json(*r), false));
  KERF_FUZZ_CHECK(kerf::fuzz::valid_text(kerf::fab_svg(*r, curves), true));
  return 0;
}
