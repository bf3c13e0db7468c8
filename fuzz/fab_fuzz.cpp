// SPDX-License-Identifier: GPL-3.0-or-later
// The fabrication job end to end (read, flatten, snap, planar map, sanitize, pieces, trimmed
// Béziers, fit offsets, machinability checks, report and SVG writers) on drawings written from the
// bytes: up to 12 paths of one or two subpaths of lines, quadratics and cubics, open or closed,
// filled in one of four colours or not, either fill rule, with coordinates biased as in
// segment_sets.h (small integers, values a few grid steps apart, repeats); the gap, sanitize
// thresholds, `filled_only` and the flattening tolerance, and fit offsets and machinability checks
// (bit, δ, minimum feature and area, compensation) from the first two bytes. Oracle: an Error for a
// work limit or for the options (a gap not above twice the tolerance), or a result passing
// tests/fab_check.h (map and pieces exact, areas adding up, runs and trimmed Béziers on the
// polygon, the fill uniform over each piece), with no offset-validation finding, unreachable
// findings deeper than the limit, concave radii finite and below the bit's, fragile findings
// narrower than the minimum feature and on a cut of their piece, every span on an art curve,
// whose JSON report and SVGs are
// valid text, whose report (nlohmann-json) and fab SVG (kerf's reader) read back as the very pieces
// and cuts and whose art-issues SVG reads back.

#include <kerf/fabricate.h>
#include <kerf/preview.h>
#include <kerf/report.h>

#include "fuzz_util.h"
#include "machining_oracle.h"
#include "segment_sets.h"
#include "../tests/fab_check.h"
#include "../tests/report_check.h"

#include <cmath>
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
  // A quarter of the inputs each: no offsets or checks; fit offsets; checks on the pieces; both
  // (with compensation on half of those). Coarse disks keep an execution cheap.
  o.fit = (b1 & 4) != 0;
  o.offset.fit_mm = 0.05 + 0.05 * ((b1 >> 5) & 3);
  o.check = (b1 & 8) != 0;
  o.tool.diameter_mm = 0.5 + 0.5 * ((b1 >> 5) & 7);
  o.stock = kerf::Stock{20, 30, 1};
  o.checks.min_feature_mm = (b1 & 16) ? o.tool.diameter_mm / 2 : 0;
  o.checks.min_area_mm2 = (b1 & 16) ? 0.5 : 0;
  o.checks.arc_tolerance_mm = 0.01;
  o.checks.compensate = o.fit && (b1 & 16) != 0;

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
  if (!r) {
    // The drawing is well-formed SVG with small finite coordinates, so the only errors it may
    // get are a work limit, or the options' own: a gap not above twice the flattening tolerance.
    const kerf::ErrorKind k = r.error().kind;
    const bool options = k == kerf::ErrorKind::InvalidArgument && o.snap.gap_mm > 0 && o.snap.gap_mm <= 2 * o.flatten_tolerance_mm;
    if (!options && k != kerf::ErrorKind::LimitExceeded) std::fprintf(stderr, "unexpected error: %s\n%s\n", r.error().describe().c_str(), svg.c_str());
    KERF_FUZZ_CHECK(options || k == kerf::ErrorKind::LimitExceeded);
    return 0;
  }
  const kerf::test::FabValidity v = kerf::test::check_fab(*r, "fab_fuzz", true, o.pieces.filled_only);
  if (!v.ok()) {  // the drawing and options, to reproduce with kerf fab
    std::fprintf(stderr, "gap %g min-area %g min-width %g filled-only %d tolerance %g\n%s\n", o.snap.gap_mm, o.sanitize.min_area_mm2,
                 o.sanitize.min_width_mm, o.pieces.filled_only ? 1 : 0, o.flatten_tolerance_mm, svg.c_str());
    for (std::size_t k = 0; k < v.problems.size() && k < 8; ++k) std::fprintf(stderr, "%s\n", v.problems[k].c_str());
  }
  KERF_FUZZ_CHECK(v.ok());
  // Offsets: none of offset validation's findings (signed distances, neighbour gaps, overlaps).
  for (const auto& is : r->issues) {
    const bool validation = is.kind == "outside-piece" || is.kind == "too-close" || is.kind == "not-at-fit" ||
                            is.kind == "neighbour-gap" || is.kind == "overlap" || is.kind == "self-intersection";
    if (validation) std::fprintf(stderr, "offset validation: %s at %.17g %.17g, piece %u\n", is.kind.c_str(), is.at.x, is.at.y, is.piece);
    KERF_FUZZ_CHECK(!validation);
  }
  // Checks: each unreachable finding deeper than the limit, each concave span's radius finite and
  // below the bit's, each fragile finding narrower than the minimum feature and on a cut of its
  // piece (the cuts checked: the fit's, or the pieces' outlines), every finding's spans on art
  // curves.
  const std::vector<kerf::Cut> checked = o.fit ? r->cuts : kerf::outline_cuts(r->pieces);
  for (const auto& is : r->machining.issues) {
    if (is.kind == "fragile") kerf::fuzz::check_fragile(is, checked, o.checks.min_feature_mm, r->art.curves.size());
    if (is.kind == "unreachable") KERF_FUZZ_CHECK(is.measured > o.checks.max_deviation_mm && !is.curves.empty());
    if (is.kind == "concave-curvature") KERF_FUZZ_CHECK(std::isfinite(is.measured) && is.measured >= 0 && is.measured < is.limit && is.curves.size() == 1);
    for (const auto& c : is.curves) KERF_FUZZ_CHECK(c.curve < r->art.curves.size() && c.t0 >= 0 && c.t0 <= 1 && c.t1 >= 0 && c.t1 <= 1);
  }
  // Writers: valid text; the report (an independent JSON parser) and the fab SVG (kerf's reader)
  // read back as the very pieces and cuts; the art-issues SVG reads back.
  const std::string report = kerf::fab_report_json(*r);
  KERF_FUZZ_CHECK(kerf::fuzz::valid_text(report, false));
  const std::vector<std::string> read = kerf::test::check_report_reads_back(*r, report, "fab_fuzz");
  for (std::size_t k = 0; k < read.size() && k < 8; ++k) std::fprintf(stderr, "%s\n", read[k].c_str());
  KERF_FUZZ_CHECK(read.empty());
  const std::string sheet = kerf::fab_svg(*r, false);
  KERF_FUZZ_CHECK(kerf::fuzz::valid_text(sheet, true));
  if (curves) KERF_FUZZ_CHECK(kerf::fuzz::valid_text(kerf::fab_svg(*r, true), true));
  const kerf::test::FabValidity back = kerf::test::check_fab_svg_reads_back(*r, sheet, "fab_fuzz");
  for (std::size_t k = 0; k < back.problems.size() && k < 8; ++k) std::fprintf(stderr, "%s\n", back.problems[k].c_str());
  KERF_FUZZ_CHECK(back.ok());
  if (o.check) {
    const std::string issues = kerf::art_issues_svg(*r);
    KERF_FUZZ_CHECK(kerf::fuzz::valid_text(issues, true));
    KERF_FUZZ_CHECK(kerf::read_svg(issues).has_value());
  }
  return 0;
}
