// SPDX-License-Identifier: GPL-3.0-or-later
// Gap snapping followed by the planar map, on random open and closed polylines decoded from the
// bytes and biased toward what snapping decides: ends a fraction of the gap from other strokes,
// ends on (or a few grid steps beside) another stroke's chord, coincident ends, small integers,
// repeats. Oracle: every junction closes (the vertex where the connector lands has an edge of the
// target curve), every end that touches another curve's chord as drawn is joined to it, inserted
// vertices stay on their chords, a gap moved by under a grid step changes nothing unless snap
// reported a borderline end, and the map and its pieces pass the invariants of
// planar_map_fuzz (Euler's formula, edges meeting only at shared end points, areas adding up).

#include <kerf/pieces.h>
#include <kerf/planar_map.h>
#include <kerf/snap.h>

#include "fuzz_util.h"
#include "../tests/map_check.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const double q = kerf::kGridQuantumMm;
  std::size_t i = 0;
  auto byte = [&]() -> std::uint8_t { return i < size ? data[i++] : 0; };
  static constexpr double kGaps[] = {0.0, 0.0025, 0.1, 0.5, 1.5};
  const double gap = kGaps[byte() % 5];
  kerf::Linework lw;
  lw.tolerance_mm = 0.001;
  double prev = 0;
  auto coord = [&]() {
    switch (byte() % 4) {
      case 0: return prev = static_cast<double>(byte() % 16);                                // small integers
      case 1: return prev = prev + q * static_cast<double>(static_cast<std::int8_t>(byte()));   // grid steps
      case 2: return prev = prev + gap * static_cast<double>(static_cast<std::int8_t>(byte())) / 64;  // within the gap
      default: return prev;                                                                    // repeats
    }
  };
  // A point on an earlier chord (optionally moved by grid steps or a fraction of the gap).
  auto on_chord = [&](kerf::Point& p) {
    std::vector<std::pair<kerf::Point, kerf::Point>> chords;
    for (const auto& pl : lw.polylines)
      for (std::size_t k = 0; k + 1 < pl.points.size(); ++k) chords.emplace_back(pl.points[k], pl.points[k + 1]);
    if (chords.empty()) return false;
    const auto& [a, b] = chords[byte() % chords.size()];
    const double u = byte() / 255.0;
    p = a + u * (b - a);
    const kerf::Vec2 d = b - a;
    const double len = kerf::length(d);
    const kerf::Vec2 n = len > 0 ? kerf::Vec2{-d.y / len, d.x / len} : kerf::Vec2{0, 0};
    const auto k = static_cast<std::int8_t>(byte());
    switch (byte() % 3) {
      case 0: break;                                          // on it, up to rounding
      case 1: p = p + (q * k / 8.0) * n; break;               // a few grid steps beside it
      default: p = p + (gap * k / 256.0) * n; break;          // within the gap
    }
    return true;
  };
  while (i < size && lw.polylines.size() < 24) {
    kerf::Polyline p;
    p.curve = static_cast<std::uint32_t>(lw.polylines.size());
    const int n = 2 + byte() % 4;
    for (int k = 0; k < n; ++k) {
      kerf::Point pt;
      if ((k == 0 || k == n - 1) && byte() % 2 == 0 && on_chord(pt)) {
      } else {
        const double x = coord(), y = coord();
        pt = {x, y};
      }
      p.points.push_back(pt);
      p.provenance.push_back({static_cast<std::uint32_t>(k), 0.0});  // as the flattener records joints
    }
    if (byte() % 4 == 0) {
      p.points.push_back(p.points.front());
      p.provenance.push_back({static_cast<std::uint32_t>(n - 1), 1.0});
      p.closed = true;
    } else {
      p.provenance.back() = {static_cast<std::uint32_t>(n - 2), 1.0};
    }
    lw.polylines.push_back(std::move(p));
  }
  kerf::SnapOptions so;
  so.gap_mm = gap;
  auto snapped = kerf::snap(lw, so);
  KERF_FUZZ_CHECK(snapped.has_value());  // the gaps above are all valid for this tolerance

  // No borderline end: rounding decided nothing, so a gap moved by under a grid step gives the
  // same junctions and the same linework.
  if (gap > 0 && snapped->borderline.empty())
    for (const double g : {gap - 0.45 * q, gap + 0.45 * q}) {
      so.gap_mm = g;
      const auto other = kerf::snap(lw, so);
      KERF_FUZZ_CHECK(other.has_value() && other->junctions.size() == snapped->junctions.size());
      for (std::size_t k = 0; k < other->junctions.size(); ++k) {
        const kerf::Junction &x = other->junctions[k], &y = snapped->junctions[k];
        KERF_FUZZ_CHECK(x.id == y.id && x.kind == y.kind && x.curves == y.curves && x.to == y.to);
      }
      KERF_FUZZ_CHECK(other->lines.polylines.size() == snapped->lines.polylines.size());
      for (std::size_t l = 0; l < other->lines.polylines.size(); ++l)
        KERF_FUZZ_CHECK(other->lines.polylines[l].points == snapped->lines.polylines[l].points);
    }

  // Inserted vertices: listed in order, on the chord between their neighbours.
  for (std::size_t l = 0; l < lw.polylines.size(); ++l) {
    const kerf::Polyline& pl = snapped->lines.polylines[l];
    KERF_FUZZ_CHECK(pl.points.size() == lw.polylines[l].points.size() + pl.on_chord.size());
    KERF_FUZZ_CHECK(pl.provenance.size() == pl.points.size());
    for (std::size_t k = 0; k < pl.on_chord.size(); ++k) {
      const std::uint32_t v = pl.on_chord[k];
      KERF_FUZZ_CHECK(v > 0 && v + 1 < pl.points.size() && (k == 0 || pl.on_chord[k - 1] < v));
      const kerf::Point p = pl.points[v];
      const double scale = 1 + std::abs(p.x) + std::abs(p.y);
      KERF_FUZZ_CHECK(kerf::distance_to_segment(p, pl.points[v - 1], pl.points[v + 1]) <= q + 1e-12 * scale);
    }
  }

  auto map = kerf::build_planar_map(snapped->lines);
  if (!map) return 0;  // e.g. too many crossings: a returned Error is acceptable
  KERF_FUZZ_CHECK(map->euler_defect() == 0);
  KERF_FUZZ_CHECK(kerf::test::validate_map_edges(*map).ok());

  std::map<std::pair<long long, long long>, std::uint32_t> vertex;
  for (std::uint32_t v = 0; v < map->vertices.size(); ++v)
    vertex[{std::llround(map->vertices[v].x / q), std::llround(map->vertices[v].y / q)}] = v;
  // The vertices the map may have given drawn point p: its own grid point, or one of the eight
  // around it (a point within 1/256 step of a pixel side may take a coincident point's grid
  // point in a neighbouring pixel: docs/planar_map.md, step 1).
  auto vertices_near = [&](kerf::Point p) {
    std::vector<std::int64_t> out;
    const long long gx = std::llround(p.x / q), gy = std::llround(p.y / q);
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy)
        if (const auto it = vertex.find({gx + dx, gy + dy}); it != vertex.end()) out.push_back(static_cast<std::int64_t>(it->second));
    return out;
  };
  // Whether vertex v has an edge drawn by a curve for which want(curve) holds (a connector of
  // one, with `connector`).
  auto has_edge_of = [&](std::int64_t v, auto&& want, bool connector = false) {
    for (const auto& e : map->edges) {
      if (static_cast<std::int64_t>(e.v0) != v && static_cast<std::int64_t>(e.v1) != v) continue;
      for (const auto& s : map->sources_of(e))
        if (s.connector == connector && want(s.curve)) return true;
    }
    return false;
  };
  auto drawn_somewhere = [&](std::uint32_t curve) {
    for (const auto& s : map->sources)
      if (!s.connector && s.curve == curve) return true;
    return false;
  };

  // Every junction closes: its connector lands on a vertex with an edge of the target curve
  // (unless the whole target collapsed below one grid step): some vertex the map may have given
  // `to` has an edge of the target curve and one of the end's connector (or is the end's own
  // vertex: a connector shorter than a grid step).
  for (const auto& j : snapped->junctions) {
    KERF_FUZZ_CHECK(j.curves.size() == 2 && j.curves[1] < lw.polylines.size());
    if (!drawn_somewhere(j.curves[1])) continue;
    const std::vector<std::int64_t> at = vertices_near(j.at);
    bool closes = false;
    for (const std::int64_t v : vertices_near(j.to))
      closes |= has_edge_of(v, [&](std::uint32_t c) { return c == j.curves[1]; }) &&
                (has_edge_of(v, [&](std::uint32_t c) { return c == j.curves[0]; }, true) || std::find(at.begin(), at.end(), v) != at.end());
    KERF_FUZZ_CHECK(closes);
  }
  // Every open end that touches a chord of another curve as drawn (well inside snap's quarter
  // grid step, and near no chord of its own polyline) is joined to some other curve.
  for (std::size_t l = 0; l < lw.polylines.size(); ++l) {
    const kerf::Polyline& pl = lw.polylines[l];
    if (pl.closed || pl.points.front() == pl.points.back()) continue;
    for (const kerf::Point end : {pl.points.front(), pl.points.back()}) {
      bool other = false, skip = false;  // skip: borderline, or near its own stroke
      for (std::size_t m = 0; m < lw.polylines.size(); ++m) {
        const auto& pts = lw.polylines[m].points;
        for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
          const double d = kerf::distance_to_segment(end, pts[k], pts[k + 1]);
          if (m == l) {
            if (d <= q / 4 && !(end == pts[k] || end == pts[k + 1])) skip = true;
          } else if (d <= q / 4) {
            // Borderline (snap may or may not count it, or the chord may vanish in the grid):
            // not checked.
            const bool clear = d <= q / 8 && kerf::distance(pts[k], pts[k + 1]) >= 4 * q;
            other |= clear;
            skip |= !clear;
          }
        }
      }
      if (!other || skip) continue;
      // The end's vertex: one the map may have given it with an edge of its own stroke (none:
      // the stroke collapsed into one pixel).
      bool own = false, joined = false;
      for (const std::int64_t v : vertices_near(end)) {
        if (!has_edge_of(v, [&](std::uint32_t c) { return c == pl.curve; })) continue;
        own = true;
        joined |= has_edge_of(v, [&](std::uint32_t c) { return c != pl.curve; });
      }
      KERF_FUZZ_CHECK(joined || !own);
    }
  }

  // Pieces: the art curves are the polylines' own chords (so run ends are refined on them).
  kerf::Art art;
  art.curves.resize(lw.polylines.size());
  for (std::size_t l = 0; l < lw.polylines.size(); ++l) {
    const auto& pts = lw.polylines[l].points;
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) art.curves[l].segments.push_back(kerf::Segment::line(pts[k], pts[k + 1]));
  }
  double enclosed = 0;
  for (const auto& c : map->faces[0].cycles) enclosed -= kerf::cycle_area(*map, c);
  double sum = 0;
  for (const auto& p : kerf::extract_pieces(*map, art, snapped->lines)) {
    sum += p.area;
    for (const auto& r : p.runs) KERF_FUZZ_CHECK(r.curve < art.curves.size() && r.t0 >= 0 && r.t0 <= 1 && r.t1 >= 0 && r.t1 <= 1);
  }
  KERF_FUZZ_CHECK(std::abs(sum - enclosed) <= 1e-9 * (1 + enclosed));
  return 0;
}
