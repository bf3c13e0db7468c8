// SPDX-License-Identifier: GPL-3.0-or-later
// Planar map on random segment sets decoded from the bytes, biased toward degeneracy: small
// integer coordinates (collinear, overlapping, shared end points), values a few grid steps
// apart (near-coincident, near-parallel) and repeats. Oracle: Euler's formula, every face cycle
// closed, outer cycles counter-clockwise, holes clockwise, piece areas adding up, and edges
// meeting only at shared end points (tests/map_check.h, exact).

#include <kerf/pieces.h>
#include <kerf/planar_map.h>

#include "fuzz_util.h"
#include "../tests/map_check.h"

#include <cmath>
#include <cstdint>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kerf::Linework lw;
  lw.tolerance_mm = 0.001;
  const double q = kerf::kGridQuantumMm;
  std::size_t i = 0;
  auto byte = [&]() -> std::uint8_t { return i < size ? data[i++] : 0; };
  double prev = 0;
  auto coord = [&]() {
    switch (byte() % 4) {
      case 0: return prev = static_cast<double>(byte() % 16);                     // small integers
      case 1: return prev = prev + q * static_cast<double>(static_cast<std::int8_t>(byte()));  // grid steps
      case 2: return prev;                                                          // repeats
      default: return prev = static_cast<double>(static_cast<std::int16_t>(byte() << 8 | byte())) / 256.0;
    }
  };
  while (i < size && lw.polylines.size() < 64) {
    kerf::Polyline p;
    p.curve = static_cast<std::uint32_t>(lw.polylines.size());
    const int n = 2 + byte() % 6;
    for (int k = 0; k < n; ++k) {
      const double x = coord(), y = coord();
      p.points.push_back({x, y});
      p.provenance.push_back({static_cast<std::uint32_t>(k == 0 ? 0 : k - 1), k == 0 ? 0.0 : 1.0});
    }
    if (byte() % 2) {
      p.points.push_back(p.points.front());
      p.provenance.push_back({static_cast<std::uint32_t>(n - 1), 1.0});
      p.closed = true;
    }
    lw.polylines.push_back(std::move(p));
  }
  auto map = kerf::build_planar_map(lw);
  if (!map) return 0;
  KERF_FUZZ_CHECK(map->euler_defect() == 0);
  // Edges meet only at shared end points (Euler's formula alone would not see a crossing).
  KERF_FUZZ_CHECK(kerf::test::validate_map_edges(*map).ok());
  double enclosed = 0;
  for (const auto& c : map->faces[0].cycles) {
    KERF_FUZZ_CHECK(kerf::cycle_area(*map, c) <= 0);
    enclosed -= kerf::cycle_area(*map, c);
  }
  for (std::size_t f = 1; f < map->faces.size(); ++f) {
    const auto& face = map->faces[f];
    KERF_FUZZ_CHECK(kerf::cycle_area(*map, face.cycles[0]) > 0);
    for (std::size_t c = 1; c < face.cycles.size(); ++c) KERF_FUZZ_CHECK(kerf::cycle_area(*map, face.cycles[c]) <= 0);
    for (const auto& cyc : face.cycles)
      for (std::size_t k = 0; k < cyc.size(); ++k) KERF_FUZZ_CHECK(map->to(cyc[k]) == map->from(cyc[(k + 1) % cyc.size()]));
  }
  for (const auto& v : map->vertices) KERF_FUZZ_CHECK(v.x / q == std::floor(v.x / q) && v.y / q == std::floor(v.y / q));
  kerf::Art art;  // no shapes: pieces without fill
  art.curves.resize(lw.polylines.size());
  for (auto& c : art.curves) c.segments.push_back(kerf::Segment::line({0, 0}, {1, 1}));
  double sum = 0;
  for (const auto& p : kerf::extract_pieces(*map, art, lw)) sum += p.area;
  KERF_FUZZ_CHECK(std::abs(sum - enclosed) <= 1e-9 * (1 + enclosed));
  return 0;
}
