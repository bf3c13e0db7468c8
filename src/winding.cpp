// SPDX-License-Identifier: GPL-3.0-or-later
// Positive-winding regions of closed chains in the exact planar map (see winding.h).

#include "winding.h"

#include <kerf/planar_map.h>

#include "face_rings.h"

#include <queue>

namespace kerf::detail {

Expected<std::vector<Region>> positive_regions(const std::vector<std::vector<Point>>& rings, int min_winding) {
  Linework lw;
  lw.tolerance_mm = 0;
  for (std::size_t r = 0; r < rings.size(); ++r) {
    const auto& ring = rings[r];
    if (ring.size() < 2) continue;
    Polyline pl;
    pl.curve = static_cast<std::uint32_t>(r);
    pl.closed = true;
    const auto n = static_cast<std::uint32_t>(ring.size());
    // Provenance increases along the chain, so every edge knows the direction it was passed in.
    for (std::uint32_t k = 0; k < n; ++k) {
      pl.points.push_back(ring[k]);
      pl.provenance.push_back({k, 0.0});
    }
    pl.points.push_back(ring[0]);
    pl.provenance.push_back({n - 1, 1.0});
    lw.polylines.push_back(std::move(pl));
  }
  auto built = build_planar_map(lw);
  if (!built) return built.error();
  PlanarMap& map = *built;
  // Winding number of every face: 0 in the unbounded face; crossing an edge changes it by the
  // number of passes along that edge counted by direction (integers: this is topology).
  const std::size_t nf = map.faces.size(), ne = map.edges.size();
  std::vector<int> delta_of(ne, 0);
  std::vector<std::vector<std::uint32_t>> face_edges(nf);
  for (std::uint32_t e = 0; e < ne; ++e) {
    for (const EdgeSource& s : map.sources_of(e)) delta_of[e] += s.t1 > s.t0 ? 1 : -1;
    face_edges[map.half_face[2 * e]].push_back(e);
    face_edges[map.half_face[2 * e + 1]].push_back(e);
  }
  std::vector<int> wind(nf, 0);
  std::vector<char> seen(nf, 0);
  std::queue<std::uint32_t> todo;
  todo.push(0);
  seen[0] = 1;
  while (!todo.empty()) {
    const std::uint32_t f = todo.front();
    todo.pop();
    for (std::uint32_t e : face_edges[f]) {
      const std::uint32_t left = map.half_face[2 * e], right = map.half_face[2 * e + 1];
      const std::uint32_t g = left == f ? right : left;
      if (seen[g]) continue;
      seen[g] = 1;
      wind[g] = g == left ? wind[f] + delta_of[e] : wind[f] - delta_of[e];
      todo.push(g);
    }
  }
  // Keep the edges between kept (winding >= min_winding) and other faces; rebuild; positive faces are the result.
  std::vector<MapEdge> keep;
  std::vector<char> left_positive;
  for (std::uint32_t e = 0; e < ne; ++e) {
    const bool l = wind[map.half_face[2 * e]] >= min_winding, r = wind[map.half_face[2 * e + 1]] >= min_winding;
    if (l == r) continue;
    keep.push_back(std::move(map.edges[e]));
    left_positive.push_back(l);
  }
  map.edges = std::move(keep);
  rebuild_topology(map);
  std::vector<Region> out;
  FaceRings face_rings(map);
  for (std::uint32_t f = 1; f < map.faces.size(); ++f) {
    const HalfEdge h = map.faces[f].cycles[0][0];
    const bool positive = h & 1 ? !left_positive[h >> 1] : left_positive[h >> 1];
    if (!positive) continue;
    std::vector<double> areas;
    const auto face = face_rings(f, areas);
    if (face.empty()) continue;
    Region reg;
    for (std::size_t r = 0; r < face.size(); ++r) {
      std::vector<Point> pts;
      pts.reserve(face[r].size());
      for (HalfEdge x : face[r]) pts.push_back(map.vertices[map.from(x)]);
      (r == 0 ? reg.outer : reg.holes.emplace_back()) = std::move(pts);
      reg.area += areas[r];
    }
    out.push_back(std::move(reg));
  }
  return out;
}

}  // namespace kerf::detail
