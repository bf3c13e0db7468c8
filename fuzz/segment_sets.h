// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Random segment sets for the planar-map targets (planar_map_fuzz, sanitize_fuzz; fab_fuzz takes
// its coordinates from here too), and the map invariants both check. Decoding is biased toward
// degeneracy: small integer coordinates (collinear, overlapping, shared end points), values a
// few grid steps apart (near-coincident, near-parallel) and repeats.

#include <kerf/flatten.h>
#include <kerf/pieces.h>
#include <kerf/planar_map.h>

#include "fuzz_util.h"
#include "../tests/map_check.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace kerf::fuzz {

/// The fuzz bytes, read one at a time; zeros past the end.
struct Bytes {
  const std::uint8_t* data;
  std::size_t size;
  std::size_t i = 0;
  std::uint8_t next() { return i < size ? data[i++] : 0; }
  bool more() const { return i < size; }
};

/// Coordinates biased toward degeneracy, from the bytes: small integers (collinear,
/// overlapping, shared end points), the previous value moved by a few grid steps (near-coincident,
/// near-parallel), the previous value again, or any multiple of 1/256 mm in [-128, 128).
struct Coords {
  Bytes& in;
  double prev = 0;
  double next() {
    switch (in.next() % 4) {
      case 0: return prev = static_cast<double>(in.next() % 16);
      case 1: return prev = prev + kGridQuantumMm * static_cast<double>(static_cast<std::int8_t>(in.next()));
      case 2: return prev;
      default: {
        const int hi = in.next();
        return prev = static_cast<double>(static_cast<std::int16_t>(hi << 8 | in.next())) / 256.0;
      }
    }
  }
};

/// Up to 64 polylines of 2-7 vertices, each closed or not, from the rest of the bytes; vertex k
/// has provenance (k - 1, 1) (the first (0, 0)), so edge sources carry the polylines' parameters.
inline Linework decode_segment_sets(Bytes& in) {
  Linework lw;
  lw.tolerance_mm = 0.001;
  Coords coord{in};
  while (in.more() && lw.polylines.size() < 64) {
    Polyline p;
    p.curve = static_cast<std::uint32_t>(lw.polylines.size());
    const int n = 2 + in.next() % 6;
    for (int k = 0; k < n; ++k) {
      const double x = coord.next(), y = coord.next();
      p.points.push_back({x, y});
      p.provenance.push_back({static_cast<std::uint32_t>(k == 0 ? 0 : k - 1), k == 0 ? 0.0 : 1.0});
    }
    if (in.next() % 2) {
      p.points.push_back(p.points.front());
      p.provenance.push_back({static_cast<std::uint32_t>(n - 1), 1.0});
      p.closed = true;
    }
    lw.polylines.push_back(std::move(p));
  }
  return lw;
}

/// Checks a planar map's invariants and returns the area it encloses: Euler's formula, edges
/// meeting only at shared end points (exact, tests/map_check.h: Euler's formula alone would not
/// see two edges crossing), every face cycle closed, outer cycles counter-clockwise, holes
/// clockwise, vertices on the grid.
inline double check_map(const PlanarMap& map) {
  KERF_FUZZ_CHECK(map.euler_defect() == 0);
  KERF_FUZZ_CHECK(test::validate_map_edges(map).ok());
  double enclosed = 0;
  for (const auto& c : map.faces[0].cycles) {
    KERF_FUZZ_CHECK(cycle_area(map, c) <= 0);
    enclosed -= cycle_area(map, c);
  }
  for (std::size_t f = 1; f < map.faces.size(); ++f) {
    const auto& face = map.faces[f];
    KERF_FUZZ_CHECK(cycle_area(map, face.cycles[0]) > 0);
    for (std::size_t c = 1; c < face.cycles.size(); ++c) KERF_FUZZ_CHECK(cycle_area(map, face.cycles[c]) <= 0);
    for (const auto& cyc : face.cycles)
      for (std::size_t k = 0; k < cyc.size(); ++k) KERF_FUZZ_CHECK(map.to(cyc[k]) == map.from(cyc[(k + 1) % cyc.size()]));
  }
  const double q = map.quantum_mm;
  for (const auto& v : map.vertices) KERF_FUZZ_CHECK(v.x / q == std::floor(v.x / q) && v.y / q == std::floor(v.y / q));
  return enclosed;
}

/// The pieces of the map add up to the area it encloses (art without shapes: pieces without fill).
inline void check_pieces(const PlanarMap& map, const Linework& lw, double enclosed) {
  Art art;
  art.curves.resize(lw.polylines.size());
  for (auto& c : art.curves) c.segments.push_back(Segment::line({0, 0}, {1, 1}));
  double sum = 0;
  for (const auto& p : extract_pieces(map, art, lw)) sum += p.area;
  KERF_FUZZ_CHECK(std::abs(sum - enclosed) <= 1e-9 * (1 + enclosed));
}

}  // namespace kerf::fuzz
