// SPDX-License-Identifier: GPL-3.0-or-later
// Fit offsets, morphology and machinability checks on random pieces: closed polygons decoded
// from the bytes (small integers, near-coincident values a few grid steps apart, repeats) are
// arranged, offset by a fit from the bytes and checked with a bit from the bytes. Oracle: the
// offsets pass kerf's own signed-distance validation, the closing contains the cut and the
// opening lies inside it (up to the output grid), and every unreachable finding is deeper than
// the limit and names an art curve. The only acceptable failure is a returned Error.

#include <kerf/machining.h>
#include <kerf/morphology.h>
#include <kerf/offset.h>
#include <kerf/pieces.h>
#include <kerf/planar_map.h>

#include "fuzz_util.h"
#include "machining_oracle.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace {
double perimeter(const std::vector<kerf::Point>& r) {
  double l = 0;
  for (std::size_t k = 0; k < r.size(); ++k) l += kerf::distance(r[k], r[(k + 1) % r.size()]);
  return l;
}
double total_area(const std::vector<kerf::Region>& rs) {
  double a = 0;
  for (const auto& r : rs) a += r.area;
  return a;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::size_t i = 0;
  auto byte = [&]() -> std::uint8_t { return i < size ? data[i++] : 0; };
  const double q = kerf::kGridQuantumMm;
  const double fit = 0.05 + 0.05 * (byte() % 8);
  const double bit = 0.5 + 0.5 * (byte() % 8);
  double prev = 0;
  auto coord = [&]() {
    switch (byte() % 4) {
      case 0: return prev = static_cast<double>(byte() % 24);
      case 1: return prev = prev + q * static_cast<double>(static_cast<std::int8_t>(byte()));
      case 2: return prev;
      default: return prev = static_cast<double>(byte()) / 8.0;
    }
  };
  kerf::Linework lw;
  lw.tolerance_mm = 0.001;
  kerf::Art art;
  while (i < size && lw.polylines.size() < 5) {
    kerf::Polyline p;
    p.curve = static_cast<std::uint32_t>(lw.polylines.size());
    p.closed = true;
    kerf::ArtCurve curve;
    curve.closed = true;
    const int n = 3 + byte() % 4;
    for (int k = 0; k < n; ++k) {
      const double x = coord(), y = coord();
      p.points.push_back({x, y});
      p.provenance.push_back({static_cast<std::uint32_t>(k), 0.0});
    }
    for (int k = 0; k < n; ++k) curve.segments.push_back(kerf::Segment::line(p.points[k], p.points[(k + 1) % n]));
    p.points.push_back(p.points.front());
    p.provenance.push_back({static_cast<std::uint32_t>(n - 1), 1.0});
    lw.polylines.push_back(std::move(p));
    art.curves.push_back(std::move(curve));
  }
  auto map = kerf::build_planar_map(lw);
  if (!map) return 0;
  const auto pieces = kerf::extract_pieces(*map, art, lw);
  kerf::OffsetOptions oo;
  oo.fit_mm = fit;
  auto off = kerf::offset_pieces(pieces, oo);
  if (!off) return 0;
  const kerf::OffsetReport rep = kerf::validate_offsets(pieces, off->cuts, fit);
  KERF_FUZZ_CHECK(rep.ok());
  const double tol = 0.01;  // coarse disk polygons keep one execution cheap under the sanitizers
  for (const auto& c : off->cuts) {
    const std::vector<kerf::Region> cut{{c.outer, c.holes, c.area}};
    auto k = kerf::closing(cut, bit / 2, tol);
    auto o = kerf::opening(cut, bit / 4, tol);
    KERF_FUZZ_CHECK(k && o);
    auto missing = kerf::difference(cut, *k);
    auto extra = kerf::difference(*o, cut);
    KERF_FUZZ_CHECK(missing && extra);
    // Containment holds up to the output grid: each operation rounds onto it once, so where
    // the closing's (opening's) boundary runs along the cut it may sit a grid step or two off.
    double len = perimeter(c.outer);
    for (const auto& h : c.holes) len += perimeter(h);
    const double slack = 4 * q * len + 1e-12;
    KERF_FUZZ_CHECK(total_area(*missing) <= slack);
    KERF_FUZZ_CHECK(total_area(*extra) <= slack);
  }
  kerf::CheckOptions co;
  co.min_feature_mm = bit / 2;
  co.arc_tolerance_mm = tol;
  co.fit_mm = fit;
  co.compensate = byte() % 2 == 1;
  auto checks = kerf::check_machinability(art, pieces, off->cuts, kerf::Tool{bit}, kerf::Stock{10, 10, 1}, co);
  KERF_FUZZ_CHECK(checks.has_value());
  for (const auto& is : checks->issues) {
    if (is.kind == "fragile") {
      kerf::fuzz::check_fragile(is, off->cuts, co.min_feature_mm, art.curves.size());
      continue;
    }
    if (is.kind != "unreachable") continue;
    KERF_FUZZ_CHECK(is.measured > co.max_deviation_mm);
    KERF_FUZZ_CHECK(!is.curves.empty());
    for (const auto& s : is.curves) KERF_FUZZ_CHECK(s.curve < art.curves.size() && s.t0 >= 0 && s.t1 <= 1);
  }
  return 0;
}
