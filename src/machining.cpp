// SPDX-License-Identifier: GPL-3.0-or-later
// Machinability checks: closing/opening by the bit, curvature on the art, stock fit, fit
// compensation; every finding attributed to art curves. docs/machining.md.

#include <kerf/machining.h>
#include <kerf/detail/poly.h>
#include <kerf/rectangle_fit.h>
#include <kerf/tolerance.h>

#include "morphology_cycles.h"
#include "large_alloc.h"
#include "parallel.h"
#include "segment_grid.h"
#include "winding.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <optional>

namespace kerf {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct BSeg {
  Point a, b;
  std::uint32_t ring = 0, index = 0;
};
using Grid = detail::SegmentGrid<BSeg>;

Region to_region(const Cut& c) { return {c.outer, c.holes, c.area}; }

Box bounds_of(const Region& r) {
  Box b;
  for (const Point& p : r.outer) b.add(p);
  return b;
}
Box bounds_of(const std::vector<Region>& rs) {
  Box b;
  for (const Region& r : rs) b.add(bounds_of(r));
  return b;
}
Box grown(Box b, double d) {
  if (b.empty()) return b;
  return {b.min_x - d, b.min_y - d, b.max_x + d, b.max_y + d};
}
bool overlaps(const Box& a, const Box& b) {
  return !a.empty() && !b.empty() && a.min_x <= b.max_x && b.min_x <= a.max_x && a.min_y <= b.max_y && b.min_y <= a.max_y;
}

template <class F>
void for_edges(const Region& r, F&& f) {
  auto ring = [&](const std::vector<Point>& pts, std::uint32_t ri) {
    for (std::uint32_t i = 0, n = static_cast<std::uint32_t>(pts.size()); i < n; ++i) f(pts[i], pts[(i + 1) % n], ri, i);
  };
  ring(r.outer, 0);
  for (std::size_t h = 0; h < r.holes.size(); ++h) ring(r.holes[h], static_cast<std::uint32_t>(h + 1));
}
template <class F>
void for_edges(const std::vector<Region>& rs, F&& f) {
  for (const Region& r : rs) for_edges(r, f);
}

Grid boundary_grid(const std::vector<Region>& rs, double cell) {
  detail::LargeVector<BSeg> segs;
  for_edges(rs, [&](Point a, Point b, std::uint32_t ri, std::uint32_t i) { segs.push_back({a, b, ri, i}); });
  return Grid(std::move(segs), cell);
}

// A grid over the boundaries of the regions rs[which[k]], each segment tagged with k (in
// BSeg::ring, where boundary_grid keeps the ring): which region a point is near.
Grid region_grid(const std::vector<Region>& rs, const std::vector<std::uint32_t>& which, double cell) {
  detail::LargeVector<BSeg> segs;
  for (std::uint32_t k = 0; k < which.size(); ++k)
    for_edges(rs[which[k]], [&](Point a, Point b, std::uint32_t, std::uint32_t i) { segs.push_back({a, b, k, i}); });
  return Grid(std::move(segs), cell);
}

// The items 0, ..., n - 1, each the regions regions(k), in groups, each item within `reach` of
// another of its group (single linkage); each group in index order, the groups by their first
// index. The items' regions are interior-disjoint, so two items lie within reach of each other
// when a vertex of one lies within reach of an edge of the other. Only items whose boxes come
// that close are compared, each pair through a grid of one's edges.
template <class F>
std::vector<std::vector<std::size_t>> near_groups(std::size_t n, F&& regions, double reach) {
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto root = [&](std::size_t k) {
    while (parent[k] != k) k = parent[k] = parent[parent[k]];
    return k;
  };
  std::vector<Box> box(n);
  for (std::size_t k = 0; k < n; ++k) box[k] = grown(bounds_of(regions(k)), reach);
  std::vector<std::optional<Grid>> grid(n);
  for (std::size_t j = 1; j < n; ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if (root(i) == root(j) || !overlaps(box[i], box[j])) continue;
      if (!grid[j]) grid[j].emplace(boundary_grid(regions(j), std::max(reach, 0.05)));
      bool near = false;
      auto within = [&](const Grid& g, Point p) {
        g.near(p, p, reach, [&](std::uint32_t k) { near |= squared_distance_to_segment(p, g.segs()[k].a, g.segs()[k].b) <= reach * reach; });
      };
      for_edges(regions(i), [&](Point p, Point, std::uint32_t, std::uint32_t) { if (!near) within(*grid[j], p); });
      if (!near) {
        if (!grid[i]) grid[i].emplace(boundary_grid(regions(i), std::max(reach, 0.05)));
        for_edges(regions(j), [&](Point p, Point, std::uint32_t, std::uint32_t) { if (!near) within(*grid[i], p); });
      }
      if (near) parent[root(j)] = root(i);
    }
  }
  std::vector<std::vector<std::size_t>> groups;
  std::vector<std::size_t> slot(n, SIZE_MAX);
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t& g = slot[root(k)];
    if (g == SIZE_MAX) g = groups.size(), groups.emplace_back();
    groups[g].push_back(k);
  }
  return groups;
}

// Distance from p to the nearest segment of the grid, searching outwards; INFINITY when empty.
// `which` gets the nearest segment, the first in the grid's order among equally near ones (a
// point on a corner's bisector is as near to both edges): which one must not depend on the
// order the cells are scanned in, i.e. on the cell size.
double nearest_distance(const Grid& g, Point p, double start, const BSeg** which = nullptr) {
  if (g.segs().empty()) return INFINITY;
  double best2 = INFINITY;  // squared: one square root per query, not per segment
  std::uint32_t best_k = UINT32_MAX;
  for (double r = start;; r *= 2) {
    g.near(p, p, r, [&](std::uint32_t k) {
      const BSeg& s = g.segs()[k];
      const double d2 = squared_distance_to_segment(p, s.a, s.b);
      if (d2 < best2 || (d2 == best2 && k < best_k)) {
        best2 = d2, best_k = k;
        if (which) *which = &s;
      }
    });
    if (best2 <= r * r || r > 1e7) return std::sqrt(best2);
  }
}

// Distances from a sequence of points to a grid's segments. The distance is 1-Lipschitz, so
// each search starts at the radius the previous answer bounds (previous distance plus the
// step between the points): the first round is tight and finds the same minimum a wider search
// would.
class DistanceWalk {
 public:
  DistanceWalk(const Grid& g, double first_radius) : g_(g), first_(first_radius) {}
  double operator()(Point p) {
    const double start = have_ ? (last_ + distance(last_p_, p)) * (1 + 1e-9) + 1e-12 : first_;
    last_ = nearest_distance(g_, p, start);
    last_p_ = p;
    have_ = std::isfinite(last_);
    return last_;
  }

 private:
  const Grid& g_;
  double first_, last_ = 0;
  Point last_p_;
  bool have_ = false;
};

// False when every point of the region's boundary lies within `lim` of the grid's segments
// (so every boundary sample does), decided edge by edge: an edge ab is within lim of a segment
// S when both a and b are (the distance to S is convex along ab). S is the nearest segment to
// a, or to b, kept for the following edges while it serves; true ("may exceed") as soon as an
// edge is not settled by either, without deciding it. The margin covers the rounding of the
// samples' positions and of the distances measured to them.
bool may_exceed(const Region& d, const Grid& g, double lim) {
  const BSeg* S = nullptr;
  bool exceed = false;
  for_edges(d, [&](Point a, Point b, std::uint32_t, std::uint32_t) {
    if (exceed) return;
    const double margin = 1e-9 + 1e-14 * std::max({std::abs(a.x), std::abs(a.y), std::abs(b.x), std::abs(b.y)});
    auto serves = [&](const BSeg* s) {
      return s && std::sqrt(squared_distance_to_segment(a, s->a, s->b)) <= lim - margin &&
             std::sqrt(squared_distance_to_segment(b, s->a, s->b)) <= lim - margin;
    };
    if (serves(S)) return;
    const BSeg* s = nullptr;
    nearest_distance(g, a, lim, &s);
    if (serves(s)) return void(S = s);
    nearest_distance(g, b, lim, &s);
    if (serves(s)) return void(S = s);
    exceed = true;
  });
  return exceed;
}

// Vertices of the region plus points along its edges no farther apart than `step`.
std::vector<Point> boundary_samples(const Region& r, double step) {
  std::vector<Point> out;
  for_edges(r, [&](Point a, Point b, std::uint32_t, std::uint32_t) {
    out.push_back(a);
    const int k = std::min(1024, static_cast<int>(std::ceil(distance(a, b) / step)));
    for (int i = 1; i < k; ++i) out.push_back(lerp(a, b, static_cast<double>(i) / k));
  });
  return out;
}

// ---- Attribution: from points near a piece's boundary to art curves and parameters. ----

class Attributor {
 public:
  Attributor(const Art& art, const Piece& piece) : art_(art), piece_(piece), grid_(boundary_grid({Region{piece.outer, piece.holes, 0}}, 1.0)) {
    auto prefix = [](const std::vector<Point>& ring) {  // arc length to each vertex, the perimeter last
      std::vector<double> P(ring.size() + 1, 0.0);
      for (std::size_t i = 0; i < ring.size(); ++i) P[i + 1] = P[i] + distance(ring[i], ring[(i + 1) % ring.size()]);
      return P;
    };
    prefix_.push_back(prefix(piece.outer));
    for (const auto& h : piece.holes) prefix_.push_back(prefix(h));
  }

  /// The art curve stretches along the piece boundary nearest to the points.
  std::vector<CurveSpan> spans(const std::vector<Point>& pts) {
    // Each point goes to its nearest boundary edge; along a run the position (edge index plus
    // the fraction along the edge) orders the curve parameter, so only the first and last point
    // of each stretch need the exact parameter on the curve. The points of one finding lie in a
    // box; where consecutive points along a run are farther apart along the boundary than the
    // box's perimeter, the boundary between them leaves the box (around a block beyond a neck,
    // say): the run's points are cut there into stretches of their own. A run around a whole
    // closed curve (its seam at both ends) is a circle, cut at those gaps too, or, with none,
    // at its largest gap, which may pass through the seam.
    struct Hit {
      double pos, arc;  // position along the run (edges), arc length from the run's start
      Point p;
    };
    std::map<std::size_t, std::vector<Hit>> hits;
    Box box;
    for (const Point& p : pts) {
      const BSeg* s = nullptr;
      if (!std::isfinite(nearest_distance(grid_, p, 0.25, &s)) || !s) continue;
      const std::vector<Point>& ring = s->ring == 0 ? piece_.outer : piece_.holes[s->ring - 1];
      const auto n = static_cast<std::uint32_t>(ring.size());
      for (std::size_t r = 0; r < piece_.runs.size(); ++r) {
        const Run& run = piece_.runs[r];
        const std::uint32_t k = (s->index + n - run.first_vertex) % n;
        if (run.ring != s->ring || run.vertex_count < 2 || k >= run.vertex_count - 1) continue;
        const double f = segment_parameter(p, s->a, s->b);
        const std::vector<double>& P = prefix_[s->ring];  // arc length from the run's start to its vertex k, then along edge k
        const std::uint32_t e = run.first_vertex + k;
        const double to_k = e < n ? P[e] - P[run.first_vertex] : P[n] - P[run.first_vertex] + P[e - n];
        hits[r].push_back({k + f, to_k + f * (P[s->index + 1] - P[s->index]), p});
        box.add(p);
        break;
      }
    }
    const double apart = box.empty() ? 0 : 2 * ((box.max_x - box.min_x) + (box.max_y - box.min_y));
    acc_.clear();
    for (auto& entry : hits) {
      std::vector<Hit>& hv = entry.second;  // a plain reference: clang 14 cannot capture a structured binding
      const Run& run = piece_.runs[entry.first];
      const std::vector<double>& P = prefix_[run.ring];
      const double perimeter = P.back();
      std::stable_sort(hv.begin(), hv.end(), [](const Hit& x, const Hit& y) { return x.pos < y.pos; });
      const bool circle = run.vertex_count >= P.size() && hv.size() > 1;  // the whole ring
      // Cuts: after hit i the boundary to hit i + 1 leaves the box (on a circle, the last hit
      // wraps to the first through the seam).
      std::vector<std::size_t> cuts;
      for (std::size_t i = 0; i + 1 < hv.size(); ++i)
        if (hv[i + 1].arc - hv[i].arc > apart) cuts.push_back(i);
      if (circle) {
        const double through_seam = hv.front().arc + perimeter - hv.back().arc;
        if (through_seam > apart) {
          cuts.push_back(hv.size() - 1);
        } else if (cuts.empty()) {  // no long gap: cut at the largest
          std::size_t widest = hv.size() - 1;
          double gap = through_seam;
          for (std::size_t i = 0; i + 1 < hv.size(); ++i)
            if (hv[i + 1].arc - hv[i].arc > gap) gap = hv[i + 1].arc - hv[i].arc, widest = i;
          cuts.push_back(widest);
        }
      }
      // Stretches between the cuts; on a circle the one across the seam joins the last hits to
      // the first.
      auto stretch = [&](std::size_t first, std::size_t last, bool wraps) {
        while (last > 0 && last != first && hv[last - 1].pos == hv[last].pos) --last;  // the first point at each end
        const double a = parameter(run, hv[first].p), b = parameter(run, hv[last].p);
        if (!wraps) {
          acc_.push_back({run.curve, {std::min(a, b), std::max(a, b)}});
        } else {  // from a to the run's end and from its start to b, through the seam
          acc_.push_back({run.curve, {std::min(a, run.t1), std::max(a, run.t1)}});
          acc_.push_back({run.curve, {std::min(run.t0, b), std::max(run.t0, b)}});
        }
      };
      if (!circle) {
        std::size_t first = 0;
        for (const std::size_t c : cuts) stretch(first, c, false), first = c + 1;
        stretch(first, hv.size() - 1, false);
      } else {
        // cuts is not empty: stretches from after each cut to the next cut, the last one
        // (from after the final cut round to the first cut) through the seam unless the
        // final cut is at the last hit.
        for (std::size_t j = 0; j + 1 < cuts.size(); ++j) stretch(cuts[j] + 1, cuts[j + 1], false);
        const std::size_t from = (cuts.back() + 1) % hv.size(), to = cuts.front();
        stretch(from, to, from > to);
      }
    }
    return merged();
  }

 private:
  // The recorded stretches, merged per curve (closed curves may wrap through their start).
  std::vector<CurveSpan> merged() const {
    std::map<std::uint32_t, std::vector<std::pair<double, double>>> per;
    for (const auto& [c, lh] : acc_) per[c].push_back(lh);
    std::vector<CurveSpan> out;
    for (auto& [c, v] : per) {
      std::sort(v.begin(), v.end());
      std::vector<std::pair<double, double>> m;
      for (const auto& iv : v) {
        if (!m.empty() && iv.first <= m.back().second + 1e-9) m.back().second = std::max(m.back().second, iv.second);
        else m.push_back(iv);
      }
      if (m.size() > 1 && art_.curves[c].closed && m.front().first <= 1e-9 && m.back().second >= 1 - 1e-9) {
        m.front().first = m.back().first;  // wraps through the start: t0 > t1
        m.pop_back();
      }
      for (const auto& iv : m) out.push_back({c, iv.first, iv.second});
    }
    return out;
  }

  // The normalised parameter of the closest point to p on the run's stretch of its curve.
  double parameter(const Run& run, Point p) const {
    const double lo = std::min(run.t0, run.t1), hi = std::max(run.t0, run.t1);
    const auto& segs = art_.curves[run.curve].segments;
    const auto K = static_cast<double>(segs.size());
    if (segs.empty() || hi <= lo) return lo;
    const auto k0 = static_cast<std::size_t>(std::clamp(std::floor(lo * K), 0.0, K - 1));
    const auto k1 = static_cast<std::size_t>(std::clamp(std::ceil(hi * K) - 1, 0.0, K - 1));
    // Segments in order of their control boxes' distance; stop once a box is farther than the
    // best point found (the convex hull property: the segment lies in its control box).
    std::vector<std::pair<double, std::size_t>> order;
    order.reserve(k1 - k0 + 1);
    for (std::size_t k = k0; k <= k1; ++k) {
      const Box b = control_bounds(segs[k]);
      const double dx = std::max({b.min_x - p.x, 0.0, p.x - b.max_x}), dy = std::max({b.min_y - p.y, 0.0, p.y - b.max_y});
      order.push_back({std::hypot(dx, dy), k});
    }
    std::sort(order.begin(), order.end());
    double best_d = INFINITY, best_t = lo;
    for (const auto& [box_d, k] : order) {
      if (box_d > best_d) break;
      const Nearest nr = nearest(segs[k], p);
      if (nr.distance < best_d) best_d = nr.distance, best_t = std::clamp((static_cast<double>(k) + nr.t) / K, lo, hi);
    }
    return best_t;
  }

  const Art& art_;
  const Piece& piece_;
  Grid grid_;
  std::vector<std::vector<double>> prefix_;  // per ring (outer, then holes): arc length to each vertex
  std::vector<std::pair<std::uint32_t, std::pair<double, double>>> acc_;  // (curve, parameter range)
};

// A piece's attributor, built on first use (no spans for a piece id that is not among the
// pieces). One per task: its grid's query bookkeeping is not safe to share across threads.
class LazyAttributor {
 public:
  LazyAttributor(const Art& art, const Piece* piece) : art_(art), piece_(piece) {}
  std::vector<CurveSpan> spans(const std::vector<Point>& pts) {
    if (!piece_) return {};
    if (!attributor_) attributor_.emplace(art_, *piece_);
    return attributor_->spans(pts);
  }

 private:
  const Art& art_;
  const Piece* piece_;
  std::optional<Attributor> attributor_;
};

// ---- Concave curvature on the art. ----

// Power-basis polynomials, coefficients by ascending degree.
using Poly = std::array<double, 13>;
Poly mul(const Poly& a, const Poly& b) {
  Poly r{};
  for (int i = 0; i < 13; ++i)
    for (int j = 0; i + j < 13; ++j) r[i + j] += a[i] * b[j];
  return r;
}
Poly sub(Poly a, const Poly& b) {
  for (int i = 0; i < 13; ++i) a[i] -= b[i];
  return a;
}
Poly scale(Poly a, double s) {
  for (double& x : a) x *= s;
  return a;
}
Poly deriv(const Poly& a) {
  Poly r{};
  for (int i = 1; i < 13; ++i) r[i - 1] = i * a[i];
  return r;
}
double at(const Poly& a, double t) {
  double v = 0;
  for (int i = 12; i >= 0; --i) v = v * t + a[i];
  return v;
}
int degree(const Poly& a) {
  for (int i = 12; i > 0; --i)
    if (a[i] != 0) return i;
  return 0;
}
void roots(const Poly& a, double lo, double hi, std::vector<double>& out) {
  const int n = degree(a);
  if (n == 0) return;
  const auto b = detail::to_bernstein<13>(a.data(), n);
  detail::bernstein_roots(b, 0.0, 1.0, [&](double t) {
    if (t > lo && t < hi) out.push_back(t);
  });
}

struct Coords {
  Poly x{}, y{};
};
Coords power_basis(const Segment& s) {
  Coords c;
  double x[4] = {}, y[4] = {};
  detail::power_basis(s, x, y);
  std::copy(x, x + 4, c.x.begin());
  std::copy(y, y + 4, c.y.begin());
  return c;
}

struct Span {
  double a, b;       // normalised curve parameters, a < b (a > b: across a closed curve's seam)
  double min_radius;
  double at_t;       // normalised parameter of the minimum
};

// A lower bound on the radius of curvature over the whole segment: |B'|³ / |B' × B''| >=
// |B'|² / |B''| >= min |B'|² / max |B''|, with min |B'| the distance from the origin to the
// convex hull of the hodograph's control points and max |B''| the largest control point of the
// second derivative (both polynomials lie in the hulls of their control points).
double min_radius_bound(const Segment& s) {
  const int n = s.degree();
  std::array<Vec2, 3> d{};
  for (int i = 0; i < n; ++i) d[i] = n * (s.p[i + 1] - s.p[i]);
  double dd = 0;
  for (int i = 0; i + 1 < n; ++i) dd = std::max(dd, length((n - 1) * (d[i + 1] - d[i])));
  const Point o{0, 0};
  auto at = [&](int i) { return o + d[i]; };
  double lo2 = INFINITY;
  for (int i = 0; i < n; ++i) lo2 = std::min(lo2, squared_distance_to_segment(o, at(i), at((i + 1) % n)));
  if (n == 3) {  // the origin inside the triangle: the speed may vanish
    const double c0 = cross(d[1] - d[0], -1.0 * d[0]), c1 = cross(d[2] - d[1], -1.0 * d[1]), c2 = cross(d[0] - d[2], -1.0 * d[2]);
    if ((c0 >= 0 && c1 >= 0 && c2 >= 0) || (c0 <= 0 && c1 <= 0 && c2 <= 0)) lo2 = 0;
  }
  return dd > 0 ? lo2 / dd : INFINITY;
}

// Spans of segment k (local parameters [a, b]) where the boundary, traversed with the piece on
// its left in direction `sign` along the curve, turns right with radius below r. Decided on
// polynomials: the turn direction is the sign of c = x'y'' - y'x'', and radius < r exactly when
// h = r^2 c^2 - |B'|^6 > 0; interval ends are roots of c and h, isolated by Bernstein
// subdivision; the minimum radius is at an end or a root of (c^2 / |B'|^6)'.
void concave_spans(const Segment& s, std::size_t k, double K, double a, double b, int sign, double r, std::vector<Span>& out) {
  if (s.kind == SegmentKind::Line) return;
  // Curving gently everywhere: no stretch tighter than r (the root isolation below would find
  // none; the margin covers the bound's rounding).
  if (min_radius_bound(s) > r * (1 + 1e-6)) return;
  const Coords P = power_basis(s);
  const Poly dx = deriv(P.x), dy = deriv(P.y), ddx = deriv(dx), ddy = deriv(dy);
  const Poly c = sub(mul(dx, ddy), mul(dy, ddx));
  const Poly s2 = [&] {
    Poly q = mul(dx, dx);
    const Poly yy = mul(dy, dy);
    for (int i = 0; i < 13; ++i) q[i] += yy[i];
    return q;
  }();
  const Poly h = sub(scale(mul(c, c), r * r), mul(mul(s2, s2), s2));
  std::vector<double> cuts{a, b};
  roots(c, a, b, cuts);
  roots(h, a, b, cuts);
  std::sort(cuts.begin(), cuts.end());
  const Poly g = sub(scale(mul(deriv(c), s2), 2), scale(mul(c, deriv(s2)), 3));
  std::vector<double> crit;
  roots(g, a, b, crit);
  // The radius from the Bernstein derivatives, which vanish exactly where a control point lies
  // on its end point; there (and at a cusp) the radius tends to 0: B' ~ (t - t0) a +
  // (t - t0)^2 b makes B' x B'' ~ (t - t0)^2 (a x b) against |B'|^3 ~ |t - t0|^3. Until
  // 2026-12-25 it came from the power-form polynomials, whose squared speed there is rounding
  // (slightly negative: a NaN radius, the span reported infinitely large at the curve's start;
  // exactly 0: infinite; slightly positive: anything): such a bend was reported at 0.8 mm,
  // even 75 mm against a 3 mm limit.
  auto radius = [&](double t) {
    const Vec2 d1 = derivative(s, t);
    const double v2 = dot(d1, d1);
    if (v2 == 0) return 0.0;
    const double cv = std::abs(cross(d1, second_derivative(s, t)));
    return cv > 0 ? std::pow(v2, 1.5) / cv : INFINITY;
  };
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double u = cuts[i], v = cuts[i + 1];
    if (!(v > u)) continue;
    const double m = 0.5 * (u + v);
    if (!(sign * at(c, m) < 0 && at(h, m) > 0)) continue;
    Span sp{(static_cast<double>(k) + u) / K, (static_cast<double>(k) + v) / K, INFINITY, 0};
    auto consider = [&](double t) {
      const double rr = radius(t);
      if (rr < sp.min_radius) sp.min_radius = rr, sp.at_t = (static_cast<double>(k) + t) / K;
    };
    consider(u), consider(v), consider(m);
    for (double t : crit)
      if (t > u && t < v) consider(t);
    // The span comes from the power-form signs. Where the radius measured from the Bernstein
    // derivatives is nowhere below r, or the stretch lies within a grid step of its chord (its
    // sub-curve's control points do, so it does), it is rounding, not a bend: a cubic drawn
    // straight with its control points on its ends (openmoji's "C a a b b") gave a span of
    // radius 0 at its end and, elsewhere, one 1e-16 long of infinite radius (until 2026-12-25).
    if (!(sp.min_radius < r)) continue;
    {
      const Segment piece = subsegment(s, u, v);
      const Point a0 = piece.start(), a1 = piece.end();
      double off = 0;
      for (int j = 0; j <= piece.degree(); ++j) off = std::max(off, distance_to_segment(piece.p[j], a0, a1));
      if (off < kGridQuantumMm) continue;
    }
    if (!out.empty() && std::abs(out.back().b - sp.a) <= 1e-12) {  // continues across segments
      if (sp.min_radius < out.back().min_radius) out.back().min_radius = sp.min_radius, out.back().at_t = sp.at_t;
      out.back().b = sp.b;
    } else {
      out.push_back(sp);
    }
  }
}

Point curve_point(const ArtCurve& curve, double t) {
  const auto K = static_cast<double>(curve.segments.size());
  const double x = std::clamp(t * K, 0.0, K);
  const auto k = static_cast<std::size_t>(std::min(std::floor(x), K - 1));
  return eval(curve.segments[k], x - static_cast<double>(k));
}

// ---- Size. ----

// A straight split of an oversize cut into two sides that each fit W x H: lines in 32
// directions, 31 offsets each across the cut's extent; each side is judged by the convex hull
// of its vertices and the line's crossings (the hull of a polygon cut by a half-plane), the
// cut length is the part of the line inside the cut (crossings paired by parity). The shortest
// line whose sides both fit wins (the first in scan order among equal lengths); returns its
// first and last crossing, or nothing. Lines are measured first and tested shortest first, so
// the fit tests stop at the winner.
std::vector<Point> suggest_split(const Region& cut, double W, double H) {
  std::vector<const std::vector<Point>*> rings{&cut.outer};
  for (const auto& h : cut.holes) rings.push_back(&h);
  const Point c = bounds_of(cut).centre();
  const int dirs = 32, offsets = 31;
  struct Line {
    Vec2 n, u;
    double s;
  };
  // One line: its two sides' points and the crossings' positions along it.
  std::vector<Point> left, right;
  std::vector<double> along;
  auto cut_by = [&](const Line& l) {
    left.clear(), right.clear(), along.clear();
    for (const auto* ring : rings)
      for (std::size_t e = 0, m = ring->size(); e < m; ++e) {
        const Point p = (*ring)[e], q = (*ring)[(e + 1) % m];
        const double dp = dot(p - c, l.n) - l.s, dq = dot(q - c, l.n) - l.s;
        (dp < 0 ? left : right).push_back(p);
        if ((dp < 0) != (dq < 0)) {
          const Point x = lerp(p, q, dp / (dp - dq));
          left.push_back(x), right.push_back(x);
          along.push_back(dot(x - c, l.u));
        }
      }
    std::sort(along.begin(), along.end());
    return along.size() >= 2 && left.size() >= 3 && right.size() >= 3;
  };
  std::vector<Line> lines;
  std::vector<std::pair<double, std::uint32_t>> by_length;
  for (int i = 0; i < dirs; ++i) {
    const double th = kPi * i / dirs;
    const Vec2 n{std::cos(th), std::sin(th)}, u{-n.y, n.x};  // line: dot(p - c, n) = s
    double lo = INFINITY, hi = -INFINITY;
    for (const Point& p : cut.outer) lo = std::min(lo, dot(p - c, n)), hi = std::max(hi, dot(p - c, n));
    for (int k = 1; k <= offsets; ++k) {
      const Line l{n, u, lo + (hi - lo) * k / (offsets + 1)};
      if (!cut_by(l)) continue;
      double len = 0;
      for (std::size_t j = 0; j + 1 < along.size(); j += 2) len += along[j + 1] - along[j];
      if (!(len < INFINITY)) continue;
      by_length.push_back({len, static_cast<std::uint32_t>(lines.size())});
      lines.push_back(l);
    }
  }
  std::sort(by_length.begin(), by_length.end());
  for (const auto& [len, k] : by_length) {
    cut_by(lines[k]);
    if (!fits_rectangle(convex_hull(left), W, H) || !fits_rectangle(convex_hull(right), W, H)) continue;
    const Point base = c + lines[k].s * lines[k].n;
    return {base + along.front() * lines[k].u, base + along.back() * lines[k].u};
  }
  return {};
}

MachiningIssue make_issue(const char* kind, const char* severity, std::uint32_t piece, Point at, double measured, double limit) {
  MachiningIssue is;
  is.kind = kind, is.severity = severity, is.piece = piece, is.at = at, is.measured = measured, is.limit = limit;
  return is;
}

// Twice the largest radius at which the erosion of the cut clipped to `w` (grid-snapped) still
// joins points e0 and e1, bisected down to tol from hi = rf - 2 tol; 2 rf (no bottleneck under
// the minimum feature) where no radius up to hi parts them. With `from` > 0, nothing (-1) where
// the erosion at `from` already parts them: they are not joined inside the window at all.
Expected<double> waist(const std::vector<Region>& C, Point e0, Point e1, const Box& w, double rf, double tol, double from = 0) {
  auto on_grid = [](double v) { return std::round(v / kGridQuantumMm) * kGridQuantumMm; };
  const double x0 = on_grid(w.min_x), y0 = on_grid(w.min_y), x1 = on_grid(w.max_x), y1 = on_grid(w.max_y);
  const Region window{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, {}, (x1 - x0) * (y1 - y0)};
  auto local = intersection(C, {window});
  if (!local) return local.error();
  auto joined_at = [&](double s) -> Expected<bool> {
    auto G = detail::opening_first_step(*local, detail::MatchedDisks(s, tol));
    if (!G) return G.error();
    return std::any_of(G->begin(), G->end(), [&](const Region& g) { return contains(g, e0) && contains(g, e1); });
  };
  double lo = from, hi = rf - 2 * tol;
  if (from > 0) {
    auto j = joined_at(from);
    if (!j) return j.error();
    if (!*j) return -1.0;
  }
  bool parted = false;
  while (hi - lo > tol) {
    const double mid = 0.5 * (lo + hi);
    auto j = joined_at(mid);
    if (!j) return j.error();
    if (*j) lo = mid;
    else hi = mid, parted = true;
  }
  return parted ? 2 * hi : 2 * rf;
}

// The nearest points of every two cores (components of E, by ring index in `cores`) nearer
// each other than `reach`.
struct NearPoints {
  double d2 = INFINITY;
  Point p, q;  // on cores a and b, a < b
};
using CorePairs = std::map<std::pair<std::uint32_t, std::uint32_t>, NearPoints>;
CorePairs core_pairs(const Grid& cores, double reach) {
  CorePairs pairs;
  for (const BSeg& s : cores.segs())
    cores.near(s.a, s.b, reach, [&](std::uint32_t i) {
      const BSeg& o = cores.segs()[i];
      if (o.ring <= s.ring) return;
      // Segments of distinct cores do not cross: the nearest points include an end.
      NearPoints best;
      auto consider = [&](Point x, Point a, Point b, bool x_on_s) {
        const Point c = lerp(a, b, segment_parameter(x, a, b));
        const double d2 = dot(x - c, x - c);
        if (d2 < best.d2) best = x_on_s ? NearPoints{d2, x, c} : NearPoints{d2, c, x};
      };
      consider(s.a, o.a, o.b, true), consider(s.b, o.a, o.b, true);
      consider(o.a, s.a, s.b, false), consider(o.b, s.a, s.b, false);
      if (!(best.d2 <= reach * reach)) return;
      NearPoints& n = pairs[{s.ring, o.ring}];
      if (best.d2 < n.d2) n = best;
    });
  return pairs;
}

// Appends the spans `to` does not hold yet.
void add_spans(std::vector<CurveSpan>& to, const std::vector<CurveSpan>& from) {
  for (const CurveSpan& c : from)
    if (std::find_if(to.begin(), to.end(), [&](const CurveSpan& d) { return d.curve == c.curve && d.t0 == c.t0 && d.t1 == c.t1; }) == to.end())
      to.push_back(c);
}

// The width of a bridge between cores a and b of a cut (components of E, its erosion by rf)
// where the lost part t touches both: the bottleneck of the cut near t (`waist`) between the
// two cores' points nearest t, in a window around t (t's box grown by 2 rf + 4 tol + `touch`)
// that holds the strip across and those points, so that only this bridge joins them there:
// another bridge between the same cores farther away does not count. Joined at radius s: a disk
// of radius s passes, the bottleneck is at least 2 s; apart at hi: it is under 2 (hi + tol).
// The bisection starts at rf - 2 tol, where the outer polygon still fits at the cores' boundary
// points; 2 rf (not fragile) where no radius up to that start parts them: E parted them within
// the polygons' slack of the minimum feature. The bridge is at the midpoint of the two points
// (the first, where the midpoint is outside the cut: points of a bridge's window may be farther
// apart than 2 rf): the two wedges of one waist are at one place.
struct Bridge {
  double width = 0;
  Point at;
};
Point between(const std::vector<Region>& C, Point p, Point q) {
  const Point mid = lerp(p, q, 0.5);
  for (const Region& c : C)
    if (contains(c, mid)) return mid;
  return p;
}
Expected<Bridge> bridge_width(const std::vector<Region>& C, const Grid& cores, const CorePairs& pairs, std::uint32_t a, std::uint32_t b,
                              const Region& t, const std::vector<Point>& pts, double rf, double touch, double tol) {
  Point end[2];
  double best2[2] = {INFINITY, INFINITY};
  for (const Point& p : pts)
    cores.near(p, p, touch, [&](std::uint32_t i) {
      const BSeg& q = cores.segs()[i];
      const int side = q.ring == a ? 0 : q.ring == b ? 1 : -1;
      if (side < 0) return;
      const Point c = lerp(q.a, q.b, segment_parameter(p, q.a, q.b));
      const double d2 = dot(p - c, p - c);
      if (d2 < best2[side]) best2[side] = d2, end[side] = c;
    });
  if (!std::isfinite(best2[0]) || !std::isfinite(best2[1])) return Bridge{2 * rf, {}};
  const Box window = grown(bounds_of(t), 2 * rf + 4 * tol + touch);
  // The two cores' nearest points, where they lie in the window: the waist itself, the same
  // for both wedges beside it.
  if (auto n = pairs.find({std::min(a, b), std::max(a, b)}); n != pairs.end() && window.contains(n->second.p) && window.contains(n->second.q))
    end[0] = n->second.p, end[1] = n->second.q;
  auto w = waist(C, end[0], end[1], window, rf, tol);
  if (!w) return w.error();
  return Bridge{*w, between(C, end[0], end[1])};
}

// Breaks of E that no lost part shows. Where a short waist is just under the minimum feature,
// E comes apart there but what the opening loses are wedges beside the waist thinner than the
// band, no region at all (an hourglass with a 0.78 mm waist and a 0.8 mm minimum feature; and
// whether one was found depended on the placement). So every pair of cores nearer each other than
// 2 rf is measured at its nearest points: where the cut clipped to a window around them
// (their box grown by 2 rf + 4 tol) joins them at radius `band` and parts them below rf - 2 tol,
// the bottleneck between them is narrower than the minimum feature: a finding at the midpoint
// of the two points, its region the cut within half the width and 2 tol of it, unless a
// fragile finding of the cut lies within rf + 4 tol (the bridge or neck the lost parts did show
// there). The disks of radius rf about the two points lie in the cut and overlap, so the
// segment between them and its midpoint are in it (`between` falls back to the first point
// only against rounding), and the two are never cores facing each other across a slit; their
// union is pinched to 2 sqrt(rf^2 - d^2 / 4) for points d apart, so pairs parted at `band`
// are those joined there by a neck thinner than 2 band, which report_necks finds.
std::optional<Error> report_breaks(const std::vector<Region>& C, const CorePairs& pairs, double rf, double band,
                                   double tol, std::uint32_t piece, double min_feature, LazyAttributor& attribution, std::size_t first_fragile,
                                   std::vector<MachiningIssue>& issues) {
  const std::size_t before = issues.size();
  const double r = rf + 4 * tol, r2 = r * r;
  std::vector<Box> boxes;  // of the cut's fragile findings so far, grown by r
  for (std::size_t k = first_fragile; k < before; ++k) {
    Box b = bounds_of(issues[k].region);
    b.add(issues[k].at);
    boxes.push_back(grown(b, r));
  }
  for (const auto& entry : pairs) {
    const NearPoints& n = entry.second;
    const Point at = between(C, n.p, n.q);
    auto near_finding = [&](std::size_t k) {
      if (!boxes[k - first_fragile].contains(at)) return false;
      if (dot(issues[k].at - at, issues[k].at - at) <= r2) return true;
      return std::any_of(issues[k].region.begin(), issues[k].region.end(), [&](const Region& g) { return contains(g, at) || distance_to_boundary(g, at) <= r; });
    };
    bool known = false;
    for (std::size_t k = first_fragile; k < before && !known; ++k) known = near_finding(k);
    if (known) continue;
    Box w;
    w.add(n.p), w.add(n.q);
    w = grown(w, 2 * rf + 4 * tol);
    auto width = waist(C, n.p, n.q, w, rf, tol, band);
    if (!width) return width.error();
    if (!(*width > 0) || !(*width < min_feature)) continue;
    const double radius = 0.5 * *width + 2 * tol;
    std::vector<Point> disk;
    for (const Vec2 v : disk_polygon(radius, tol, DiskBound::Outside)) disk.push_back(at + v);
    auto region = intersection(C, {Region{disk, {}, std::abs(ring_area(disk))}});
    if (!region) return region.error();
    std::vector<Point> blame;
    for (const Region& g : *region) {
      blame.insert(blame.end(), g.outer.begin(), g.outer.end());
      for (const auto& h : g.holes) blame.insert(blame.end(), h.begin(), h.end());
    }
    MachiningIssue is = make_issue("fragile", "warning", piece, at, *width, min_feature);
    is.width = *width;
    is.curves = attribution.spans(blame);
    is.region = std::move(*region);
    issues.push_back(std::move(is));
  }
  return std::nullopt;
}

// Necks thinner than the band. The fragile regions are measured farther than `band` inside the
// cut, so a neck narrower than 2 band joining two solid parts (parts that survive the erosion by
// half the minimum feature: the components of E) lies wholly in the band and is not among them:
// the cut would come apart there, unreported. The cut shrunk by `grow` (band less its grid
// steps) falls apart at every such neck and only there (parts joined more than 2 grow wide stay
// one component, and the fragile regions see what joins them): each of its components holding a
// component of E is a solid part. Along the cut's rings (sampled every 2 band) every point
// within 2 band of a solid part's boundary is labelled with that part; a stretch of the ring
// from a point labelled with one part to the next labelled point, of another part, runs along a
// neck (nothing else joins them). Each neck has two such stretches, one per side, paired by
// their parts and nearness; each pair is a finding at the middle of its first side, `width`
// 2 band (the neck is narrower), its curves those of both sides, its region the neck between
// them (docs/machining.md, "Necks").
std::optional<Error> report_necks(const std::vector<Region>& C, const std::vector<Region>& E, const detail::MatchedDisks& disks,
                                  double band, std::uint32_t piece, double min_feature, LazyAttributor& attribution,
                                  std::vector<MachiningIssue>& issues) {
  std::vector<std::vector<Point>> cycles;
  detail::add_erosion_cycles(C, disks.grow, cycles);
  auto G = detail::positive_regions(cycles);
  if (!G) return G.error();
  std::vector<std::uint32_t> solid;  // indices into G of the parts holding a component of E
  for (const Region& e : E) {
    if (e.outer.empty()) continue;
    for (std::uint32_t g = 0; g < G->size(); ++g)
      if (contains((*G)[g], e.outer.front())) {
        if (std::find(solid.begin(), solid.end(), g) == solid.end()) solid.push_back(g);
        break;
      }
  }
  if (solid.size() < 2) return std::nullopt;
  const double reach = 2 * band;
  const Grid grid = region_grid(*G, solid, 2 * reach);  // segments tagged with their solid part
  auto part_near = [&](Point p) {
    std::int64_t part = -1;
    double best2 = reach * reach;
    grid.near(p, p, reach, [&](std::uint32_t s) {
      const BSeg& q = grid.segs()[s];
      const double d2 = squared_distance_to_segment(p, q.a, q.b);
      if (d2 <= best2) best2 = d2, part = q.ring;
    });
    return part;
  };
  struct Side {
    std::vector<Point> pts;  // along the ring, from a sample near part `a` to one near part `b`
    std::int64_t a, b;
  };
  std::vector<Side> sides;
  // Samples every `reach`, or fewer on huge rings (at most ~4 M in all): a coarser step only
  // places a side's ends less precisely, every vertex is a sample and labels still change at
  // every neck.
  double perimeter = 0;
  for_edges(C, [&](Point a, Point b, std::uint32_t, std::uint32_t) { perimeter += distance(a, b); });
  const double step = std::max(reach, perimeter / 4e6);
  for (const Region& c : C) {
    auto ring = [&](const std::vector<Point>& vertices) {
      // The ring sampled every `step` (its vertices included), so that where a side leaves a
      // part's reach along a long edge is known to a step.
      std::vector<Point> pts;
      for (std::size_t i = 0; i < vertices.size(); ++i) {
        const Point a = vertices[i], b = vertices[(i + 1) % vertices.size()];
        const auto steps = static_cast<std::size_t>(std::min(std::ceil(distance(a, b) / step), 4e6));
        for (std::size_t k = 0; k < std::max<std::size_t>(steps, 1); ++k) pts.push_back(lerp(a, b, static_cast<double>(k) / static_cast<double>(std::max<std::size_t>(steps, 1))));
      }
      const std::size_t n = pts.size();
      std::vector<std::int64_t> part(n);
      std::size_t start = n;
      for (std::size_t i = 0; i < n; ++i)
        if ((part[i] = part_near(pts[i])) >= 0 && start == n) start = i;
      if (start == n) return;
      for (std::size_t k = 1, last = start; k <= n; ++k) {
        const std::size_t i = (start + k) % n;
        if (part[i] < 0) continue;
        if (part[i] != part[last]) {
          Side sd{{}, part[last], part[i]};
          for (std::size_t j = last;; j = (j + 1) % n) {
            sd.pts.push_back(pts[j]);
            if (j == i) break;
          }
          sides.push_back(std::move(sd));
        }
        last = i;
      }
    };
    ring(c.outer);
    for (const auto& h : c.holes) ring(h);
  }
  auto middle = [](const std::vector<Point>& pts) {
    double total = 0;
    for (std::size_t i = 1; i < pts.size(); ++i) total += distance(pts[i - 1], pts[i]);
    for (std::size_t i = 1; i < pts.size(); ++i) {
      const double d = distance(pts[i - 1], pts[i]);
      if (d >= 0.5 * total) return lerp(pts[i - 1], pts[i], d > 0 ? 0.5 * total / d : 0.0);
      total -= 2 * d;
    }
    return pts.front();
  };
  // The other side of a neck: the same two parts, the nearest middle (the two sides run within
  // 2 band of each other, their ends within a sample step of the parts' reach). Quadratic in
  // the sides only through this comparison of two points.
  std::vector<Point> mid(sides.size());
  for (std::size_t s = 0; s < sides.size(); ++s) mid[s] = middle(sides[s].pts);
  std::vector<char> used(sides.size(), 0);
  for (std::size_t s = 0; s < sides.size(); ++s) {
    if (used[s]) continue;
    used[s] = 1;
    const Point at = mid[s];
    std::size_t other = sides.size();
    double best = INFINITY;
    for (std::size_t t = s + 1; t < sides.size(); ++t) {
      const bool same = (sides[t].a == sides[s].a && sides[t].b == sides[s].b) || (sides[t].a == sides[s].b && sides[t].b == sides[s].a);
      if (used[t] || !same) continue;
      const double d = distance(at, mid[t]);
      if (d < best) best = d, other = t;
    }
    std::vector<Point> neck = sides[s].pts;
    if (other < sides.size()) {
      used[other] = 1;
      neck.insert(neck.end(), sides[other].pts.begin(), sides[other].pts.end());
    }
    MachiningIssue is = make_issue("fragile", "warning", piece, at, 2 * band, min_feature);
    is.width = 2 * band;
    is.curves = attribution.spans(neck);
    const double area = std::abs(ring_area(neck));
    is.region = {Region{std::move(neck), {}, area}};
    issues.push_back(std::move(is));
  }
  return std::nullopt;
}

}  // namespace

std::size_t MachiningReport::count(const std::string& severity) const {
  return static_cast<std::size_t>(std::count_if(issues.begin(), issues.end(), [&](const MachiningIssue& i) { return i.severity == severity; }));
}

Expected<MachiningReport> check_machinability(const Art& art, const std::vector<Piece>& pieces, const std::vector<Cut>& cuts,
                                              const Tool& tool, const Stock& stock, const CheckOptions& options) {
  const detail::CallScope arena;  // the call's medium-sized scratch (src/large_alloc.h)
  const double r = 0.5 * tool.diameter_mm;
  const double tol = options.arc_tolerance_mm;
  if (!(r > 0) || !std::isfinite(r)) return Error{ErrorKind::InvalidArgument, "the bit diameter must be a positive finite number of mm", {}};
  if (!(options.max_deviation_mm > 0) || !std::isfinite(options.max_deviation_mm))
    return Error{ErrorKind::InvalidArgument, "the maximum deviation must be a positive finite number of mm", {}};
  if (!(tol > 0) || !(tol <= options.max_deviation_mm / 4))
    return Error{ErrorKind::InvalidArgument, "the arc tolerance must be positive and at most a quarter of the maximum deviation", {}};
  if (!(options.min_feature_mm >= 0) || !std::isfinite(options.min_feature_mm) || !(options.min_area_mm2 >= 0) ||
      !std::isfinite(options.min_area_mm2) || !(options.fit_mm >= 0) || !std::isfinite(options.fit_mm))
    return Error{ErrorKind::InvalidArgument, "minimum feature, minimum area and fit must be finite and not negative", {}};
  if (!(stock.width_mm >= 0) || !(stock.height_mm >= 0) || !std::isfinite(stock.width_mm) || !std::isfinite(stock.height_mm))
    return Error{ErrorKind::InvalidArgument, "the stock size must be finite and not negative", {}};
  // The morphology reaches the bit's radius (the minimum feature's half, compensation's 2 fit)
  // beyond the cuts, and the maps it builds accept coordinates up to kMaxCoordinateMm: a bit
  // too large for where the drawing lies is refused as such (until 2026-12-25 a 1e300 mm bit
  // came back as "polyline vertex beyond the accepted coordinate range").
  {
    double extent = 0;
    for (const Cut& c : cuts)
      for (const Point& p : c.outer) extent = std::max({extent, std::abs(p.x), std::abs(p.y)});
    const double reach = std::max({r, 0.5 * options.min_feature_mm, 2 * options.fit_mm}) + 8 * tol;
    if (!(extent + 2 * reach <= kMaxCoordinateMm)) {
      char what[200];
      std::snprintf(what, sizeof what, "the bit (%g mm) or minimum feature (%g mm) is too large for this drawing: milling would reach beyond the accepted coordinate range (%.0f mm from the origin)",
                    tool.diameter_mm, options.min_feature_mm, kMaxCoordinateMm);
      return Error{ErrorKind::InvalidArgument, what, {}};
    }
  }

  std::map<std::uint32_t, const Piece*> by_id;
  for (const Piece& p : pieces) by_id[p.id] = &p;
  auto attributor_for = [&](std::uint32_t piece) {
    auto pc = by_id.find(piece);
    return LazyAttributor(art, pc == by_id.end() ? nullptr : pc->second);
  };

  MachiningReport rep;
  rep.tool_radius_mm = r;
  rep.arc_tolerance_mm = tol;
  // The matched disk polygons of the bit and of half the minimum feature (morphology_cycles.h).
  const detail::MatchedDisks tool_disks(r, tol);
  std::optional<detail::MatchedDisks> feature_disks;
  if (options.min_feature_mm > 0) feature_disks.emplace(0.5 * options.min_feature_mm, tol);
  // Approximation artefacts (strips between the cut and the approximate closing or opening)
  // are the grow polygon thick plus a grid step per operation; `band` is above that.
  const double band = std::max(tool_disks.grow_radius, feature_disks ? feature_disks->grow_radius : 0.0) + 8 * kGridQuantumMm;
  // Findings of one kind on one cut whose regions come closer than this are one place (one
  // finding): the reach of the corner rule below, about 15 um with the defaults.
  const double same_place = 8 * band;
  // Sampling step along region boundaries: the distance function is 1-Lipschitz, so a maximum
  // between samples exceeds the sampled one by at most step / 2 (deepest points are vertices,
  // sampled exactly, except on ridges between two far walls).
  const double step = std::max(options.max_deviation_mm / 2, 2 * tol);

  // Every cut is checked on its own (on options.threads threads), into its own slots, merged
  // in cut order below: the report does not depend on the thread count.
  std::vector<std::vector<Region>> unreachable(cuts.size());  // full closing \ cut, per cut
  std::vector<std::vector<MachiningIssue>> found(cuts.size());
  auto check_cut = [&](std::size_t ci, std::vector<MachiningIssue>& issues) -> std::optional<Error> {
    const Cut& cut = cuts[ci];
    const std::vector<Region> C{to_region(cut)};
    LazyAttributor attribution = attributor_for(cut.piece);

    // Unreachable material: closing \ cut, where it stands out of the strip the approximation
    // leaves along the cut. The closing is erode(dilate(C)) by the matched pair of disk
    // polygons; the erosion and the difference share one planar map: the erosion's cycles
    // wind once exactly on the closing, the reversed cycles of C ⊕ grow at least once
    // (negatively) on C ⊕ grow, and along reachable boundary the two coincide edge for edge.
    auto D = detail::closing_first_step(C, tool_disks);
    if (!D) return D.error();
    std::vector<std::vector<Point>> cycles;
    detail::add_erosion_cycles(*D, tool_disks.inner, cycles);
    // Along convex stretches the erosion walks out along each arc edge of D and back along an
    // edge of the inner polygon: a spike as long as a disk edge and as thin as a grow edge,
    // winding nowhere (docs/machining.md, "Spikes of the second step"). Cut, they leave slivers
    // thinner than `grow_radius`, which no depth measured below can tell; kept, they were most
    // of this map's work.
    for (auto& c : cycles) detail::cut_returns(c, tool_disks.grow_radius);
    detail::add_dilation_cycles(C, tool_disks.grow, true, cycles);
    auto deep = detail::positive_regions(cycles);
    if (!deep) return deep.error();
    // Depth: the distance to the milled area M = (complement of D) ⊕ Q_in, which is the
    // distance to D's boundary minus r, within tol (Q_in lies within tol inside the disk).
    const Grid dgrid = boundary_grid(*D, std::max(r, 0.5));
    // The cut's vertices by x, each with its place in for_edges order: a region's box finds
    // its candidates by binary search, taken in that order (which decides ties between equal
    // depths) instead of every region scanning the whole cut.
    std::vector<std::pair<Point, std::uint32_t>> by_x;
    for_edges(C, [&](Point p, Point, std::uint32_t, std::uint32_t) { by_x.push_back({p, static_cast<std::uint32_t>(by_x.size())}); });
    std::sort(by_x.begin(), by_x.end(), [](const auto& u, const auto& v) { return u.first.x < v.first.x || (u.first.x == v.first.x && u.second < v.second); });
    std::vector<std::pair<std::uint32_t, Point>> in_box;
    // The deep regions, measured, before they become findings (merged below).
    struct Deep {
      std::vector<Region> d;
      double depth, width;
      Point where;
      std::vector<Point> blame;
    };
    std::vector<Deep> found_deep;
    for (const Region& d : *deep) {
      const Box db = grown(bounds_of(d), 8 * band);
      // Every point considered below lies in db, and the depth is 1-Lipschitz: one distance
      // from db's centre bounds them all, which settles the many shallow strips at once.
      if (nearest_distance(dgrid, db.centre(), 2 * r) - r + 0.5 * std::hypot(db.width(), db.height()) <= options.max_deviation_mm) continue;
      double depth = 0;
      Point where = d.outer.front();
      std::vector<Point> blame;
      DistanceWalk to_d(dgrid, 2 * r);
      auto consider = [&](Point p, double dk) {
        if (dk > band) blame.push_back(p);
        if (dk > depth) depth = dk, where = p;
      };
      // The cut's own corners within 8 band of d: near d's boundary (through a grid of its
      // edges: the nearest edge lies in the searched cells whenever it is that close) or inside.
      // They are considered after d's boundary samples, but measured first: the deepest points
      // are usually among them, and their depth lets most samples go unmeasured (below).
      std::optional<Grid> d_edges;
      auto near_d = [&](Point p) {
        if (!d_edges) d_edges.emplace(boundary_grid({d}, std::max(8 * band, 0.05)));
        double d2 = INFINITY;
        d_edges->near(p, p, 8 * band, [&](std::uint32_t k) { d2 = std::min(d2, squared_distance_to_segment(p, d_edges->segs()[k].a, d_edges->segs()[k].b)); });
        return std::sqrt(d2) <= 8 * band;
      };
      std::vector<std::pair<Point, double>> corners;
      double top = 0;  // the deepest corner, or 0: a sample shallower than that changes nothing
      in_box.clear();
      auto first = std::lower_bound(by_x.begin(), by_x.end(), db.min_x, [](const auto& u, double x) { return u.first.x < x; });
      for (auto it = first; it != by_x.end() && it->first.x <= db.max_x; ++it)
        if (db.contains(it->first)) in_box.push_back({it->second, it->first});
      // Settled before any corner is measured: when every point of d's boundary lies within
      // r + limit - 8 band of D's boundary (may_exceed), every corner taken below (within 8 band
      // of d's boundary; the depth is 1-Lipschitz) and every boundary sample is at most the
      // limit deep, so d would not be reported. A corner inside d (the cut lies outside d but
      // for rounding) is not covered by that bound: then the corners are measured as usual.
      if (!may_exceed(d, dgrid, r + options.max_deviation_mm - 8 * band) &&
          std::none_of(in_box.begin(), in_box.end(), [&](const auto& c) { return detail::inside_region(d, c.second); }))
        continue;
      std::sort(in_box.begin(), in_box.end(), [](const auto& u, const auto& v) { return u.first < v.first; });
      for (const auto& [order, p] : in_box) {
        // contains(d, p) where p is not on d's boundary is the crossing parity alone.
        if (near_d(p) || detail::inside_region(d, p)) {
          corners.push_back({p, to_d(p) - r});
          top = std::max(top, corners.back().second);
        }
      }
      // Where no corner and no boundary sample can be deeper than the limit (may_exceed: each
      // edge within r + limit of one segment of D's boundary), d is not reported, and measuring
      // its samples one by one (most of them, in the many shallow regions) would only confirm it.
      if (!(top > options.max_deviation_mm) && !may_exceed(d, dgrid, r + options.max_deviation_mm)) continue;
      // A sample p within s of the last measured sample q has depth within s of q's (the depth
      // is 1-Lipschitz). Where that interval lies below `top` (so p cannot be the deepest point
      // or the first to reach it) and on one side of `band` (so whether p is blamed is known),
      // p is not measured: the result is the one measuring every sample gives. The margin
      // covers the rounding of the measured distances.
      constexpr double margin = 1e-9;
      bool measured = false;
      Point q;
      double dq = 0;
      for (const Point& p : boundary_samples(d, step)) {
        if (measured) {
          const double s = distance(p, q), hi = dq + s + margin, lo = dq - s - margin;
          if ((hi < top || hi <= 0) && (lo > band || hi <= band)) {
            if (lo > band) blame.push_back(p);
            continue;
          }
        }
        q = p, dq = to_d(p) - r, measured = true;
        consider(p, dq);
      }
      for (const auto& [p, dk] : corners) consider(p, dk);
      if (!(depth > options.max_deviation_mm)) continue;
      found_deep.push_back({{d}, depth, 2 * (largest_inscribed_circle(d, 0.5 * tol).radius + band), where, std::move(blame)});
    }
    // Deep regions closer to each other than the corners' reach (8 band) are one finding: one
    // pocket of closing \ cut that the approximation split, typically a thin triangle a
    // micrometre off the main region at the pocket's corner, which took the corner's depth
    // (docs/machining.md, "One finding per place").
    for (const auto& group : near_groups(found_deep.size(), [&](std::size_t k) -> const std::vector<Region>& { return found_deep[k].d; }, same_place)) {
      const Deep* top = &found_deep[group.front()];
      for (std::size_t k : group)
        if (found_deep[k].depth > top->depth) top = &found_deep[k];
      MachiningIssue is = make_issue("unreachable", "error", cut.piece, top->where, top->depth, options.max_deviation_mm);
      std::vector<Point> blame;
      for (std::size_t k : group) {
        const Deep& g = found_deep[k];
        is.width = std::max(is.width, g.width);
        blame.insert(blame.end(), g.blame.begin(), g.blame.end());
        is.region.insert(is.region.end(), g.d.begin(), g.d.end());
      }
      is.curves = attribution.spans(blame);
      issues.push_back(std::move(is));
    }
    if (options.compensate && options.fit_mm > 0) {  // the whole closing \ cut, strips included
      std::vector<std::vector<Point>> ucycles;
      detail::add_erosion_cycles(*D, tool_disks.inner, ucycles);
      // The second step's spikes cut, as above: kept, a spike that snap rounding left as a
      // needle (a disk edge long, 0.09 mm with a 1 mm bit) took a 2 fit wide bite out of the
      // neighbour (until 2026-12-25).
      for (auto& c : ucycles) detail::cut_returns(c, tool_disks.grow_radius);
      detail::add_ring_cycles(C, true, ucycles);
      auto U = detail::positive_regions(ucycles);
      if (!U) return U.error();
      // Spikes with a vertex on the way out pass cut_returns, and snap rounding can leave one as
      // a needle region of its own: cut, and needles dropped. Thin regions are also the strips
      // the approximation leaves along the cut, which stay (they keep the gap everywhere); a
      // needle is told from them by reaching farther than 2 tol from the cut (a strip lies
      // within tol of it) with a few vertices (a strip follows the cut).
      detail::cut_region_spikes(*U, 2 * tol, false, false);
      std::erase_if(*U, [&](const Region& u) {
        if (u.outer.size() > 8 || !detail::thinner_than(u.outer, tol)) return false;
        return std::any_of(u.outer.begin(), u.outer.end(), [&](Point p) { return distance_to_boundary(C[0], p) > 2 * tol; });
      });
      unreachable[ci] = std::move(*U);
    }

    // Fragile parts: cut \ opening, farther than `band` inside the cut; reported where the lost
    // part is deeper than half the minimum feature (so convex corners of 60° and wider are not
    // "fragile"). The opening is dilate(erode(C)); the dilation and the difference share a map.
    if (options.min_feature_mm > 0) {
      const std::size_t first_fragile = issues.size();
      const double rf = 0.5 * options.min_feature_mm;
      auto E = detail::opening_first_step(C, *feature_disks);
      if (!E) return E.error();
      std::vector<std::vector<Point>> fcycles;
      detail::add_erosion_cycles(C, feature_disks->grow, fcycles);
      const std::size_t first_dilation = fcycles.size();
      detail::add_dilation_cycles(*E, feature_disks->inner, true, fcycles);
      // The mirror image of the closing's spikes: out and back along concave stretches.
      for (std::size_t k = first_dilation; k < fcycles.size(); ++k) detail::cut_returns(fcycles[k], feature_disks->grow_radius);
      auto thin = detail::positive_regions(fcycles);
      if (!thin) return thin.error();
      const Grid egrid = boundary_grid(*E, std::max(rf, 0.5));
      // Bridges: a lost part touching the openings of two components of E joins two solid
      // parts through something narrower than the minimum feature, however short, and is
      // fragile even where no point of it is deeper than rf (the depth rule is there to pass
      // convex corners, which touch one). E's components by index, for that test.
      std::optional<Grid> cores;
      if (E->size() >= 2) {
        std::vector<std::uint32_t> all(E->size());
        std::iota(all.begin(), all.end(), 0u);
        cores.emplace(region_grid(*E, all, std::max(rf, 0.5)));
      }
      const CorePairs pairs = cores ? core_pairs(*cores, 2 * rf) : CorePairs{};
      const double touch = rf + 2 * band;  // the opening's boundary lies within rf of E
      struct BridgeFound {
        std::uint32_t a, b;
        std::size_t issue;
      };
      std::vector<BridgeFound> bridges;
      for (const Region& t : *thin) {
        // Specks: a region smaller across than the arc tolerance is below what the disk
        // polygons resolve. The facets split such specks off a spike's tip or a thin part (a
        // 0.4 x 0.1 um speck at the tip of a 0.12 mm wide piece, found turning and mirroring
        // corpus drawings), and as the narrowest region of its place a speck's width (2 band)
        // stood for the whole place's.
        const Box tb = bounds_of(t);
        if (std::hypot(tb.width(), tb.height()) < tol) continue;
        double depth = E->empty() ? INFINITY : 0;
        std::vector<Point> blame;
        DistanceWalk to_e(egrid, 2 * rf);
        for (const Point& p : boundary_samples(t, step)) {
          // Only whether some sample is deeper than rf matters, not how deep.
          if (!E->empty() && !(depth > rf)) depth = std::max(depth, to_e(p) - rf);
          blame.push_back(p);
        }
        bool bridge = false;
        std::uint32_t first = 0, second = 0;
        if (cores && !(depth > rf)) {
          bool any = false;
          for (std::size_t k = 0; k < blame.size() && !bridge; ++k)
            cores->near(blame[k], blame[k], touch, [&](std::uint32_t i) {
              const BSeg& q = cores->segs()[i];
              if (bridge || !(squared_distance_to_segment(blame[k], q.a, q.b) <= touch * touch)) return;
              if (!any) any = true, first = q.ring;
              else if (q.ring != first) bridge = true, second = q.ring;
            });
        }
        if (!(depth > rf) && !bridge) continue;
        const InscribedCircle ic = largest_inscribed_circle(t, 0.5 * tol);
        // Cutting the dilation's spikes changes the winding number on triangles thinner than
        // grow (cut_returns); beside a sharp convex corner such a triangle can lie just outside
        // the cut (found by offset_checks_fuzz 4 um outside a 15-degree corner). Not material.
        if (!contains(C[0], ic.centre)) continue;
        double width = 2 * (ic.radius + band);
        Point at = ic.centre;
        // A bridge (no point of t deeper than rf) is as wide as the material joining its two
        // cores there, which t need not span: where E of a strip about the minimum feature
        // wide breaks, the lost parts are thin wedges at the two walls, whose own width (8 um
        // on openclipart distance, in one placement only) is not the strip's. The wedges of
        // one waist are one finding, at the waist.
        if (!(depth > rf)) {
          auto w = bridge_width(C, *cores, pairs, first, second, t, blame, rf, touch, tol);
          if (!w) return w.error();
          width = w->width, at = w->at;
        }
        if (!(width < options.min_feature_mm)) continue;
        if (!(depth > rf)) {
          auto same = std::find_if(bridges.begin(), bridges.end(), [&](const BridgeFound& o) {
            return ((o.a == first && o.b == second) || (o.a == second && o.b == first)) && distance(issues[o.issue].at, at) <= rf + 4 * tol;
          });
          if (same != bridges.end()) {
            MachiningIssue& o = issues[same->issue];
            o.width = o.measured = std::min(o.width, width);
            add_spans(o.curves, attribution.spans(blame));
            o.region.push_back(t);
            continue;
          }
          bridges.push_back({first, second, issues.size()});
        }
        MachiningIssue is = make_issue("fragile", "warning", cut.piece, at, width, options.min_feature_mm);
        is.width = width;
        is.curves = attribution.spans(blame);
        is.region = {t};
        issues.push_back(std::move(is));
      }
      if (E->size() >= 2 && rf > 2 * band) {
        if (auto e = report_necks(C, *E, *feature_disks, band, cut.piece, options.min_feature_mm, attribution, issues)) return e;
      }
      if (cores) {
        if (auto e = report_breaks(C, pairs, rf, band, tol, cut.piece, options.min_feature_mm, attribution, first_fragile, issues)) return e;
      }
      // One finding per place, as for unreachable material: a strip that narrows to a hairline
      // is a fragile region beside a neck a micrometre away, and a strip can come apart into
      // regions a few micrometres apart. The narrowest of a group is its finding.
      std::vector<MachiningIssue> fragile(std::make_move_iterator(issues.begin() + static_cast<std::ptrdiff_t>(first_fragile)),
                                          std::make_move_iterator(issues.end()));
      issues.resize(first_fragile);
      for (const auto& group : near_groups(fragile.size(), [&](std::size_t k) -> const std::vector<Region>& { return fragile[k].region; }, same_place)) {
        std::size_t top = group.front();
        for (std::size_t k : group)
          if (fragile[k].measured < fragile[top].measured) top = k;
        MachiningIssue is = std::move(fragile[top]);
        for (std::size_t k : group) {
          if (k == top) continue;
          add_spans(is.curves, fragile[k].curves);
          is.region.insert(is.region.end(), std::make_move_iterator(fragile[k].region.begin()), std::make_move_iterator(fragile[k].region.end()));
        }
        issues.push_back(std::move(is));
      }
    }

    // Size.
    if (stock.width_mm > 0 && stock.height_mm > 0 && cut.outer.size() >= 3) {
      const std::vector<Point> hull = convex_hull(cut.outer);
      if (!fits_rectangle(hull, stock.width_mm, stock.height_mm)) {
        const RectangleFit f = fit_rectangle(hull, stock.width_mm, stock.height_mm);
        MachiningIssue is = make_issue("oversize", "error", cut.piece, bounds_of(C[0]).centre(), f.scale, 1.0);
        is.curves = attribution.spans(cut.outer);
        is.region = C;
        is.split = suggest_split(C[0], stock.width_mm, stock.height_mm);
        issues.push_back(std::move(is));
      }
    }
    if (options.min_area_mm2 > 0 && cut.area < options.min_area_mm2) {
      MachiningIssue is = make_issue("undersize", "warning", cut.piece, bounds_of(C[0]).centre(), cut.area, options.min_area_mm2);
      is.curves = attribution.spans(cut.outer);
      is.region = C;
      issues.push_back(std::move(is));
    }
    return std::nullopt;
  };
  if (auto e = detail::parallel_try(cuts.size(), options.threads, [&](std::size_t ci) { return check_cut(ci, found[ci]); })) return *e;
  for (auto& f : found) rep.issues.insert(rep.issues.end(), std::make_move_iterator(f.begin()), std::make_move_iterator(f.end()));

  // Concave curvature on the art, on each piece's side of each curve it is bounded by.
  // A closed curve's span that ends at its seam and one that starts there, on the same side,
  // are one stretch across the seam: one finding whose span wraps (t0 > t1), as unreachable
  // findings' spans do (until 2026-12-25 two findings at one place).
  struct CurveSpanOn {
    std::uint32_t curve;
    int sign;
    Span s;
    bool gone = false;
  };
  std::vector<CurveSpanOn> on_piece;
  for (const Piece& pc : pieces) {
    on_piece.clear();
    for (const Run& run : pc.runs) {
      const ArtCurve& curve = art.curves[run.curve];
      const double lo = std::min(run.t0, run.t1), hi = std::max(run.t0, run.t1);
      if (!(hi > lo) || curve.segments.empty()) continue;
      const auto K = static_cast<double>(curve.segments.size());
      const int sign = run.t1 >= run.t0 ? 1 : -1;
      std::vector<Span> spans;
      for (std::size_t k = static_cast<std::size_t>(std::floor(lo * K)); k < curve.segments.size() && static_cast<double>(k) < hi * K; ++k) {
        const double a = std::max(0.0, lo * K - static_cast<double>(k)), b = std::min(1.0, hi * K - static_cast<double>(k));
        if (b > a) concave_spans(curve.segments[k], k, K, a, b, sign, r, spans);
      }
      for (const Span& s : spans) on_piece.push_back({run.curve, sign, s});
    }
    for (std::size_t i = 0; i < on_piece.size(); ++i) {
      CurveSpanOn& end = on_piece[i];
      if (end.gone || !art.curves[end.curve].closed || !(end.s.b >= 1 - 1e-12) || !(end.s.a > 0)) continue;
      for (std::size_t j = 0; j < on_piece.size(); ++j) {
        CurveSpanOn& start = on_piece[j];
        if (j == i || start.gone || start.curve != end.curve || start.sign != end.sign || !(start.s.a <= 1e-12) || !(start.s.b < 1)) continue;
        CurveSpanOn& kept = on_piece[std::min(i, j)];
        const Span wrapped{end.s.a, start.s.b, std::min(end.s.min_radius, start.s.min_radius),
                           start.s.min_radius < end.s.min_radius ? start.s.at_t : end.s.at_t};
        kept.s = wrapped;
        on_piece[std::max(i, j)].gone = true;
        break;
      }
    }
    for (const CurveSpanOn& c : on_piece) {
      if (c.gone) continue;
      MachiningIssue is = make_issue("concave-curvature", "warning", pc.id, curve_point(art.curves[c.curve], c.s.at_t), c.s.min_radius, r);
      is.curves = {{c.curve, c.s.a, c.s.b}};
      rep.issues.push_back(std::move(is));
    }
  }

  // Fit compensation: each cut loses what lies within 2δ of the material its neighbours' bit
  // leaves behind (the full closing \ cut of every other piece, approximation strips included,
  // so the gap holds everywhere; the strips cost at most 2 tol of extra gap).
  rep.compensated = cuts;
  if (options.compensate && options.fit_mm > 0) {
    const double gap = 2 * options.fit_mm;
    // The neighbour's compensated cut is milled in turn: its closing adds the grow strip and
    // fills the shallow concave corners where the removal meets its old boundary, so the
    // removal reaches a few arc tolerances beyond 2δ (docs/machining.md).
    const double reach = gap + 4 * tol;
    // Both passes run per cut on options.threads threads, into per-cut slots merged in order.
    std::vector<std::vector<Region>> grown_u(cuts.size());
    std::vector<Box> grown_box(cuts.size());
    if (auto e = detail::parallel_try(cuts.size(), options.threads, [&](std::size_t a) -> std::optional<Error> {
          if (unreachable[a].empty()) return std::nullopt;
          auto g = dilate(unreachable[a], reach, tol, DiskBound::Outside);
          if (!g) return g.error();
          grown_u[a] = std::move(*g);
          grown_box[a] = bounds_of(grown_u[a]);
          return std::nullopt;
        }))
      return *e;
    std::vector<std::vector<Cut>> out(cuts.size());
    std::vector<std::vector<MachiningIssue>> comp_found(cuts.size());
    auto compensate_cut = [&](std::size_t b) -> std::optional<Error> {
      const Cut& cut = cuts[b];
      const std::vector<Region> C{to_region(cut)};
      const Box cb = bounds_of(C[0]);
      std::vector<Region> cutter;
      for (std::size_t a = 0; a < cuts.size(); ++a)
        if (cuts[a].piece != cut.piece && overlaps(grown_box[a], cb)) cutter.insert(cutter.end(), grown_u[a].begin(), grown_u[a].end());
      if (cutter.empty()) {
        out[b].push_back(cut);
        return std::nullopt;
      }
      auto kept = difference(C, cutter);
      if (!kept) return kept.error();
      // Removals shallower than half the deviation limit (the approximation strips shave a few
      // tol everywhere along shared boundaries) are applied but not reported one by one: the
      // reported part is (C \ kept) ∩ inner = inner \ kept, inner lying inside C.
      auto inner = erode(C, 0.5 * options.max_deviation_mm, tol, DiskBound::Outside);
      if (!inner) return inner.error();
      auto deep = difference(*inner, *kept);
      if (!deep) return deep.error();
      for (Region& k : *kept) out[b].push_back({cut.piece, std::move(k.outer), std::move(k.holes), k.area});
      if (deep->empty()) return std::nullopt;
      const Grid cgrid = boundary_grid(C, 0.5);
      LazyAttributor attribution = attributor_for(cut.piece);
      for (const Region& d : *deep) {
        double depth = 0;
        Point where = d.outer.front();
        std::vector<Point> pts = boundary_samples(d, step);
        DistanceWalk to_c(cgrid, 0.5);
        for (const Point& p : pts) {
          const double dc = to_c(p);
          if (dc > depth) depth = dc, where = p;
        }
        MachiningIssue is = make_issue("compensated", "info", cut.piece, where, depth, gap);
        is.curves = attribution.spans(pts);
        is.region = {d};
        comp_found[b].push_back(std::move(is));
      }
      return std::nullopt;
    };
    if (auto e = detail::parallel_try(cuts.size(), options.threads, compensate_cut)) return *e;
    rep.compensated.clear();
    for (std::size_t b = 0; b < cuts.size(); ++b) {
      rep.compensated.insert(rep.compensated.end(), std::make_move_iterator(out[b].begin()), std::make_move_iterator(out[b].end()));
      rep.issues.insert(rep.issues.end(), std::make_move_iterator(comp_found[b].begin()), std::make_move_iterator(comp_found[b].end()));
    }
  }

  std::stable_sort(rep.issues.begin(), rep.issues.end(), [](const MachiningIssue& a, const MachiningIssue& b) { return a.piece < b.piece; });
  return rep;
}

}  // namespace kerf
