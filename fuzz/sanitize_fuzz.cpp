// SPDX-License-Identifier: GPL-3.0-or-later
// Sanitize on planar maps of random segment sets (segment_sets.h: small integers, grid-step
// perturbations, repeats), with area, width and sliver thresholds from the first two bytes.
// Oracle: the sanitized map passes the planar-map invariants and its pieces add up; its edges
// are edges of the input map with the same sources; no edge has one face on both sides and no
// bounded face is below a threshold any more; the enclosed area drops by exactly the areas of
// the pieces reported dropped into the outside; every removal is of a known kind,
// consistent with the thresholds, at a vertex of the input map, naming real curves; and a
// second sanitize with the same options removes nothing.

#include <kerf/sanitize.h>

#include "segment_sets.h"

#include <algorithm>
#include <array>
#include <map>
#include <set>

namespace {

using kerf::PlanarMap;
using kerf::Point;

// Points and undirected edges as keys ordered lexicographically by their coordinates.
using PointKey = std::array<double, 2>;
using EdgeKey = std::array<double, 4>;
PointKey key(Point p) { return {p.x, p.y}; }
EdgeKey key(Point a, Point b) { return key(a) < key(b) ? EdgeKey{a.x, a.y, b.x, b.y} : EdgeKey{b.x, b.y, a.x, a.y}; }
EdgeKey key(const PlanarMap& m, const kerf::MapEdge& e) { return key(m.vertices[e.v0], m.vertices[e.v1]); }

double edge_length(const PlanarMap& m, std::uint32_t e) { return kerf::distance(m.vertices[m.edges[e].v0], m.vertices[m.edges[e].v1]); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kerf::fuzz::Bytes in{data, size};
  const std::uint8_t b0 = in.next(), b1 = in.next();
  static constexpr double kAreas[] = {0, 0, 0.01, 0.5, 2, 8, 32, 1e6};     // mm²
  static constexpr double kWidths[] = {0, 0, 1e-6, 0.01, 0.1, 0.5, 2, 1e6};  // mm
  static constexpr double kSlivers[] = {0, 0, 0.0025, 0.1, 0.5, 1.5, 4, 1e6};
  kerf::SanitizeOptions opt;
  opt.min_area_mm2 = kAreas[b0 & 7];
  opt.min_width_mm = kWidths[(b0 >> 3) & 7];
  opt.sliver_width_mm = kSlivers[b1 & 7];
  const kerf::Linework lw = kerf::fuzz::decode_segment_sets(in);
  auto built = kerf::build_planar_map(lw);
  if (!built) return 0;
  const PlanarMap& before = *built;
  const double enclosed_before = kerf::fuzz::check_map(before);

  const kerf::Sanitized out = kerf::sanitize(before, opt);
  const PlanarMap& after = out.map;
  const double enclosed_after = kerf::fuzz::check_map(after);
  kerf::fuzz::check_pieces(after, lw, enclosed_after);

  // Edges of the input map, with the same sources.
  std::map<EdgeKey, std::uint32_t> edges_before;
  for (std::uint32_t e = 0; e < before.edges.size(); ++e) edges_before.emplace(key(before, before.edges[e]), e);
  for (std::uint32_t e = 0; e < after.edges.size(); ++e) {
    const auto it = edges_before.find(key(after, after.edges[e]));
    KERF_FUZZ_CHECK(it != edges_before.end());
    const auto s0 = before.sources_of(it->second), s1 = after.sources_of(e);
    KERF_FUZZ_CHECK(std::equal(s0.begin(), s0.end(), s1.begin(), s1.end()));
    // Nothing dangles: every edge has a different face on each side.
    KERF_FUZZ_CHECK(after.half_face[2 * e] != after.half_face[2 * e + 1]);
  }

  // No bounded face is below a threshold (measured as sanitize defines them, sanitize.h). A face
  // of one curve is a drawn shape when its boundary has all of that curve's length in the input
  // map but for less than the sliver width.
  std::map<std::uint32_t, double> drawn;
  for (std::uint32_t e = 0; e < before.edges.size(); ++e)
    for (const auto& s : before.sources_of(e))
      if (!s.connector) drawn[s.curve] += edge_length(before, e);
  for (std::size_t f = 1; f < after.faces.size(); ++f) {
    double area = 0, perimeter = 0, length = 0;
    bool connector = false;
    std::set<std::uint32_t> curves;
    for (const auto& c : after.faces[f].cycles) {
      area += kerf::cycle_area(after, c);
      for (kerf::HalfEdge h : c) {
        perimeter += edge_length(after, h >> 1);
        for (const auto& s : after.sources_of(h >> 1)) {
          connector |= s.connector;
          curves.insert(s.curve);
          length += edge_length(after, h >> 1);
        }
      }
    }
    const double width = perimeter > 0 ? 2 * area / perimeter : 0.0;
    KERF_FUZZ_CHECK(!(area < opt.min_area_mm2));
    KERF_FUZZ_CHECK(!(width < opt.min_width_mm));
    const bool artefact = connector || curves.size() != 1 || drawn[*curves.begin()] - length > opt.sliver_width_mm;
    KERF_FUZZ_CHECK(!(width < opt.sliver_width_mm && artefact));
  }

  // Removals: known kinds consistent with the thresholds, at vertices of the input map, naming
  // curves of the input; the enclosed area lost is what was dropped into the outside (a piece's
  // size is its area when it was removed, with whatever had merged into it in earlier rounds).
  std::set<PointKey> vertices;
  for (const Point& v : before.vertices) vertices.insert(key(v));
  double dropped = 0;
  for (const auto& r : out.removed) {
    KERF_FUZZ_CHECK(vertices.count(key(r.at)) == 1);
    KERF_FUZZ_CHECK(!r.paths.empty());
    KERF_FUZZ_CHECK(std::is_sorted(r.curves.begin(), r.curves.end()) &&
                    std::adjacent_find(r.curves.begin(), r.curves.end()) == r.curves.end());
    for (std::uint32_t c : r.curves) KERF_FUZZ_CHECK(c < lw.polylines.size());
    if (r.kind == "dangling-edges") {
      double length = 0;
      for (const auto& p : r.paths) {
        KERF_FUZZ_CHECK(p.size() == 2);
        KERF_FUZZ_CHECK(edges_before.count(key(p[0], p[1])) == 1);
        length += kerf::distance(p[0], p[1]);
      }
      KERF_FUZZ_CHECK(std::abs(length - r.size) <= 1e-9 * (1 + length));
      continue;
    }
    KERF_FUZZ_CHECK(r.kind == "small-piece" || r.kind == "thin-piece" || r.kind == "sliver");
    if (r.kind == "small-piece") KERF_FUZZ_CHECK(r.size < opt.min_area_mm2);
    if (r.kind == "thin-piece") KERF_FUZZ_CHECK(r.width < opt.min_width_mm);
    if (r.kind == "sliver") KERF_FUZZ_CHECK(r.width < opt.sliver_width_mm);
    for (const Point& p : r.paths.front()) KERF_FUZZ_CHECK(vertices.count(key(p)) == 1);
    if (!r.merged) dropped += r.size;
  }
  const double lost = enclosed_before - enclosed_after, eps = 1e-9 * (1 + enclosed_before);
  KERF_FUZZ_CHECK(std::abs(lost - dropped) <= eps);

  // Nothing is left to remove.
  const kerf::Sanitized again = kerf::sanitize(after, opt);
  KERF_FUZZ_CHECK(again.removed.empty());
  KERF_FUZZ_CHECK(again.map.edges.size() == after.edges.size());
  return 0;
}
