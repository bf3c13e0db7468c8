// SPDX-License-Identifier: GPL-3.0-or-later
// Positive-winding regions of closed chains in the exact planar map (see winding.h).

#include "winding.h"

#include <kerf/planar_map.h>

#include "face_rings.h"

#include <algorithm>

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
  for (std::uint32_t e = 0; e < ne; ++e)
    for (const EdgeSource& s : map.sources_of(e)) delta_of[e] += s.t1 > s.t0 ? 1 : -1;
  // Breadth-first over faces across their boundary half-edges: face f lies left of each half-edge
  // h of its cycles, the twin's face on the other side; passing from left to right along edge e
  // (h = 2e) subtracts e's passes, from right to left (h = 2e + 1) adds them.
  std::vector<int> wind(nf, 0);
  std::vector<char> seen(nf, 0);
  std::vector<std::uint32_t> todo{0};
  seen[0] = 1;
  for (std::size_t next = 0; next < todo.size(); ++next) {
    const std::uint32_t f = todo[next];
    for (const auto& cycle : map.faces[f].cycles)
      for (HalfEdge h : cycle) {
        const std::uint32_t g = map.half_face[h ^ 1];
        if (seen[g]) continue;
        seen[g] = 1;
        wind[g] = h & 1 ? wind[f] + delta_of[h >> 1] : wind[f] - delta_of[h >> 1];
        todo.push_back(g);
      }
  }
  // The result's boundary: the edges between kept (winding >= min_winding) and other faces.
  // Kept faces joined across the other edges form the regions. Their boundary cycles are traced
  // in this map, with no second build: from a boundary half-edge, turn clockwise around its head
  // past edges inside the region to the next boundary half-edge (the rotation of the map without
  // those edges). Cycles with the region on their left and positive area are outer boundaries,
  // the others its holes.
  std::vector<char> kept(nf);
  for (std::uint32_t f = 0; f < nf; ++f) kept[f] = wind[f] >= min_winding;
  auto boundary = [&](HalfEdge h) { return kept[map.half_face[h]] != kept[map.half_face[h ^ 1]]; };
  std::vector<std::uint32_t> parent(nf);
  for (std::uint32_t f = 0; f < nf; ++f) parent[f] = f;
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::uint32_t e = 0; e < ne; ++e)
    if (!boundary(2 * e) && kept[map.half_face[2 * e]]) parent[find(map.half_face[2 * e])] = find(map.half_face[2 * e + 1]);
  struct Cycles {
    HalfEdge first = UINT32_MAX;  // smallest half-edge of the outer cycle: the output order
    std::vector<std::vector<HalfEdge>> outer, holes;
  };
  std::vector<Cycles> regions;
  std::vector<std::uint32_t> region_of(nf, UINT32_MAX);
  std::vector<char> done(2 * ne, 0);
  for (HalfEdge h0 = 0; h0 < 2 * ne; ++h0) {
    if (done[h0] || !kept[map.half_face[h0]] || !boundary(h0)) continue;
    std::vector<HalfEdge> c;
    HalfEdge h = h0;
    do {
      done[h] = 1;
      c.push_back(h);
      HalfEdge g = map.half_next[h];
      while (!boundary(g)) g = map.half_next[g ^ 1];
      h = g;
    } while (h != h0);
    const std::uint32_t root = find(map.half_face[h0]);
    if (region_of[root] == UINT32_MAX) region_of[root] = static_cast<std::uint32_t>(regions.size()), regions.emplace_back();
    Cycles& r = regions[region_of[root]];
    if (cycle_area(map, c) > 0) {
      r.first = std::min(r.first, h0);  // h0 is the cycle's smallest half-edge
      r.outer.push_back(std::move(c));
    } else {
      r.holes.push_back(std::move(c));
    }
  }
  std::sort(regions.begin(), regions.end(), [](const Cycles& x, const Cycles& y) { return x.first < y.first; });
  std::vector<Region> out;
  FaceRings face_rings(map);
  for (Cycles& r : regions) {
    std::vector<std::vector<HalfEdge>> cycles = std::move(r.outer);
    for (auto& hole : r.holes) cycles.push_back(std::move(hole));
    std::vector<double> areas;
    const auto face = face_rings(cycles, areas);
    if (face.empty()) continue;
    Region reg;
    for (std::size_t k = 0; k < face.size(); ++k) {
      std::vector<Point> pts;
      pts.reserve(face[k].size());
      for (HalfEdge x : face[k]) pts.push_back(map.vertices[map.from(x)]);
      (k == 0 ? reg.outer : reg.holes.emplace_back()) = std::move(pts);
      reg.area += areas[k];
    }
    out.push_back(std::move(reg));
  }
  return out;
}

}  // namespace kerf::detail
