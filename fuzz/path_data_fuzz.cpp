// SPDX-License-Identifier: GPL-3.0-or-later
// Path-data parser: never crashes, errors point inside the input, segments chain exactly.

#include <kerf/path_data.h>

#include "fuzz_util.h"

#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view d(reinterpret_cast<const char*>(data), size);
  kerf::PathDataOptions opt;
  opt.max_segments = 100000;
  const auto pd = kerf::parse_path_data(d, opt);
  if (pd.error) KERF_FUZZ_CHECK(pd.error->offset <= size);
  std::size_t n = 0;
  for (const auto& sp : pd.subpaths) {
    for (std::size_t k = 0; k < sp.segments.size(); ++k) {
      KERF_FUZZ_CHECK(!sp.segments[k].is_point());
      if (k + 1 < sp.segments.size()) KERF_FUZZ_CHECK(sp.segments[k].end() == sp.segments[k + 1].start());
    }
    if (sp.closed && !sp.segments.empty()) KERF_FUZZ_CHECK(sp.segments.back().end() == sp.segments.front().start());
    n += sp.segments.size();
  }
  KERF_FUZZ_CHECK(n <= opt.max_segments);
  return 0;
}
