// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Independent validity oracle for emitted pieces: reads the double rings back, requires every
// vertex to be an exact grid point, and checks with exact integer predicates (written here
// separately from src/, so the library does not grade itself) that rings are closed and simple,
// correctly oriented, and that pieces are pairwise interior-disjoint; for maps, that edges meet only
// at shared end points and pass through no other vertex's pixel (snap rounding).

#include <kerf/pieces.h>
#include <kerf/planar_map.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace kerf::test {

__extension__ typedef __int128 Wide;

struct GP {
  long long x, y;
  bool operator<(const GP& o) const { return x < o.x || (x == o.x && y < o.y); }
  bool operator==(const GP& o) const { return x == o.x && y == o.y; }
};

inline Wide orient3(GP a, GP b, GP c) { return Wide(b.x - a.x) * (c.y - a.y) - Wide(b.y - a.y) * (c.x - a.x); }
inline int sgn(Wide v) { return (v > 0) - (v < 0); }
inline bool on_segment(GP a, GP b, GP p) {  // p on closed segment ab (collinear assumed)
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y && p.y <= std::max(a.y, b.y);
}
// Closed segments ab and cd share at least one point.
inline bool segments_meet(GP a, GP b, GP c, GP d) {
  const int o1 = sgn(orient3(a, b, c)), o2 = sgn(orient3(a, b, d)), o3 = sgn(orient3(c, d, a)), o4 = sgn(orient3(c, d, b));
  if (o1 != o2 && o3 != o4 && o1 * o2 <= 0 && o3 * o4 <= 0 && (o1 | o2 | o3 | o4) != 0) return true;
  if (o1 == 0 && on_segment(a, b, c)) return true;
  if (o2 == 0 && on_segment(a, b, d)) return true;
  if (o3 == 0 && on_segment(c, d, a)) return true;
  if (o4 == 0 && on_segment(c, d, b)) return true;
  return false;
}

struct Validity {
  std::vector<std::string> problems;
  std::size_t rings = 0, edges = 0;
  bool ok() const { return problems.empty(); }
};

inline Validity validate_pieces(const std::vector<Piece>& pieces, double quantum) {
  Validity v;
  struct E {
    GP a, b;
    std::size_t piece, ring;
    std::size_t idx, n;
  };
  std::vector<E> edges;
  std::vector<std::vector<std::vector<GP>>> rings(pieces.size());
  auto to_grid = [&](Point p, GP& g) {
    const double x = p.x / quantum, y = p.y / quantum;
    if (x != std::floor(x) || y != std::floor(y) || std::abs(x) > 0x1p40 || std::abs(y) > 0x1p40) return false;
    g = {static_cast<long long>(x), static_cast<long long>(y)};
    return true;
  };
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const Piece& pc = pieces[i];
    for (std::size_t r = 0; r <= pc.holes.size(); ++r) {
      const auto& ring = r == 0 ? pc.outer : pc.holes[r - 1];
      std::vector<GP> g(ring.size());
      for (std::size_t k = 0; k < ring.size(); ++k)
        if (!to_grid(ring[k], g[k])) v.problems.push_back("piece " + std::to_string(pc.id) + ": vertex off the grid");
      if (g.size() < 3) v.problems.push_back("piece " + std::to_string(pc.id) + ": ring with fewer than 3 vertices");
      Wide area2 = 0;
      for (std::size_t k = 0; k < g.size(); ++k) {
        const GP a = g[k], b = g[(k + 1) % g.size()];
        area2 += Wide(a.x) * b.y - Wide(a.y) * b.x;
        if (a == b) v.problems.push_back("piece " + std::to_string(pc.id) + ": repeated vertex");
        edges.push_back({a, b, i, r, k, g.size()});
      }
      if (r == 0 && area2 <= 0) v.problems.push_back("piece " + std::to_string(pc.id) + ": outer ring not counter-clockwise");
      if (r > 0 && area2 >= 0) v.problems.push_back("piece " + std::to_string(pc.id) + ": hole not clockwise");
      ++v.rings;
      rings[i].push_back(std::move(g));
    }
  }
  v.edges = edges.size();
  // Each directed edge is used once: two pieces on the same side of an edge would overlap.
  std::set<std::pair<GP, GP>> directed;
  for (const E& e : edges)
    if (!directed.insert({e.a, e.b}).second) v.problems.push_back("directed edge used twice (overlap)");
  // No two edges meet except consecutive edges of one ring at their shared vertex, or edges of
  // different rings at shared end points / identical opposite edges (neighbouring pieces).
  // Edges go into the cells of a grid sized from the drawing's larger extent: an edge whose box
  // spans at most 3 x 3 cells into those cells, a longer one into the 3 x 3 cells around points
  // along it at most half a cell apart (every cell it passes through is among them), so a long
  // edge costs its length in cells and not its box's area.
  long long minx = 0, miny = 0, maxx = 0, maxy = 0;
  if (!edges.empty()) {
    minx = maxx = edges[0].a.x, miny = maxy = edges[0].a.y;
    for (const E& e : edges) {
      minx = std::min({minx, e.a.x, e.b.x}), maxx = std::max({maxx, e.a.x, e.b.x});
      miny = std::min({miny, e.a.y, e.b.y}), maxy = std::max({maxy, e.a.y, e.b.y});
    }
  }
  const double span = static_cast<double>(std::max(maxx - minx, maxy - miny)) + 1;
  const double cell = std::max(1.0, span / std::sqrt(static_cast<double>(edges.size()) + 1));
  auto cx = [&](double x) { return static_cast<long long>(std::floor((x - static_cast<double>(minx)) / cell)); };
  auto cy = [&](double y) { return static_cast<long long>(std::floor((y - static_cast<double>(miny)) / cell)); };
  std::map<std::pair<long long, long long>, std::vector<std::size_t>> grid;
  std::set<std::pair<long long, long long>> cells;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const E& e = edges[i];
    const double ax = static_cast<double>(e.a.x), ay = static_cast<double>(e.a.y);
    const double bx = static_cast<double>(e.b.x), by = static_cast<double>(e.b.y);
    const long long x0 = cx(std::min(ax, bx)), x1 = cx(std::max(ax, bx)), y0 = cy(std::min(ay, by)), y1 = cy(std::max(ay, by));
    cells.clear();
    if (x1 - x0 <= 2 && y1 - y0 <= 2) {
      for (long long x = x0; x <= x1; ++x)
        for (long long y = y0; y <= y1; ++y) cells.insert({x, y});
    } else {
      const double steps = std::ceil(2 * std::hypot(bx - ax, by - ay) / cell);
      for (double k = 0; k <= steps; ++k) {
        const long long x = cx(ax + (bx - ax) * (k / steps)), y = cy(ay + (by - ay) * (k / steps));
        for (long long dx = -1; dx <= 1; ++dx)
          for (long long dy = -1; dy <= 1; ++dy) cells.insert({x + dx, y + dy});
      }
    }
    for (const auto& c : cells) grid[c].push_back(i);
  }
  std::set<std::pair<std::size_t, std::size_t>> tested;
  for (const auto& [key, ids] : grid)
    for (std::size_t p = 0; p < ids.size(); ++p)
      for (std::size_t q = p + 1; q < ids.size(); ++q) {
        const E &x = edges[ids[p]], &y = edges[ids[q]];
        if (!tested.insert({ids[p], ids[q]}).second) continue;
        if (!segments_meet(x.a, x.b, y.a, y.b)) continue;
        const bool same_ring = x.piece == y.piece && x.ring == y.ring;
        // Consecutive edges of a ring share one vertex; they are fine unless they fold back.
        auto folds = [](const E& e1, const E& e2) {  // e1 = (a, b), e2 = (b, c)
          return sgn(orient3(e1.a, e1.b, e2.b)) == 0 && (on_segment(e1.a, e1.b, e2.b) || on_segment(e2.a, e2.b, e1.a));
        };
        if (same_ring && (x.idx + 1) % x.n == y.idx && x.b == y.a && !folds(x, y)) continue;
        if (same_ring && (y.idx + 1) % y.n == x.idx && y.b == x.a && !folds(y, x)) continue;
        if (!same_ring) {
          const bool opposite = x.a == y.b && x.b == y.a;
          const bool share_end = x.a == y.a || x.a == y.b || x.b == y.a || x.b == y.b;
          // Shared end point only (not overlapping): the other ends must not lie on the other edge.
          if (opposite) continue;
          if (share_end) {
            const GP xo = (x.a == y.a || x.a == y.b) ? x.b : x.a;
            const GP yo = (y.a == x.a || y.a == x.b) ? y.b : y.a;
            if (!(sgn(orient3(x.a, x.b, yo)) == 0 && on_segment(x.a, x.b, yo)) &&
                !(sgn(orient3(y.a, y.b, xo)) == 0 && on_segment(y.a, y.b, xo)))
              continue;
          }
        }
        v.problems.push_back("edges meet improperly: piece " + std::to_string(pieces[x.piece].id) + " ring " +
                             std::to_string(x.ring) + " and piece " + std::to_string(pieces[y.piece].id) + " ring " +
                             std::to_string(y.ring));
        if (v.problems.size() > 20) return v;
      }
  // No piece lies inside another: a vertex of one ring strictly inside another piece's region.
  auto strictly_inside_ring = [&](const std::vector<GP>& ring, GP p, bool& on_boundary) {
    bool in = false;
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const GP a = ring[k], b = ring[(k + 1) % ring.size()];
      if (sgn(orient3(a, b, p)) == 0 && on_segment(a, b, p)) on_boundary = true;
      if ((a.y > p.y) != (b.y > p.y)) {
        const Wide o = orient3(a, b, p);
        if ((b.y > a.y) ? o > 0 : o < 0) in = !in;
      }
    }
    return in;
  };
  std::vector<std::array<long long, 4>> box(pieces.size());
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    box[i] = {rings[i][0][0].x, rings[i][0][0].y, rings[i][0][0].x, rings[i][0][0].y};
    for (const GP& g : rings[i][0])
      box[i] = {std::min(box[i][0], g.x), std::min(box[i][1], g.y), std::max(box[i][2], g.x), std::max(box[i][3], g.y)};
  }
  for (std::size_t i = 0; i < pieces.size(); ++i)
    for (std::size_t j = 0; j < pieces.size(); ++j) {
      if (i == j) continue;
      if (box[j][0] < box[i][0] || box[j][2] > box[i][2] || box[j][1] < box[i][1] || box[j][3] > box[i][3]) continue;
      // Midpoint of the first edge of j's outer ring, nudged to its left (into piece j) by
      // testing the midpoint itself: it is on j's boundary and must not be inside piece i.
      const auto& rj = rings[j][0];
      const GP m{(rj[0].x + rj[1].x) / 2, (rj[0].y + rj[1].y) / 2};
      if ((rj[0].x + rj[1].x) % 2 || (rj[0].y + rj[1].y) % 2) continue;  // midpoint not on the grid
      bool on_b = false;
      bool in_i = strictly_inside_ring(rings[i][0], m, on_b);
      for (std::size_t h = 1; h < rings[i].size() && in_i; ++h) {
        bool on_h = false;
        if (strictly_inside_ring(rings[i][h], m, on_h) || on_h) in_i = false;
      }
      if (in_i && !on_b) {
        v.problems.push_back("piece " + std::to_string(pieces[j].id) + " lies inside piece " + std::to_string(pieces[i].id));
        if (v.problems.size() > 20) return v;
      }
    }
  return v;
}

// The map itself, dangling edges included: every vertex an exact grid point, and any two edges
// meeting only at one shared end point (no crossing, no touching an edge's interior, no
// collinear overlap, no duplicate). A sweep over x keeps it near-linear for sparse maps.
// Snap rounding's guarantee, checked independently of src/: no edge passes through the open
// pixel square (g - 1/2, g + 1/2)^2 of a vertex g it does not end at (the library guarantees it
// for the half-open pixel, which contains the open square). Separating axes in doubled
// coordinates: the closed segment misses the open square exactly when their x or y extents
// overlap at most in a point, or all four corners lie on one closed side of the segment's line.
inline bool segment_enters_open_pixel(GP a, GP b, GP g) {
  const GP A{2 * a.x, 2 * a.y}, B{2 * b.x, 2 * b.y}, G{2 * g.x, 2 * g.y};
  if (std::max(A.x, B.x) <= G.x - 1 || std::min(A.x, B.x) >= G.x + 1) return false;
  if (std::max(A.y, B.y) <= G.y - 1 || std::min(A.y, B.y) >= G.y + 1) return false;
  int pos = 0, neg = 0;
  for (const GP c : {GP{G.x - 1, G.y - 1}, GP{G.x + 1, G.y - 1}, GP{G.x + 1, G.y + 1}, GP{G.x - 1, G.y + 1}}) {
    const int s = sgn(orient3(A, B, c));
    pos += s > 0, neg += s < 0;
  }
  return pos > 0 && neg > 0;
}

inline void validate_snap_rounding(const PlanarMap& map, const std::vector<GP>& g, Validity& v) {
  std::vector<std::size_t> by_x(g.size());
  for (std::size_t i = 0; i < by_x.size(); ++i) by_x[i] = i;
  std::sort(by_x.begin(), by_x.end(), [&](std::size_t x, std::size_t y) { return g[x] < g[y]; });
  for (std::size_t e = 0; e < map.edges.size() && v.problems.size() < 20; ++e) {
    const MapEdge& me = map.edges[e];
    const GP a = g[me.v0], b = g[me.v1];
    const long long x0 = std::min(a.x, b.x), x1 = std::max(a.x, b.x), y0 = std::min(a.y, b.y), y1 = std::max(a.y, b.y);
    auto it = std::lower_bound(by_x.begin(), by_x.end(), x0 - 1, [&](std::size_t i, long long x) { return g[i].x < x; });
    for (; it != by_x.end() && g[*it].x <= x1 + 1; ++it) {
      if (*it == me.v0 || *it == me.v1 || g[*it].y < y0 - 1 || g[*it].y > y1 + 1) continue;
      if (segment_enters_open_pixel(a, b, g[*it]))
        v.problems.push_back("edge " + std::to_string(e) + " passes through the pixel of vertex " + std::to_string(*it));
    }
  }
}

inline Validity validate_map_edges(const PlanarMap& map) {
  Validity v;
  std::vector<GP> g(map.vertices.size());
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double x = map.vertices[i].x / map.quantum_mm, y = map.vertices[i].y / map.quantum_mm;
    if (x != std::floor(x) || y != std::floor(y) || std::abs(x) > 0x1p40 || std::abs(y) > 0x1p40) {
      v.problems.push_back("vertex " + std::to_string(i) + " is not a grid point");
      return v;
    }
    g[i] = {static_cast<long long>(x), static_cast<long long>(y)};
  }
  std::vector<std::size_t> order(map.edges.size());
  for (std::size_t e = 0; e < order.size(); ++e) order[e] = e;
  auto lo = [&](std::size_t e) { return std::min(g[map.edges[e].v0].x, g[map.edges[e].v1].x); };
  auto hi = [&](std::size_t e) { return std::max(g[map.edges[e].v0].x, g[map.edges[e].v1].x); };
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return lo(x) < lo(y); });
  v.edges = order.size();
  for (std::size_t i = 0; i < order.size() && v.problems.size() < 20; ++i) {
    const MapEdge& e = map.edges[order[i]];
    if (e.v0 == e.v1) v.problems.push_back("edge " + std::to_string(order[i]) + " has length zero");
    for (std::size_t j = i + 1; j < order.size() && lo(order[j]) <= hi(order[i]); ++j) {
      const MapEdge& f = map.edges[order[j]];
      const GP a = g[e.v0], b = g[e.v1], c = g[f.v0], d = g[f.v1];
      if (!segments_meet(a, b, c, d)) continue;
      const int shared = (e.v0 == f.v0) + (e.v0 == f.v1) + (e.v1 == f.v0) + (e.v1 == f.v1);
      bool bad = shared != 1;
      if (shared == 1) {
        // Meeting only at the shared vertex: collinear edges must leave it in opposite directions.
        const GP s = (e.v0 == f.v0 || e.v0 == f.v1) ? a : b;
        const GP p = s == a ? b : a, r = s == c ? d : c;
        if (orient3(s, p, r) == 0 && Wide(p.x - s.x) * (r.x - s.x) + Wide(p.y - s.y) * (r.y - s.y) > 0) bad = true;
      }
      if (bad) v.problems.push_back("edges " + std::to_string(order[i]) + " and " + std::to_string(order[j]) + " meet improperly");
    }
  }
  if (v.problems.empty()) validate_snap_rounding(map, g, v);
  return v;
}

}  // namespace kerf::test
