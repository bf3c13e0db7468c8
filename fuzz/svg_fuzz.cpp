// SPDX-License-Identifier: GPL-3.0-or-later
// SVG document reader: any bytes give Art or an Error; Art always satisfies the model invariants,
// the writers turn it into valid text (UTF-8, no raw control characters; XML characters in the
// SVG preview) whatever bytes its ids and messages came from, and art_svg's plain SVG of it reads
// back as the same art, bit for bit.

#include <kerf/preview.h>
#include <kerf/report.h>
#include <kerf/svg.h>

#include "fuzz_util.h"
#include "../tests/art_check.h"

#include <cmath>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kerf::SvgOptions opt;
  opt.max_elements = 20000;
  opt.max_segments = 200000;
  const auto art = kerf::read_svg(std::string_view(reinterpret_cast<const char*>(data), size), opt);
  if (!art) {
    KERF_FUZZ_CHECK(!art.error().message.empty());
    return 0;
  }
  for (const auto& c : art->curves) {
    KERF_FUZZ_CHECK(!c.segments.empty());
    KERF_FUZZ_CHECK(c.shape < art->shapes.size());
    for (std::size_t k = 0; k < c.segments.size(); ++k) {
      const auto& s = c.segments[k];
      for (int i = 0; i <= s.degree(); ++i) {
        KERF_FUZZ_CHECK(kerf::is_finite(s.p[i]));
        KERF_FUZZ_CHECK(std::abs(s.p[i].x) <= opt.max_coordinate_mm && std::abs(s.p[i].y) <= opt.max_coordinate_mm);
      }
      if (k + 1 < c.segments.size()) KERF_FUZZ_CHECK(s.end() == c.segments[k + 1].start());
    }
    if (c.closed) KERF_FUZZ_CHECK(c.segments.back().end() == c.segments.front().start());
  }
  KERF_FUZZ_CHECK(art->segment_count() <= opt.max_segments);
  const kerf::Linework none;  // the writers without polylines: ids, paint, segments
  KERF_FUZZ_CHECK(kerf::fuzz::valid_text(kerf::flatten_report_json(*art, none), false));
  KERF_FUZZ_CHECK(kerf::fuzz::valid_text(kerf::flatten_preview_svg(*art, none), true));
  // What kerf read, written as plain SVG (art_svg), reads back as the same art, bit for bit.
  const std::string again = kerf::art_svg(*art);
  KERF_FUZZ_CHECK(kerf::fuzz::valid_text(again, true));
  const auto back = kerf::read_svg(again);
  KERF_FUZZ_CHECK(back.has_value());
  KERF_FUZZ_CHECK(kerf::test::art_difference(*art, *back).empty());
  return 0;
}
