// SPDX-License-Identifier: GPL-3.0-or-later
// Planar map on random segment sets decoded from the bytes, biased toward degeneracy: small
// integer coordinates (collinear, overlapping, shared end points), values a few grid steps
// apart (near-coincident, near-parallel) and repeats (segment_sets.h). Oracle: Euler's formula,
// every face cycle closed, outer cycles counter-clockwise, holes clockwise, piece areas adding
// up, and edges meeting only at shared end points (tests/map_check.h, exact).

#include "segment_sets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kerf::fuzz::Bytes in{data, size};
  const kerf::Linework lw = kerf::fuzz::decode_segment_sets(in);
  auto map = kerf::build_planar_map(lw);
  if (!map) return 0;
  const double enclosed = kerf::fuzz::check_map(*map);
  kerf::fuzz::check_pieces(*map, lw, enclosed);
  return 0;
}
