// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/pieces.h>

#include "box_grid.h"
#include "large_alloc.h"
#include "face_rings.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

namespace kerf {
namespace detail {

// Splits a boundary cycle at repeated vertices into simple cycles (a boundary may touch itself
// at a vertex, e.g. where a hole touches the outer boundary). Linear time.
std::vector<std::vector<HalfEdge>> FaceRings::split_simple(const std::vector<HalfEdge>& cycle) {
  std::vector<std::vector<HalfEdge>> out;
  // Most cycles repeat no vertex: found with per-vertex marks, then returned as they are.
  ++stamp_;
  bool repeats = false;
  for (HalfEdge h : cycle) {
    std::uint32_t& m = mark_[map_.from(h)];
    repeats = repeats || m == stamp_;
    m = stamp_;
  }
  if (!repeats) {
    if (cycle.size() >= 3) out.push_back(cycle);
    return out;
  }
  std::vector<HalfEdge> stack;
  std::unordered_map<std::uint32_t, std::size_t> at;  // vertex -> position in stack
  for (HalfEdge h : cycle) {
    const std::uint32_t v = map_.from(h);
    auto it = at.find(v);
    if (it != at.end()) {
      const std::size_t k = it->second;
      std::vector<HalfEdge> loop(stack.begin() + static_cast<std::ptrdiff_t>(k), stack.end());
      for (std::size_t i = k; i < stack.size(); ++i) at.erase(map_.from(stack[i]));
      stack.resize(k);
      if (loop.size() >= 3) out.push_back(std::move(loop));
    }
    at[v] = stack.size();
    stack.push_back(h);
  }
  if (stack.size() >= 3) out.push_back(std::move(stack));
  return out;
}

std::vector<std::vector<HalfEdge>> FaceRings::operator()(const std::vector<std::vector<HalfEdge>>& cycles, std::vector<double>& areas) {
  std::vector<std::vector<HalfEdge>> rings;
  for (const auto& cycle : cycles)
    for (auto& loop : split_simple(cycle)) rings.push_back(std::move(loop));
  areas.clear();
  for (const auto& r : rings) areas.push_back(cycle_area(map_, r));
  if (rings.empty()) return rings;
  // The outer ring is the one with positive area; it goes first.
  const auto outer = static_cast<std::size_t>(std::max_element(areas.begin(), areas.end()) - areas.begin());
  if (areas[outer] <= 0) {
    rings.clear();
    areas.clear();
    return rings;
  }
  std::swap(rings[0], rings[outer]);
  std::swap(areas[0], areas[outer]);
  return rings;
}

}  // namespace detail

namespace {

// Winding number of p with respect to a closed polygon (an open polyline is closed implicitly).
int winding(const std::vector<Point>& ring, Point p) {
  int w = 0;
  const std::size_t n = ring.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point a = ring[i], b = ring[(i + 1) % n];
    if (a.y <= p.y) {
      if (b.y > p.y && cross(b - a, p - a) > 0) ++w;
    } else if (b.y <= p.y && cross(b - a, p - a) < 0) {
      --w;
    }
  }
  return w;
}

bool in_ring(const std::vector<Point>& ring, Point p) { return winding(ring, p) != 0; }

// Distance from p to the nearest edge of the piece's rings, or 0 once it is known to be at most
// `floor`.
double depth(const Piece& pc, Point p, double floor) {
  double d2 = INFINITY;
  const double f2 = floor * floor;
  auto ring = [&](const std::vector<Point>& r) {
    for (std::size_t i = 0, n = r.size(); i < n && d2 > f2; ++i) d2 = std::min(d2, squared_distance_to_segment(p, r[i], r[(i + 1) % n]));
  };
  ring(pc.outer);
  for (const auto& h : pc.holes) ring(h);
  return d2 > f2 ? std::sqrt(d2) : 0.0;
}

// A point strictly inside the piece (inside its outer ring, outside its holes) where the fill is
// sampled; fill is not topology, so doubles suffice. Candidates step inwards from the midpoints
// of the 8 longest outer edges by several fractions of their length. Candidates inside a region
// `absorbed` (a sliver or small piece sanitize merged into this face) are avoided: the face's
// own part decides its fill. Of the rest the deepest (farthest from every ring; a point on the
// boundary never wins) is taken. A candidate's depth is at most its step (its distance to its
// own edge), so candidates are tried by decreasing step until no step can beat the best depth.
Point interior_point(const Piece& pc, const std::vector<const std::vector<Point>*>& absorbed) {
  const auto& r = pc.outer;
  const std::size_t n = r.size();
  std::vector<double> len(n);
  for (std::size_t i = 0; i < n; ++i) len[i] = distance(r[i], r[(i + 1) % n]);
  std::vector<std::size_t> edges(n);
  for (std::size_t i = 0; i < n; ++i) edges[i] = i;
  const std::size_t k = std::min<std::size_t>(n, 8);
  std::partial_sort(edges.begin(), edges.begin() + static_cast<std::ptrdiff_t>(k), edges.end(),
                    [&](std::size_t a, std::size_t b) { return len[a] > len[b] || (len[a] == len[b] && a < b); });
  auto candidate = [&](std::size_t i, double frac, Point& p) {
    const Point a = r[i], b = r[(i + 1) % n];
    const Vec2 d = b - a;
    const double L = len[i];
    if (L == 0) return false;
    p = midpoint(a, b) + (frac * L) * Vec2{-d.y / L, d.x / L};  // left of a CCW edge
    if (!in_ring(r, p)) return false;
    for (const auto& h : pc.holes)
      if (in_ring(h, p)) return false;
    return true;
  };
  auto own = [&](Point p) {
    for (const auto* ring : absorbed)
      if (in_ring(*ring, p)) return false;
    return true;
  };
  constexpr double fracs[] = {0.25, 0.05, 0.01, 1e-3, 1e-5};
  struct Candidate {
    double step;
    std::size_t edge;
    double frac;
  };
  std::vector<Candidate> cands;
  for (double frac : fracs)
    for (std::size_t j = 0; j < k; ++j) cands.push_back({frac * len[edges[j]], edges[j], frac});
  std::stable_sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) { return a.step > b.step; });
  for (bool avoid : {true, false}) {
    Point best{};
    double best_depth = 0;
    for (const Candidate& c : cands) {
      if (c.step <= best_depth) break;
      Point p;
      if (!candidate(c.edge, c.frac, p) || (avoid && !own(p))) continue;
      const double dp = depth(pc, p, best_depth);
      if (dp > best_depth) best_depth = dp, best = p;
    }
    if (best_depth > 0) return best;
    for (double frac : fracs)
      for (std::size_t i = 0; i < n; ++i) {
        Point p;
        if (candidate(i, frac, p) && (!avoid || own(p)) && depth(pc, p, 0) > 0) return p;
      }
  }
  return r.front();
}

}  // namespace

namespace {

Segment reversed(Segment s) {
  std::reverse(s.p.begin(), s.p.begin() + s.degree() + 1);
  return s;
}

// Segments of `c` between normalised parameters a < b.
std::vector<Segment> curve_between(const ArtCurve& c, double a, double b) {
  const auto n = static_cast<double>(c.segments.size());
  auto split_at = [&](double T) {
    const double x = std::clamp(T, 0.0, 1.0) * n;
    const auto k = static_cast<std::size_t>(std::min(std::floor(x), n - 1));
    return std::pair{k, x - static_cast<double>(k)};
  };
  const auto [k0, t0] = split_at(a);
  const auto [k1, t1] = split_at(b);
  std::vector<Segment> out;
  for (std::size_t k = k0; k <= k1; ++k) {
    const double lo = k == k0 ? t0 : 0.0, hi = k == k1 ? t1 : 1.0;
    if (hi > lo) out.push_back(subsegment(c.segments[k], lo, hi));
  }
  return out;
}

}  // namespace

namespace {

// Each curve's own polyline (not a snap connector leaving it), or null for a curve without one.
std::vector<const Polyline*> own_polylines(const Art& art, const Linework& lines) {
  std::vector<const Polyline*> own(art.curves.size(), nullptr);
  for (const Polyline& pl : lines.polylines)
    if (!pl.connector && pl.curve < own.size()) own[pl.curve] = &pl;
  return own;
}

// A run's end parameter T was interpolated along the polyline chord the end vertex p lies on;
// this puts it on the true curve: the parameter of the point nearest p on the stretch of curve
// that chord flattens (the chord is within the tolerance of exactly that stretch). Searching only
// there keeps the branch the run follows where the curve loops back through p. Vertices of the
// polyline are on the curve already and keep their parameter, except those snap inserted on a
// chord (`Polyline::on_chord`): for them, and for chords next to them, the stretch searched is
// that of the flattener's chord they split. `pl` is the curve's own polyline.
double refine(const ArtCurve& c, const Polyline* pl, double T, Point p) {
  if (!pl || pl->provenance.size() < 2 || c.segments.empty()) return T;
  const std::vector<Provenance>& at = pl->provenance;
  // Vertex parameters exactly as the planar map computes them (EdgeSource).
  const double nseg = static_cast<double>(at.back().segment + 1);
  auto knot = [&](std::size_t i) { return (at[i].segment + at[i].t) / nseg; };
  auto inserted = [&](std::size_t i) { return std::binary_search(pl->on_chord.begin(), pl->on_chord.end(), i); };
  // First vertex with parameter >= T.
  std::size_t lo = 0, hi = at.size();
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (knot(mid) < T) lo = mid + 1;
    else hi = mid;
  }
  std::size_t i = lo;
  if (i == at.size() || i == 0 || (knot(i) == T && !inserted(i))) return T;
  // The flattener's chord around T: from the last vertex of its own before, to the next.
  std::size_t i0 = i - 1;
  while (i0 > 0 && inserted(i0)) --i0;
  while (i + 1 < at.size() && inserted(i)) ++i;
  // The chord from vertex i0 to i lies in one segment: it ends there or at the next one's start.
  const Provenance pa = at[i0], pb = at[i];
  if (pa.segment >= c.segments.size()) return T;
  const double a = pa.t, b = pb.segment == pa.segment ? pb.t : 1.0;
  const double Ta = knot(i0), Tb = knot(i);
  if (!(b > a) || !(Tb > Ta)) return T;
  const Segment& s = c.segments[pa.segment];
  const Nearest near = nearest(subsegment(s, a, b), p);
  const double here = distance(eval(s, a + (T - Ta) / (Tb - Ta) * (b - a)), p);
  const double n = static_cast<double>(c.segments.size());
  return near.distance < here ? (pa.segment + a + near.t * (b - a)) / n : T;
}

}  // namespace

std::vector<std::vector<Segment>> piece_curves(const Piece& piece, const Art& art) {
  std::vector<std::vector<Segment>> rings(1 + piece.holes.size());
  for (const Run& r : piece.runs) {
    const std::vector<Point>& ring = r.ring == 0 ? piece.outer : piece.holes[r.ring - 1];
    const Point from = ring[r.first_vertex % ring.size()];
    const Point to = ring[(r.first_vertex + r.vertex_count - 1) % ring.size()];
    const ArtCurve& curve = art.curves[r.curve];
    std::vector<Segment> segs;
    if (r.t1 >= r.t0) {
      segs = curve_between(curve, r.t0, r.t1);
    } else {
      segs = curve_between(curve, r.t1, r.t0);
      std::reverse(segs.begin(), segs.end());
      for (auto& s : segs) s = reversed(s);
    }
    if (segs.empty()) segs.push_back(Segment::line(from, to));
    // The run's ends are the ring's vertices, so neighbouring runs share exact points.
    segs.front().p[0] = from;
    Segment& last = segs.back();
    for (int i = last.degree(); i < 4; ++i) last.p[i] = to;
    rings[r.ring].insert(rings[r.ring].end(), segs.begin(), segs.end());
  }
  return rings;
}

double ring_area(const std::vector<Point>& ring) {
  double a = 0;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) a += cross(Vec2{ring[i].x, ring[i].y}, Vec2{ring[(i + 1) % n].x, ring[(i + 1) % n].y});
  return 0.5 * a;
}

std::vector<Piece> extract_pieces(const PlanarMap& map, const Art& art, const Linework& lines,
                                  const PieceOptions& options, std::span<const Removal> merged) {
  const detail::CallScope arena;  // the call's medium-sized scratch (src/large_alloc.h)
  std::vector<Piece> pieces;
  detail::FaceRings face_rings(map);
  const auto own = own_polylines(art, lines);
  std::vector<std::uint32_t> share(art.curves.size(), 0);  // per ring: edges' sources per curve
  std::vector<std::uint32_t> touched;                       // the curves counted in `share`
  for (std::uint32_t f = 1; f < map.faces.size(); ++f) {
    Piece pc;
    pc.face = f;
    std::vector<double> areas;
    const auto rings = face_rings(f, areas);
    if (rings.empty()) continue;
    for (std::uint32_t ri = 0; ri < rings.size(); ++ri) {
      std::vector<Point> pts;
      for (HalfEdge h : rings[ri]) pts.push_back(map.vertices[map.from(h)]);
      if (ri == 0) pc.outer = std::move(pts);
      else pc.holes.push_back(std::move(pts));
      pc.area += areas[ri];
      // Runs: consecutive half-edges along one curve with continuous parameters. Where an edge
      // has several sources (coincident art), the curve that bounds most of this ring is
      // preferred, so a piece drawn as its own closed path gets that path as its run.
      for (HalfEdge h : rings[ri])
        for (const EdgeSource& s : map.sources_of(h >> 1))
          if (share[s.curve]++ == 0) touched.push_back(s.curve);
      auto pick = [&](std::uint32_t e) -> const EdgeSource& {
        const auto sources = map.sources_of(e);
        const EdgeSource* best = &sources.front();
        for (const EdgeSource& s : sources)
          if (share[s.curve] > share[best->curve]) best = &s;
        return *best;
      };
      std::vector<Run> runs;
      const auto n = static_cast<std::uint32_t>(rings[ri].size());
      for (std::uint32_t k = 0; k < n; ++k) {
        const HalfEdge h = rings[ri][k];
        const EdgeSource& s = pick(h >> 1);
        const double a = h & 1 ? s.t1 : s.t0, b = h & 1 ? s.t0 : s.t1;
        if (!runs.empty() && runs.back().curve == s.curve && runs.back().connector == s.connector &&
            std::abs(runs.back().t1 - a) <= 1e-9 && (runs.back().t1 - runs.back().t0 >= 0) == (b - a >= 0)) {
          runs.back().t1 = b;
          ++runs.back().vertex_count;
        } else {
          runs.push_back({ri, s.curve, a, b, k, 2, s.connector});
        }
      }
      if (runs.size() > 1 && runs.front().curve == runs.back().curve && runs.front().connector == runs.back().connector &&
          std::abs(runs.back().t1 - runs.front().t0) <= 1e-9 &&
          (runs.back().t1 - runs.back().t0 >= 0) == (runs.front().t1 - runs.front().t0 >= 0)) {
        runs.back().t1 = runs.front().t1;
        runs.back().vertex_count += runs.front().vertex_count - 1;
        runs.erase(runs.begin());
      }
      // Run ends on the true curves (connectors have no parameter to refine).
      const std::vector<Point>& ring = ri == 0 ? pc.outer : pc.holes.back();
      for (Run& run : runs) {
        if (run.connector) continue;
        const ArtCurve& c = art.curves[run.curve];
        run.t0 = refine(c, own[run.curve], run.t0, ring[run.first_vertex % n]);
        run.t1 = refine(c, own[run.curve], run.t1, ring[(run.first_vertex + run.vertex_count - 1) % n]);
      }
      pc.runs.insert(pc.runs.end(), runs.begin(), runs.end());
      pc.curves.insert(pc.curves.end(), touched.begin(), touched.end());
      for (std::uint32_t c : touched) share[c] = 0;
      touched.clear();
    }
    std::sort(pc.curves.begin(), pc.curves.end());
    pc.curves.erase(std::unique(pc.curves.begin(), pc.curves.end()), pc.curves.end());
    pieces.push_back(std::move(pc));
  }

  // Fill: topmost shape with a visible fill containing an interior point of the piece.
  std::vector<Box> shape_box(art.shapes.size());
  for (std::size_t s = 0; s < art.shapes.size(); ++s)
    for (std::uint32_t c = art.shapes[s].first_curve; c < art.shapes[s].first_curve + art.shapes[s].curve_count; ++c)
      if (own[c])
        for (const Point& p : own[c]->points) shape_box[s].add(p);
  // The merged removals' rings, by the left edge of their boxes, to find those over a piece.
  struct Absorbed {
    Box box;
    const std::vector<Point>* ring;
  };
  std::vector<Absorbed> absorbed;
  for (const Removal& m : merged)
    if (m.merged)
      for (const auto& ring : m.paths)
        if (ring.size() >= 3) {
          Box b;
          for (const Point& q : ring) b.add(q);
          absorbed.push_back({b, &ring});
        }
  std::stable_sort(absorbed.begin(), absorbed.end(), [](const Absorbed& a, const Absorbed& b) { return a.box.min_x < b.box.min_x; });
  // Those whose boxes overlap a piece's box come from a grid of the boxes on the map's grid
  // (rounded outwards; the overlap itself is then tested on the doubles). A sweep along x
  // scanned every long sliver for every piece: quadratic where sanitize merged thousands of
  // slivers across a drawing (a soup of 1,500 random lines: 35,000 pieces, 10,000 slivers).
  const double quantum = map.quantum_mm;
  auto to_grid = [quantum](const Box& b) {
    return detail::IBox{static_cast<std::int64_t>(std::floor(b.min_x / quantum)), static_cast<std::int64_t>(std::floor(b.min_y / quantum)),
                        static_cast<std::int64_t>(std::ceil(b.max_x / quantum)), static_cast<std::int64_t>(std::ceil(b.max_y / quantum))};
  };
  std::vector<detail::IBox> absorbed_box(absorbed.size());
  double extent = 0;
  for (std::size_t i = 0; i < absorbed.size(); ++i) {
    absorbed_box[i] = to_grid(absorbed[i].box);
    extent += static_cast<double>(std::max(absorbed_box[i].x1 - absorbed_box[i].x0, absorbed_box[i].y1 - absorbed_box[i].y0));
  }
  std::optional<detail::BoxGrid> absorbed_grid;
  if (!absorbed.empty())
    absorbed_grid.emplace(absorbed.size(), std::max<std::int64_t>(16, static_cast<std::int64_t>(2 * extent / static_cast<double>(absorbed.size()))), 0,
                          [&](std::uint32_t i) {
                            const detail::IBox& b = absorbed_box[i];
                            return std::pair{detail::IPoint{b.x0, b.y0}, detail::IPoint{b.x1, b.y1}};
                          });
  std::vector<std::uint32_t> found;
  std::vector<const std::vector<Point>*> over;
  for (Piece& pc : pieces) {
    Box pb;
    for (const Point& p : pc.outer) pb.add(p);
    over.clear();
    found.clear();
    if (absorbed_grid) absorbed_grid->overlapping(to_grid(pb), [&](std::uint32_t i) { found.push_back(i); });
    std::sort(found.begin(), found.end());  // the order of the sweep this replaced (by left edge)
    found.erase(std::unique(found.begin(), found.end()), found.end());
    for (std::uint32_t i : found) {
      const Box& b = absorbed[i].box;
      if (b.min_x <= pb.max_x && b.max_x >= pb.min_x && b.max_y >= pb.min_y && b.min_y <= pb.max_y) over.push_back(absorbed[i].ring);
    }
    const Point p = interior_point(pc, over);
    for (std::size_t s = art.shapes.size(); s-- > 0;) {
      const ArtShape& sh = art.shapes[s];
      if (!sh.style.fill || sh.style.fill->a == 0 || !shape_box[s].contains(p)) continue;
      int w = 0;
      for (std::uint32_t c = sh.first_curve; c < sh.first_curve + sh.curve_count; ++c)
        if (own[c]) w += winding(own[c]->points, p);
      const bool inside = sh.style.fill_rule == FillRule::EvenOdd ? (w % 2 != 0) : w != 0;
      if (inside) {
        pc.fill = sh.style.fill;
        break;
      }
    }
  }
  if (options.filled_only)
    pieces.erase(std::remove_if(pieces.begin(), pieces.end(), [](const Piece& p) { return !p.fill; }), pieces.end());
  // Deterministic ids: by the outer ring's lowest vertex.
  struct Key {
    Point m;
    std::uint32_t face, index;
  };
  std::vector<Key> keys;
  keys.reserve(pieces.size());
  for (std::uint32_t i = 0; i < pieces.size(); ++i) {
    Point m = pieces[i].outer.front();
    for (const Point& q : pieces[i].outer)
      if (q.x < m.x || (q.x == m.x && q.y < m.y)) m = q;
    keys.push_back({m, pieces[i].face, i});
  }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    if (a.m.x != b.m.x) return a.m.x < b.m.x;
    if (a.m.y != b.m.y) return a.m.y < b.m.y;
    return a.face < b.face;
  });
  std::vector<Piece> sorted;
  sorted.reserve(pieces.size());
  for (const Key& k : keys) sorted.push_back(std::move(pieces[k.index]));
  for (std::uint32_t i = 0; i < sorted.size(); ++i) sorted[i].id = i + 1;
  return sorted;
}

}  // namespace kerf
