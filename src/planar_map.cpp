// SPDX-License-Identifier: GPL-3.0-or-later
// Planar map by iterated snap rounding on a power-of-two grid with exact integer predicates,
// then a half-edge structure traced from the snapped fragments. docs/planar_map.md.

#include <kerf/planar_map.h>

#include "exact.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace kerf {

using detail::i128;
using detail::IPoint;

namespace {

// A piece of a polyline chord between two grid points, with curve parameters at its ends.
struct Frag {
  IPoint a, b;
  std::uint32_t curve;
  double ta, tb;
};

// Uniform grid of square cells over integer coordinates, for broad-phase queries.
class CellGrid {
 public:
  explicit CellGrid(std::int64_t cell) : cell_(std::max<std::int64_t>(cell, 1)) {}

  std::int64_t cell_of(std::int64_t v) const { return v >= 0 ? v / cell_ : -((-v - 1) / cell_) - 1; }
  static std::uint64_t key(std::int64_t cx, std::int64_t cy) {
    return (static_cast<std::uint64_t>(cx) * 0x9E3779B97F4A7C15ull) ^ static_cast<std::uint64_t>(cy);
  }

  // Calls f(cell key) for every cell the segment ab may touch (a conservative supercover:
  // per column of cells, the rows spanned by the segment's y-range there, padded by one).
  template <class F>
  void for_cells(IPoint a, IPoint b, F&& f) const {
    if (b.x < a.x) std::swap(a, b);
    const std::int64_t c0 = cell_of(a.x), c1 = cell_of(b.x);
    const double dx = static_cast<double>(b.x - a.x), dy = static_cast<double>(b.y - a.y);
    for (std::int64_t cx = c0; cx <= c1; ++cx) {
      double y0, y1;
      if (c0 == c1 || dx == 0) {
        y0 = static_cast<double>(a.y), y1 = static_cast<double>(b.y);
      } else {
        const double xl = std::max(static_cast<double>(cx * cell_), static_cast<double>(a.x));
        const double xr = std::min(static_cast<double>((cx + 1) * cell_), static_cast<double>(b.x));
        y0 = static_cast<double>(a.y) + dy * (xl - static_cast<double>(a.x)) / dx;
        y1 = static_cast<double>(a.y) + dy * (xr - static_cast<double>(a.x)) / dx;
      }
      if (y1 < y0) std::swap(y0, y1);
      const std::int64_t r0 = cell_of(static_cast<std::int64_t>(std::floor(y0))) - 1;
      const std::int64_t r1 = cell_of(static_cast<std::int64_t>(std::ceil(y1))) + 1;
      for (std::int64_t cy = r0; cy <= r1; ++cy) f(key(cx, cy));
    }
  }

 private:
  std::int64_t cell_;
};

// Hot pixels indexed by the cells their squares overlap.
class HotIndex {
 public:
  HotIndex(const std::vector<IPoint>& hot, std::int64_t cell) : grid_(cell), hot_(hot) {
    for (std::uint32_t i = 0; i < hot.size(); ++i) {
      const IPoint g = hot[i];
      // The pixel spans [g - 1/2, g + 1/2): cells of g - 1 .. g + 1 cover it conservatively.
      const std::int64_t x0 = grid_.cell_of(g.x - 1), x1 = grid_.cell_of(g.x + 1);
      const std::int64_t y0 = grid_.cell_of(g.y - 1), y1 = grid_.cell_of(g.y + 1);
      for (std::int64_t cx = x0; cx <= x1; ++cx)
        for (std::int64_t cy = y0; cy <= y1; ++cy) cells_[CellGrid::key(cx, cy)].push_back(i);
    }
  }

  // Hot pixels met by segment ab (including those of a and b), sorted along a -> b.
  void along(IPoint a, IPoint b, std::vector<IPoint>& out) {
    out.clear();
    seen_.clear();
    grid_.for_cells(a, b, [&](std::uint64_t k) {
      auto it = cells_.find(k);
      if (it == cells_.end()) return;
      for (std::uint32_t i : it->second) {
        if (!seen_.insert(i).second) continue;
        if (detail::segment_meets_pixel(a, b, hot_[i])) out.push_back(hot_[i]);
      }
    });
    std::sort(out.begin(), out.end(), [&](IPoint p, IPoint q) {
      const i128 dp = detail::dot(a, b, p), dq = detail::dot(a, b, q);
      return dp < dq || (dp == dq && p < q);
    });
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }

 private:
  CellGrid grid_;
  const std::vector<IPoint>& hot_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
  std::unordered_set<std::uint32_t> seen_;
};

// Candidate pairs of segments sharing a cell; each pair once.
template <class GetSeg>
std::vector<std::pair<std::uint32_t, std::uint32_t>> candidate_pairs(std::size_t n, const CellGrid& grid,
                                                                     GetSeg&& seg) {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> entries;
  entries.reserve(n * 3);
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto [a, b] = seg(i);
    grid.for_cells(a, b, [&](std::uint64_t k) { entries.emplace_back(k, i); });
  }
  std::sort(entries.begin(), entries.end());
  entries.erase(std::unique(entries.begin(), entries.end()), entries.end());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::size_t i = 0; i < entries.size();) {
    std::size_t j = i;
    while (j < entries.size() && entries[j].first == entries[i].first) ++j;
    for (std::size_t p = i; p < j; ++p)
      for (std::size_t q = p + 1; q < j; ++q) pairs.emplace_back(entries[p].second, entries[q].second);
    i = j;
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

// Cell size for a set of segments: twice the mean extent, so a segment touches few cells.
template <class GetSeg>
std::int64_t pick_cell(std::size_t n, GetSeg&& seg) {
  if (n == 0) return 1;
  double sum = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto [a, b] = seg(i);
    sum += static_cast<double>(std::max(std::abs(b.x - a.x), std::abs(b.y - a.y)));
  }
  return std::max<std::int64_t>(16, static_cast<std::int64_t>(2 * sum / static_cast<double>(n)));
}

double lerp_param(double ta, double tb, IPoint a, IPoint b, IPoint g) {
  const double len2 = static_cast<double>(detail::dot(a, b, b));
  const double u = std::clamp(static_cast<double>(detail::dot(a, b, g)) / len2, 0.0, 1.0);
  return ta + u * (tb - ta);
}

}  // namespace

long long PlanarMap::euler_defect() const {
  return static_cast<long long>(vertices.size()) - static_cast<long long>(edges.size()) +
         static_cast<long long>(faces.size()) - 1 - static_cast<long long>(components);
}

double cycle_area(const PlanarMap& map, const std::vector<HalfEdge>& cycle) {
  i128 twice = 0;
  const double q = map.quantum_mm;
  for (HalfEdge h : cycle) {
    const Point a = map.vertices[map.from(h)], b = map.vertices[map.to(h)];
    const IPoint ia{std::llround(a.x / q), std::llround(a.y / q)}, ib{std::llround(b.x / q), std::llround(b.y / q)};
    twice += static_cast<i128>(ia.x) * ib.y - static_cast<i128>(ia.y) * ib.x;
  }
  return static_cast<double>(twice) * 0.5 * q * q;
}

void rebuild_topology(PlanarMap& map) {
  const double q = map.quantum_mm;
  // Drop unused vertices and renumber (keeps the order of the rest).
  std::vector<std::uint32_t> used(map.vertices.size(), 0);
  for (const auto& e : map.edges) used[e.v0] = used[e.v1] = 1;
  std::vector<std::uint32_t> remap(map.vertices.size(), 0);
  std::vector<Point> verts;
  for (std::size_t i = 0; i < map.vertices.size(); ++i)
    if (used[i]) remap[i] = static_cast<std::uint32_t>(verts.size()), verts.push_back(map.vertices[i]);
  for (auto& e : map.edges) e.v0 = remap[e.v0], e.v1 = remap[e.v1];
  map.vertices = std::move(verts);
  const std::size_t nv = map.vertices.size(), ne = map.edges.size();
  std::vector<IPoint> ip(nv);
  for (std::size_t i = 0; i < nv; ++i) ip[i] = {std::llround(map.vertices[i].x / q), std::llround(map.vertices[i].y / q)};

  // Outgoing half-edges per vertex, sorted counter-clockwise by direction (exact).
  std::vector<std::uint32_t> start(nv + 1, 0);
  for (const auto& e : map.edges) ++start[e.v0 + 1], ++start[e.v1 + 1];
  for (std::size_t i = 0; i < nv; ++i) start[i + 1] += start[i];
  std::vector<HalfEdge> out(2 * ne);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::uint32_t e = 0; e < ne; ++e) {
      out[fill[map.edges[e].v0]++] = 2 * e;
      out[fill[map.edges[e].v1]++] = 2 * e + 1;
    }
  }
  auto dir = [&](HalfEdge h) {
    const IPoint a = ip[map.from(h)], b = ip[map.to(h)];
    return IPoint{b.x - a.x, b.y - a.y};
  };
  auto half = [](IPoint d) { return d.y > 0 || (d.y == 0 && d.x > 0) ? 0 : 1; };  // angle in [0, pi) or [pi, 2pi)
  std::vector<std::uint32_t> pos(2 * ne);
  for (std::size_t v = 0; v < nv; ++v) {
    std::sort(out.begin() + start[v], out.begin() + start[v + 1], [&](HalfEdge x, HalfEdge y) {
      const IPoint dx = dir(x), dy = dir(y);
      const int hx = half(dx), hy = half(dy);
      if (hx != hy) return hx < hy;
      return static_cast<i128>(dx.x) * dy.y - static_cast<i128>(dx.y) * dy.x > 0;
    });
    for (std::uint32_t k = start[v]; k < start[v + 1]; ++k) pos[out[k]] = k;
  }
  // next(h): at h's head, the outgoing half-edge just clockwise of twin(h): faces lie on the left.
  map.half_next.assign(2 * ne, 0);
  for (HalfEdge h = 0; h < 2 * ne; ++h) {
    const HalfEdge t = h ^ 1;
    const std::uint32_t v = map.from(t);
    const std::uint32_t k = pos[t];
    map.half_next[h] = out[k == start[v] ? start[v + 1] - 1 : k - 1];
  }
  // Cycles with exact doubled areas.
  std::vector<std::uint32_t> cycle_of(2 * ne, UINT32_MAX);
  std::vector<std::vector<HalfEdge>> cycles;
  std::vector<i128> area2;
  for (HalfEdge h0 = 0; h0 < 2 * ne; ++h0) {
    if (cycle_of[h0] != UINT32_MAX) continue;
    const auto id = static_cast<std::uint32_t>(cycles.size());
    std::vector<HalfEdge> c;
    i128 a = 0;
    for (HalfEdge h = h0; cycle_of[h] == UINT32_MAX; h = map.half_next[h]) {
      cycle_of[h] = id;
      c.push_back(h);
      const IPoint p = ip[map.from(h)], r = ip[map.to(h)];
      a += static_cast<i128>(p.x) * r.y - static_cast<i128>(p.y) * r.x;
    }
    cycles.push_back(std::move(c));
    area2.push_back(a);
  }
  // Connected components (union-find over edges).
  std::vector<std::uint32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& e : map.edges) parent[find(e.v0)] = find(e.v1);
  std::size_t comps = 0;
  for (std::uint32_t v = 0; v < nv; ++v) comps += find(v) == v;
  map.components = comps;

  // Bounded faces: positive cycles. Every other cycle is the outer side of a component and is a
  // hole of the smallest positive cycle of another component that contains it.
  map.faces.assign(1, MapFace{});
  std::vector<std::uint32_t> face_of_cycle(cycles.size(), 0);
  struct Pos {
    std::uint32_t cycle;
    i128 area2;
    std::int64_t minx, miny, maxx, maxy;
    std::uint32_t comp;
  };
  std::vector<Pos> positives;
  for (std::uint32_t c = 0; c < cycles.size(); ++c) {
    if (area2[c] <= 0) continue;
    Pos p{c, area2[c], INT64_MAX, INT64_MAX, INT64_MIN, INT64_MIN, find(map.from(cycles[c][0]))};
    for (HalfEdge h : cycles[c]) {
      const IPoint v = ip[map.from(h)];
      p.minx = std::min(p.minx, v.x), p.maxx = std::max(p.maxx, v.x);
      p.miny = std::min(p.miny, v.y), p.maxy = std::max(p.maxy, v.y);
    }
    positives.push_back(p);
  }
  // Deterministic face order: by the cycle's smallest half-edge.
  std::sort(positives.begin(), positives.end(), [&](const Pos& x, const Pos& y) {
    return *std::min_element(cycles[x.cycle].begin(), cycles[x.cycle].end()) <
           *std::min_element(cycles[y.cycle].begin(), cycles[y.cycle].end());
  });
  for (const Pos& p : positives) {
    face_of_cycle[p.cycle] = static_cast<std::uint32_t>(map.faces.size());
    MapFace f;
    f.bounded = true;
    f.cycles.push_back(cycles[p.cycle]);
    map.faces.push_back(std::move(f));
  }
  std::vector<std::uint32_t> by_area(positives.size());
  std::iota(by_area.begin(), by_area.end(), 0u);
  std::sort(by_area.begin(), by_area.end(), [&](std::uint32_t x, std::uint32_t y) {
    return positives[x].area2 < positives[y].area2 || (positives[x].area2 == positives[y].area2 && x < y);
  });
  auto inside = [&](const std::vector<HalfEdge>& cyc, IPoint pt) {  // crossing number, exact
    bool in = false;
    for (HalfEdge h : cyc) {
      const IPoint a = ip[map.from(h)], b = ip[map.to(h)];
      if ((a.y > pt.y) != (b.y > pt.y)) {
        const i128 o = detail::orient(a, b, pt);
        if ((b.y > a.y) ? o > 0 : o < 0) in = !in;
      }
    }
    return in;
  };
  for (std::uint32_t c = 0; c < cycles.size(); ++c) {
    if (area2[c] > 0) continue;
    const std::uint32_t comp = find(map.from(cycles[c][0]));
    IPoint v = ip[map.from(cycles[c][0])];
    for (HalfEdge h : cycles[c]) v = std::min(v, ip[map.from(h)]);
    std::uint32_t face = 0;
    for (std::uint32_t k : by_area) {
      const Pos& p = positives[k];
      if (p.comp == comp || v.x < p.minx || v.x > p.maxx || v.y < p.miny || v.y > p.maxy) continue;
      if (inside(cycles[p.cycle], v)) {
        face = face_of_cycle[p.cycle];
        break;
      }
    }
    face_of_cycle[c] = face;
    map.faces[face].cycles.push_back(cycles[c]);
  }
  map.half_face.assign(2 * ne, 0);
  for (HalfEdge h = 0; h < 2 * ne; ++h) map.half_face[h] = face_of_cycle[cycle_of[h]];
}

Expected<PlanarMap> build_planar_map(const Linework& lines, const PlanarMapOptions& options, PlanarMapStats* stats) {
  const double q = options.quantum_mm;
  int exp2 = 0;
  if (!(q > 0) || std::frexp(q, &exp2) != 0.5 || exp2 - 1 < -30 || exp2 - 1 > -4)
    return Error{ErrorKind::InvalidArgument, "the planar-map quantum must be a power of two in [2^-30, 2^-4] mm", {}};
  PlanarMapStats st;
  // 1. Chords on the grid, with curve parameters at their ends.
  std::vector<Frag> chords;
  for (const Polyline& pl : lines.polylines) {
    if (pl.points.size() < 2) continue;
    const double nseg = static_cast<double>(pl.provenance.back().segment + 1);
    IPoint prev{};
    double tprev = 0;
    for (std::size_t i = 0; i < pl.points.size(); ++i) {
      const Point p = pl.points[i];
      if (!is_finite(p) || std::abs(p.x) > kMaxCoordinateMm || std::abs(p.y) > kMaxCoordinateMm)
        return Error{ErrorKind::InvalidInput, "polyline vertex beyond the accepted coordinate range", {}};
      const IPoint g{std::llround(p.x / q), std::llround(p.y / q)};
      const double t = (pl.provenance[i].segment + pl.provenance[i].t) / nseg;
      if (i > 0) {
        ++st.input_segments;
        if (!(g == prev)) chords.push_back({prev, g, pl.curve, tprev, t});
      }
      prev = g;
      tprev = t;
    }
  }
  auto chord_seg = [&](std::uint32_t i) { return std::pair{chords[i].a, chords[i].b}; };
  const std::int64_t cell = pick_cell(chords.size(), chord_seg);
  const CellGrid grid(cell);

  // 2. Hot pixels: chord end points and the pixels of proper crossings.
  std::vector<IPoint> hot;
  hot.reserve(2 * chords.size());
  for (const Frag& c : chords) hot.push_back(c.a), hot.push_back(c.b);
  for (const auto& [i, j] : candidate_pairs(chords.size(), grid, chord_seg)) {
    const Frag &x = chords[i], &y = chords[j];
    if (detail::properly_cross(x.a, x.b, y.a, y.b)) {
      hot.push_back(detail::crossing_pixel(x.a, x.b, y.a, y.b));
      ++st.crossings;
    }
  }

  std::vector<Frag> frags;
  for (int round = 0;; ++round) {
    std::sort(hot.begin(), hot.end());
    hot.erase(std::unique(hot.begin(), hot.end()), hot.end());
    HotIndex index(hot, cell);
    std::vector<IPoint> chain;
    // 3. Snap rounding: every chord becomes the path through the centres of the hot pixels it
    //    meets, in order along it.
    frags.clear();
    for (const Frag& c : chords) {
      index.along(c.a, c.b, chain);
      for (std::size_t k = 1; k < chain.size(); ++k)
        frags.push_back({chain[k - 1], chain[k], c.curve, lerp_param(c.ta, c.tb, c.a, c.b, chain[k - 1]),
                         lerp_param(c.ta, c.tb, c.a, c.b, chain[k])});
    }
    // 4. Iterated snap rounding: a fragment that meets another hot pixel is rerouted through it,
    //    until no fragment meets a hot pixel other than its own two.
    for (bool changed = true; changed;) {
      ++st.snap_rounds;
      changed = false;
      std::vector<Frag> next;
      next.reserve(frags.size());
      for (const Frag& f : frags) {
        index.along(f.a, f.b, chain);
        if (chain.size() <= 2) {
          next.push_back(f);
          continue;
        }
        changed = true;
        for (std::size_t k = 1; k < chain.size(); ++k)
          next.push_back({chain[k - 1], chain[k], f.curve, lerp_param(f.ta, f.tb, f.a, f.b, chain[k - 1]),
                          lerp_param(f.ta, f.tb, f.a, f.b, chain[k])});
      }
      frags = std::move(next);
    }
    // 5. Check: fragments must not cross. Snap rounding guarantees it; a crossing found here
    //    becomes one more hot pixel and the rounding is redone.
    auto frag_seg = [&](std::uint32_t i) { return std::pair{frags[i].a, frags[i].b}; };
    std::size_t added = 0;
    for (const auto& [i, j] : candidate_pairs(frags.size(), grid, frag_seg)) {
      const Frag &x = frags[i], &y = frags[j];
      if (detail::properly_cross(x.a, x.b, y.a, y.b)) {
        hot.push_back(detail::crossing_pixel(x.a, x.b, y.a, y.b));
        ++added;
      }
    }
    if (added == 0) break;
    if (round >= 8)
      return Error{ErrorKind::InvalidInput, "snap rounding did not converge (please report this input)", {}};
  }
  st.hot_pixels = hot.size();

  // 6. Merge coincident fragments; each undirected grid segment becomes one edge.
  for (Frag& f : frags)
    if (f.b < f.a) std::swap(f.a, f.b), std::swap(f.ta, f.tb);
  std::sort(frags.begin(), frags.end(), [](const Frag& x, const Frag& y) {
    if (!(x.a == y.a)) return x.a < y.a;
    if (!(x.b == y.b)) return x.b < y.b;
    if (x.curve != y.curve) return x.curve < y.curve;
    return x.ta < y.ta;
  });
  PlanarMap map;
  map.quantum_mm = q;
  std::unordered_map<IPoint, std::uint32_t> vid;
  auto vertex = [&](IPoint p) {
    auto [it, fresh] = vid.emplace(p, static_cast<std::uint32_t>(map.vertices.size()));
    if (fresh) map.vertices.push_back({static_cast<double>(p.x) * q, static_cast<double>(p.y) * q});
    return it->second;
  };
  for (std::size_t i = 0; i < frags.size();) {
    std::size_t j = i;
    MapEdge e;
    e.v0 = vertex(frags[i].a);
    e.v1 = vertex(frags[i].b);
    while (j < frags.size() && frags[j].a == frags[i].a && frags[j].b == frags[i].b) {
      const EdgeSource s{frags[j].curve, frags[j].ta, frags[j].tb};
      if (e.sources.empty() || !(e.sources.back() == s)) e.sources.push_back(s);
      ++j;
    }
    map.edges.push_back(std::move(e));
    i = j;
  }
  rebuild_topology(map);
  if (stats) *stats = st;
  return map;
}

}  // namespace kerf
