// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/sanitize.h>

#include "large_alloc.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace kerf {
namespace {

double edge_length(const PlanarMap& m, std::uint32_t e) {
  return distance(m.vertices[m.edges[e].v0], m.vertices[m.edges[e].v1]);
}

void collect_curves(const PlanarMap& m, std::uint32_t e, std::vector<std::uint32_t>& out) {
  for (const auto& s : m.sources_of(e)) out.push_back(s.curve);
}

void sort_unique(std::vector<std::uint32_t>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

// Removes edges with the same face on both sides; reports them grouped into connected chains.
bool remove_dangling(PlanarMap& m, std::vector<Removal>& removed) {
  std::vector<std::uint32_t> dead;
  for (std::uint32_t e = 0; e < m.edges.size(); ++e)
    if (m.half_face[2 * e] == m.half_face[2 * e + 1]) dead.push_back(e);
  if (dead.empty()) return false;
  // Group by shared vertices.
  std::vector<std::uint32_t> parent(m.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::uint32_t e : dead) parent[find(m.edges[e].v0)] = find(m.edges[e].v1);
  std::map<std::uint32_t, Removal> groups;
  for (std::uint32_t e : dead) {
    Removal& r = groups[find(m.edges[e].v0)];
    if (r.kind.empty()) {
      r.kind = "dangling-edges";
      r.at = m.vertices[std::min(m.edges[e].v0, m.edges[e].v1)];
    }
    r.size += edge_length(m, e);
    collect_curves(m, e, r.curves);
    r.paths.push_back({m.vertices[m.edges[e].v0], m.vertices[m.edges[e].v1]});
  }
  for (auto& [k, r] : groups) {
    sort_unique(r.curves);
    removed.push_back(std::move(r));
  }
  std::vector<char> is_dead(m.edges.size(), 0);
  for (std::uint32_t e : dead) is_dead[e] = 1;
  std::vector<MapEdge> keep;
  keep.reserve(m.edges.size() - dead.size());
  for (std::uint32_t e = 0; e < m.edges.size(); ++e)
    if (!is_dead[e]) keep.push_back(std::move(m.edges[e]));
  m.edges = std::move(keep);
  rebuild_topology(m);
  return true;
}

// Each curve's length in the map, summed over its edges (an edge drawn twice by one curve counts
// twice). Stretches that collapsed on the grid (a closing segment of 10⁻¹⁴ mm left by relative
// coordinates that add back to the start) have none.
std::vector<double> curve_lengths(const PlanarMap& m) {
  std::vector<double> len;
  for (std::uint32_t e = 0; e < m.edges.size(); ++e)
    for (const EdgeSource& s : m.sources_of(e)) {
      if (s.connector) continue;
      if (s.curve >= len.size()) len.resize(s.curve + 1, 0.0);
      len[s.curve] += edge_length(m, e);
    }
  return len;
}

// Merges faces below the thresholds into their best neighbour; returns false when none is.
// `drawn`: curve_lengths of the map sanitize was given (before its tails were removed).
bool merge_small(PlanarMap& m, const SanitizeOptions& opt, const std::vector<double>& drawn, std::vector<Removal>& removed) {
  const std::size_t nf = m.faces.size();
  std::vector<double> area(nf, 0), perimeter(nf, 0);
  for (std::size_t f = 1; f < nf; ++f) {
    for (const auto& c : m.faces[f].cycles) {
      area[f] += cycle_area(m, c);
      for (HalfEdge h : c) perimeter[f] += edge_length(m, h >> 1);
    }
  }
  auto width = [&](std::size_t f) { return perimeter[f] > 0 ? 2 * area[f] / perimeter[f] : 0.0; };
  // A face that could be an artefact rather than a drawn shape: bounded by two or more curves,
  // or by a junction connector, or by only part of a single curve (a stroke doubling back or
  // crossing itself). A shape drawn as one closed curve has all of that curve on its boundary
  // but for stretches shorter than the sliver width in all (tiny loops where the curve crosses
  // itself, stretches collapsed on the grid): what the snapping gap would join anyway.
  auto artefact = [&](std::size_t f) {
    std::vector<std::uint32_t> cs;
    double length = 0;
    for (const auto& c : m.faces[f].cycles)
      for (HalfEdge h : c)
        for (const auto& s : m.sources_of(h >> 1)) {
          if (s.connector) return true;
          cs.push_back(s.curve);
          length += edge_length(m, h >> 1);
        }
    sort_unique(cs);
    return cs.size() != 1 || drawn[cs[0]] - length > opt.sliver_width_mm;
  };
  std::vector<std::uint32_t> bad;
  std::vector<char> sliver(nf, 0);
  for (std::uint32_t f = 1; f < nf; ++f) {
    if (area[f] < opt.min_area_mm2 || width(f) < opt.min_width_mm) {
      bad.push_back(f);
    } else if (width(f) < opt.sliver_width_mm && artefact(f)) {
      bad.push_back(f);
      sliver[f] = 1;
    }
  }
  if (bad.empty()) return false;
  std::sort(bad.begin(), bad.end(), [&](std::uint32_t a, std::uint32_t b) { return area[a] < area[b] || (area[a] == area[b] && a < b); });
  std::vector<std::uint32_t> group(nf);
  std::iota(group.begin(), group.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (group[x] != x) x = group[x] = group[group[x]];
    return x;
  };
  std::vector<std::pair<std::uint32_t, std::size_t>> decided;  // (face, its removal)
  for (std::uint32_t f : bad) {
    std::map<std::uint32_t, double> shared;
    bool outside = false;  // f borders the unbounded face (or what has been dropped into it)
    for (const auto& c : m.faces[f].cycles)
      for (HalfEdge h : c) {
        const std::uint32_t g = find(m.half_face[h ^ 1]);
        if (g == find(0)) outside = true;
        else if (g != find(f)) shared[g] += edge_length(m, h >> 1);
      }
    // Every neighbour of f has merged into f this round: f and they are one face in the next,
    // which decides where it goes. (Dropping f would drop them too, though together they may be
    // below no threshold; or, where they border no outside, move nothing and only misreport it.)
    if (shared.empty() && !outside) continue;
    std::uint32_t best = 0;
    double best_len = -1;
    for (const auto& [g, len] : shared)
      if (len > best_len) best = g, best_len = len;
    Removal r;
    r.kind = sliver[f] ? "sliver" : area[f] < opt.min_area_mm2 ? "small-piece" : "thin-piece";
    r.at = m.vertices[m.from(m.faces[f].cycles[0][0])];
    r.size = area[f];
    r.width = width(f);
    for (const auto& c : m.faces[f].cycles)
      for (HalfEdge h : c) collect_curves(m, h >> 1, r.curves);
    sort_unique(r.curves);
    std::vector<Point> ring;
    for (HalfEdge h : m.faces[f].cycles[0]) ring.push_back(m.vertices[m.from(h)]);
    r.paths.push_back(std::move(ring));
    decided.push_back({f, removed.size()});
    removed.push_back(std::move(r));
    group[find(f)] = find(best);  // best == 0: dropped into the outside
  }
  // Merged or dropped by where each ends: a face merged into one that was then dropped into the
  // outside went with it.
  for (const auto& [f, k] : decided) removed[k].merged = find(f) != find(0);
  std::vector<MapEdge> keep;
  for (std::uint32_t e = 0; e < m.edges.size(); ++e)
    if (find(m.half_face[2 * e]) != find(m.half_face[2 * e + 1])) keep.push_back(std::move(m.edges[e]));
  m.edges = std::move(keep);
  rebuild_topology(m);
  return true;
}

}  // namespace

Sanitized sanitize(PlanarMap map, const SanitizeOptions& options) {
  const detail::CallScope arena;  // the call's medium-sized scratch (src/large_alloc.h)
  Sanitized out;
  const std::vector<double> drawn = curve_lengths(map);
  remove_dangling(map, out.removed);
  while (merge_small(map, options, drawn, out.removed)) remove_dangling(map, out.removed);
  out.map = std::move(map);
  return out;
}

}  // namespace kerf
