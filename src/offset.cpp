// SPDX-License-Identifier: GPL-3.0-or-later
// Fit offsets: raw mitered offsets arranged in the exact planar map, positive winding kept.
// Validation by distance measurements. docs/offset.md.

#include <kerf/offset.h>
#include <kerf/planar_map.h>

#include "exact.h"
#include "large_alloc.h"
#include "parallel.h"
#include "segment_grid.h"
#include "winding.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <limits>
#include <map>
#include <optional>
#include <unordered_map>

namespace kerf {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;

// The raw mitered offset of one ring, to its left (the piece's side) by `delta`: every edge
// translated by delta along its left normal, joined at reflex corners by the miter (the two
// translated lines extended to meet, or capped by the miter limit) and at convex corners by the
// miter where it trims both translated edges by at most half, else through the original vertex.
// Going through the vertex makes small reversed loops that the winding rule removes, so the kept
// region has the exact sharp corner (the intersection of the two offset half-planes) also where
// edges are shorter than the trim; a miter point there would be wrong (docs/offset.md).
// Every capped corner is appended to `capped`: the vertex and its uncapped miter's distance
// from it in units of delta.
struct CappedCorner {
  Point at;
  double ratio;
};
std::vector<Point> raw_offset(const std::vector<Point>& ring, double delta, double limit, std::vector<CappedCorner>& capped) {
  const std::size_t n = ring.size();
  std::vector<Vec2> dir(n), nor(n);
  std::vector<double> len(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 d = ring[(i + 1) % n] - ring[i];
    len[i] = std::sqrt(d.x * d.x + d.y * d.y);  // no overflow in the accepted coordinate range
    dir[i] = {d.x / len[i], d.y / len[i]};
    nor[i] = {-dir[i].y, dir[i].x};
  }
  std::vector<Point> out;
  out.reserve(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t p = (i + n - 1) % n;
    const Point v = ring[i];
    const Vec2 n1 = nor[p], n2 = nor[i], d1 = dir[p], d2 = dir[i];
    const double turn = cross(d1, d2), c = dot(n1, n2);
    if (turn > 0 || (turn == 0 && c < 0)) {
      // Convex. Where the miter trims both adjacent translated edges by at most half their
      // length (delta tan(theta/2) = delta |turn| / (1 + c)), the miter point is the corner of
      // the kept region and nothing else is needed; otherwise go through the vertex.
      const double trim = 1 + c > 1e-12 ? delta * std::abs(turn) / (1 + c) : INFINITY;
      if (trim <= 0.5 * std::min(len[p], len[i])) {
        out.push_back(v + (delta / (1 + c)) * (n1 + n2));
      } else {
        out.push_back(v + delta * n1);
        out.push_back(v);
        out.push_back(v + delta * n2);
      }
    } else if (turn < 0) {
      const double ratio2 = 2 / (1 + c);  // (|miter - v| / delta)^2; 1 + c > 0 unless reversed
      if (ratio2 <= limit * limit) {
        out.push_back(v + (delta / (1 + c)) * (n1 + n2));
      } else {
        // Cap: a flat end perpendicular to the bisector at distance limit * delta from v.
        const Vec2 s = n1 + n2;
        const double sl = length(s);
        const Vec2 b = sl > 1e-12 ? Vec2{s.x / sl, s.y / sl} : d1;
        const double db1 = dot(d1, b), db2 = dot(d2, b);
        out.push_back(v + delta * n1 + ((limit * delta - delta * dot(n1, b)) / db1) * d1);
        out.push_back(v + delta * n2 + ((limit * delta - delta * dot(n2, b)) / db2) * d2);
        // 2 / |n1 + n2| = sqrt(ratio2); a corner that turns straight back has none (infinite).
        capped.push_back({v, sl > 0 ? 2 / sl : std::numeric_limits<double>::infinity()});
      }
    } else {
      out.push_back(v + delta * n2);  // straight through: the two translated edges are one line
    }
  }
  return out;
}

struct Seg {
  Point a, b;
  std::uint32_t owner;  // piece id (or cut index)
  std::uint32_t ring, index, count;
};

double seg_seg_distance(Point a, Point b, Point c, Point d) {
  auto orient = [](Point p, Point q, Point r) { return cross(q - p, r - p); };
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0)) && o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0) return 0;
  return std::sqrt(std::min({squared_distance_to_segment(a, c, d), squared_distance_to_segment(b, c, d),
                             squared_distance_to_segment(c, a, b), squared_distance_to_segment(d, a, b)}));
}

using SegIndex = detail::SegmentGrid<Seg>;

// Whether the two segments' bounding boxes are disjoint (exact comparisons: then the segments
// neither cross nor touch), and the distance between the boxes, a lower bound on the segments'.
bool boxes_apart(const Seg& s, const Seg& o) {
  return std::max(s.a.x, s.b.x) < std::min(o.a.x, o.b.x) || std::max(o.a.x, o.b.x) < std::min(s.a.x, s.b.x) ||
         std::max(s.a.y, s.b.y) < std::min(o.a.y, o.b.y) || std::max(o.a.y, o.b.y) < std::min(s.a.y, s.b.y);
}
double box_gap(const Seg& s, const Seg& o) {
  const double dx = std::max({0.0, std::min(o.a.x, o.b.x) - std::max(s.a.x, s.b.x), std::min(s.a.x, s.b.x) - std::max(o.a.x, o.b.x)});
  const double dy = std::max({0.0, std::min(o.a.y, o.b.y) - std::max(s.a.y, s.b.y), std::min(s.a.y, s.b.y) - std::max(o.a.y, o.b.y)});
  return std::sqrt(dx * dx + dy * dy);
}

template <class Poly>
void ring_segments(const std::vector<Point>& ring, std::uint32_t owner, std::uint32_t r, Poly& out) {
  const auto n = static_cast<std::uint32_t>(ring.size());
  for (std::uint32_t i = 0; i < n; ++i) out.push_back({ring[i], ring[(i + 1) % n], owner, r, i, n});
}

// The segments of a polygon with holes (a piece or a cut): ring 0 the outer, ring h + 1 hole h.
template <class Poly>
void polygon_segments(const std::vector<Point>& outer, const std::vector<std::vector<Point>>& holes, std::uint32_t owner, Poly& out) {
  ring_segments(outer, owner, 0, out);
  for (std::size_t h = 0; h < holes.size(); ++h) ring_segments(holes[h], owner, static_cast<std::uint32_t>(h + 1), out);
}

// Validation keeps at most `cap` issues, the first ones in segment order.
void add_issue(std::vector<OffsetIssue>& issues, std::size_t cap, OffsetIssue is) {
  if (issues.size() < cap) issues.push_back(std::move(is));
}

detail::IPoint grid_point(Point p) {
  // Inline rounding where it is exact (|v| < 2^52), the library's elsewhere.
  auto r = [](double v) { return std::abs(v) < 0x1p52 ? detail::round_to_int(v) : static_cast<std::int64_t>(std::llround(v)); };
  return {r(p.x / kGridQuantumMm), r(p.y / kGridQuantumMm)};
}

// Where a piece that split into several cuts (`cuts`, all of it) splits: the first point along
// its rings (outer, then holes; from each ring's first vertex) where the cut nearest to the
// boundary changes, found between two vertices with different nearest cuts and refined by
// bisection along the edges between them. Along most of the boundary the nearest cut is the one
// δ inside it; it changes only where no cut is that near: in a neck narrower than 2δ. (Every cut
// is nearest to some boundary point, so with two cuts it does change; nullopt otherwise.)
std::optional<Point> split_location(const Piece& pc, const std::vector<Cut>& cuts, double delta) {
  detail::LargeVector<Seg> segs;
  Box box;
  for (std::uint32_t c = 0; c < cuts.size(); ++c) polygon_segments(cuts[c].outer, cuts[c].holes, c, segs);
  for (Point p : pc.outer) box.add(p);
  const SegIndex index(std::move(segs), delta);
  const double far = 2 * (box.width() + box.height()) + 4 * delta;  // beyond every cut
  // The nearest cut: searched within 2δ, then 4 times farther until the nearest segment found
  // lies within the search radius (the grid may also offer farther ones, which prove nothing).
  auto nearest = [&](Point p) {
    double best = INFINITY;
    std::uint32_t who = 0;
    for (double reach = 2 * delta;; reach *= 4) {
      index.near(p, p, reach, [&](std::uint32_t i) {
        const Seg& sg = index.segs()[i];
        const double d = squared_distance_to_segment(p, sg.a, sg.b);
        if (d < best || (d == best && sg.owner < who)) best = d, who = sg.owner;
      });
      if (best <= reach * reach || reach > far) return who;
    }
  };
  for (std::size_t r = 0; r <= pc.holes.size(); ++r) {
    const auto& ring = r == 0 ? pc.outer : pc.holes[r - 1];
    const std::size_t n = ring.size();
    if (n < 2) continue;
    const std::uint32_t first = nearest(ring[0]);
    std::uint32_t prev = first;
    for (std::size_t i = 1; i <= n; ++i) {
      const std::uint32_t here = i < n ? nearest(ring[i]) : first;
      if (here != prev) {
        // Between ring[i - 1] (nearest: prev) and ring[i % n]: the first point nearest to another.
        Point a = ring[i - 1], b = ring[i % n];
        for (int step = 0; step < 48 && distance(a, b) > kGridQuantumMm / 4; ++step) {
          const Point m = a + 0.5 * (b - a);
          (nearest(m) == prev ? a : b) = m;
        }
        return b;
      }
      prev = here;
    }
  }
  return std::nullopt;
}

}  // namespace

Expected<Offsets> offset_pieces(const std::vector<Piece>& pieces, const OffsetOptions& options) {
  const detail::CallScope arena;  // the call's medium-sized scratch (src/large_alloc.h)
  const double delta = options.fit_mm;
  if (!(delta > 0) || !std::isfinite(delta))
    return Error{ErrorKind::InvalidArgument, "the fit offset must be a positive finite number of mm", {}};
  if (!(options.miter_limit >= kSqrt2) || !std::isfinite(options.miter_limit))
    return Error{ErrorKind::InvalidArgument, "the miter limit must be a finite ratio >= sqrt(2)", {}};
  // Each piece on its own (on options.threads threads), into its own slot, merged in order.
  struct One {
    std::vector<Cut> cuts;
    std::vector<OffsetIssue> issues;
  };
  std::vector<One> one(pieces.size());
  const auto failed = detail::parallel_try(pieces.size(), options.threads, [&](std::size_t k) -> std::optional<Error> {
    const Piece& pc = pieces[k];
    One& o = one[k];
    // Raw mitered offsets of all rings; the cut is where their winding number is positive.
    std::vector<std::vector<Point>> raw;
    std::vector<CappedCorner> capped;
    for (std::size_t r = 0; r <= pc.holes.size(); ++r) {
      const auto& ring = r == 0 ? pc.outer : pc.holes[r - 1];
      if (ring.size() >= 3) raw.push_back(raw_offset(ring, delta, options.miter_limit, capped));
    }
    // No disk of radius delta fits in a piece of area below pi delta^2, so nothing is left:
    // said without the map, whose raw offsets of a piece much smaller than delta cross each
    // other almost pairwise (a fit of 1 m on the 15 fish pieces took 6.5 s). The margin is far
    // above the grid's rounding.
    if (delta > std::sqrt(std::max(pc.area, 0.0) / std::numbers::pi) * (1 + 1e-9) + 1e-6) {
      o.issues.push_back({"vanished", "warning", pc.id, pc.outer.front(), 0, 2 * delta});
      return std::nullopt;
    }
    auto regions = detail::positive_regions(raw);
    if (!regions) return regions.error();
    const std::size_t made = regions->size();
    for (Region& reg : *regions) o.cuts.push_back({pc.id, std::move(reg.outer), std::move(reg.holes), reg.area});
    if (made == 0) {
      o.issues.push_back({"vanished", "warning", pc.id, pc.outer.front(), 0, 2 * delta});
      return std::nullopt;
    }
    // Each capped corner of a piece that keeps a cut, at the corner (a vanished piece has none).
    for (const CappedCorner& c : capped)
      o.issues.push_back({"miter-capped", "info", pc.id, c.at, c.ratio, options.miter_limit});
    if (made > 1)
      o.issues.push_back({"split", "info", pc.id, split_location(pc, o.cuts, delta).value_or(o.cuts.front().outer.front()),
                          static_cast<double>(made), 1});
    return std::nullopt;
  });
  if (failed) return *failed;
  Offsets out;
  for (One& o : one) {
    out.cuts.insert(out.cuts.end(), std::make_move_iterator(o.cuts.begin()), std::make_move_iterator(o.cuts.end()));
    out.issues.insert(out.issues.end(), o.issues.begin(), o.issues.end());
  }
  return out;
}

OffsetReport validate_offsets(const std::vector<Piece>& pieces, const std::vector<Cut>& cuts, double fit_mm, unsigned threads) {
  const detail::CallScope arena;  // the call's medium-sized scratch (src/large_alloc.h)
  OffsetReport rep;
  rep.fit_mm = fit_mm;
  rep.cuts = cuts.size();
  const double delta = fit_mm;
  const double slack = 2 * kGridQuantumMm;  // output rounding: both rings are on the grid
  std::map<std::uint32_t, const Piece*> by_id;
  for (const Piece& p : pieces) by_id[p.id] = &p;
  // Piece boundaries, indexed.
  detail::LargeVector<Seg> psegs;
  for (const Piece& p : pieces) polygon_segments(p.outer, p.holes, p.id, psegs);
  detail::LargeVector<Seg> csegs;
  std::vector<std::size_t> first_of(cuts.size() + 1, 0);  // cut c's segments: [first_of[c], first_of[c + 1])
  for (std::uint32_t c = 0; c < cuts.size(); ++c) {
    first_of[c] = csegs.size();
    polygon_segments(cuts[c].outer, cuts[c].holes, c, csegs);
  }
  first_of[cuts.size()] = csegs.size();
  // Cells at least as large as the queries, and as the spacing of the queries where the cuts
  // are spread thinner: every cut segment is a query, so over the cuts' box of area A the N
  // queries each scan about (λ c + 1) segments per cell for ink density λ, while the index
  // costs about L / c entries; sqrt(A / N) balances the two for art spread evenly. (Cells of
  // 0.5 mm on a drawing 290 m across, chords ~20 mm, made 45 M entries: 20 s of validation.)
  Box cut_box;
  for (const Seg& s : csegs) cut_box.add(s.a);
  const double spread = csegs.empty() ? 0 : std::sqrt(cut_box.width() * cut_box.height() / static_cast<double>(csegs.size()));
  const double cell = std::max({4 * delta, 0.5, spread});
  const SegIndex pidx(std::move(psegs), cell);
  const SegIndex cidx(std::move(csegs), cell);
  rep.min_boundary_distance = INFINITY;
  rep.min_neighbour_gap = INFINITY;
  constexpr std::size_t kMaxIssues = 1000;
  // What one cut's segments find; the cuts run on `threads` threads and merge in cut order, so
  // the report (issues in segment order, capped) is the serial one.
  struct Found {
    double min_boundary_distance = INFINITY, min_neighbour_gap = INFINITY;
    std::size_t neighbour_pairs = 0;
    std::vector<OffsetIssue> issues;
  };
  // Each thread's own bookkeeping for the two grids' queries (sized to the grids: made once per
  // thread, not per cut).
  struct Seen {
    SegIndex::Visits p, c;
  };
  std::vector<Found> found(cuts.size());
  detail::parallel_for(cuts.size(), threads, [&] { return Seen{pidx.visits(), cidx.visits()}; }, [&](std::size_t c, Seen& seen) {
    Found& fd = found[c];
    SegIndex::Visits &pseen = seen.p, &cseen = seen.c;
    auto issue = [&](const char* kind, const char* sev, std::uint32_t piece, Point at, double measured, double limit) {
      add_issue(fd.issues, kMaxIssues, {kind, sev, piece, at, measured, limit});
    };
    for (std::size_t si = first_of[c]; si < first_of[c + 1]; ++si) {
      const Seg& s = cidx.segs()[si];
      const Cut& cut = cuts[s.owner];
      auto it = by_id.find(cut.piece);
      if (it == by_id.end()) {
        issue("outside-piece", "error", cut.piece, s.a, 0, 0);
        continue;
      }
      const Piece& pc = *it->second;
      // Inside the piece: the ring's first vertex is inside the outer ring and outside every hole.
      // One vertex per ring suffices: a ring with a vertex outside crosses or touches the piece's
      // boundary, which the distance check below reports as outside too (distance 0).
      if (s.index == 0) {
        bool inside = detail::inside_ring(pc.outer, s.a);
        for (const auto& h : pc.holes) inside = inside && !detail::inside_ring(h, s.a);
        if (!inside) issue("outside-piece", "error", pc.id, s.a, 0, 0);
      }
      // Distance to its own piece's boundary (only segments within 2 delta can be too close).
      // A candidate whose box lies farther than the nearest found so far cannot lower it.
      double dmin = INFINITY;
      const double margin = 1e-9 + 1e-14 * (std::abs(s.a.x) + std::abs(s.a.y) + std::abs(s.b.x) + std::abs(s.b.y));
      pidx.near(
          s.a, s.b, 2 * delta,
          [&](std::uint32_t k) {
            const Seg& p = pidx.segs()[k];
            if (p.owner != pc.id || box_gap(s, p) > dmin + margin) return;
            dmin = std::min(dmin, seg_seg_distance(s.a, s.b, p.a, p.b));
          },
          pseen);
      if (dmin < fd.min_boundary_distance) fd.min_boundary_distance = dmin;
      if (dmin == 0) issue("outside-piece", "error", pc.id, s.a, 0, 0);
      if (dmin < delta - slack) issue("too-close", "error", pc.id, s.a, dmin, delta);
      // Other cuts: at least 2 delta away, never crossing; own ring: simple.
      cidx.near(
          s.a, s.b, 2 * delta,
          [&](std::uint32_t k) {
            const Seg& o = cidx.segs()[k];
            if (o.owner == s.owner) {
              if (o.ring == s.ring && (o.index == s.index || (o.index + 1) % o.count == s.index || (s.index + 1) % s.count == o.index))
                return;
              if (boxes_apart(s, o)) return;  // neither crossing nor touching
              if (detail::properly_cross(grid_point(s.a), grid_point(s.b), grid_point(o.a), grid_point(o.b)) ||
                  seg_seg_distance(s.a, s.b, o.a, o.b) == 0)
                issue("self-intersection", "error", cut.piece, s.a, 0, 0);
              return;
            }
            if (cuts[o.owner].piece == cut.piece) return;  // parts of one split piece
            ++fd.neighbour_pairs;
            // Boxes apart by more than the gap needed and than the least gap so far: neither
            // crossing nor too close, and no lower least gap.
            if (boxes_apart(s, o)) {
              const double gap = box_gap(s, o);
              if (gap > fd.min_neighbour_gap + margin && gap > 2 * delta - 2 * slack + margin) return;
            }
            const double d = seg_seg_distance(s.a, s.b, o.a, o.b);
            fd.min_neighbour_gap = std::min(fd.min_neighbour_gap, d);
            if (detail::properly_cross(grid_point(s.a), grid_point(s.b), grid_point(o.a), grid_point(o.b)))
              issue("overlap", "error", cut.piece, s.a, 0, 0);
            else if (d < 2 * delta - 2 * slack)
              issue("neighbour-gap", "error", cut.piece, s.a, d, 2 * delta);
          },
          cseen);
    }
  });
  for (Found& fd : found) {
    rep.min_boundary_distance = std::min(rep.min_boundary_distance, fd.min_boundary_distance);
    rep.min_neighbour_gap = std::min(rep.min_neighbour_gap, fd.min_neighbour_gap);
    rep.neighbour_pairs += fd.neighbour_pairs;
    for (OffsetIssue& is : fd.issues) add_issue(rep.issues, kMaxIssues, std::move(is));
  }
  auto issue = [&](const char* kind, const char* sev, std::uint32_t piece, Point at, double measured, double limit) {
    add_issue(rep.issues, kMaxIssues, {kind, sev, piece, at, measured, limit});
  };
  // Straight stretches away from corners: for the middle m of each piece edge at least 6 delta
  // long, the point q = m + delta * (inward normal) is where the cut must pass, unless another
  // part of the boundary comes within delta of q, or a corner is within 5 delta (mitered and
  // capped corners reshape the cut there). Where it must pass, |dist(m, cut) - delta| <= slack.
  rep.max_fit_deviation = 0;
  for (const Seg& p : pidx.segs()) {
    const double len = distance(p.a, p.b);
    if (len < 6 * delta) continue;
    const Point m = midpoint(p.a, p.b);
    const Vec2 inward{-(p.b.y - p.a.y) / len, (p.b.x - p.a.x) / len};
    const Point q = m + delta * inward;
    bool away = true;
    pidx.near(q, q, 5 * delta, [&](std::uint32_t k) {
      const Seg& o = pidx.segs()[k];
      if (o.owner != p.owner || (o.ring == p.ring && o.index == p.index)) return;
      if (distance_to_segment(q, o.a, o.b) < delta || distance(q, o.a) < 5 * delta || distance(q, o.b) < 5 * delta) away = false;
    });
    if (!away) continue;
    double d = INFINITY;
    cidx.near(m, m, 1.5 * delta, [&](std::uint32_t k) {
      const Seg& c = cidx.segs()[k];
      if (cuts[c.owner].piece == p.owner) d = std::min(d, distance_to_segment(m, c.a, c.b));
    });
    ++rep.straight_samples;
    const double dev = std::abs(d - delta);
    rep.max_fit_deviation = std::max(rep.max_fit_deviation, dev);
    if (!(dev <= slack)) issue("not-at-fit", "error", p.owner, m, d, delta);
  }
  return rep;
}

}  // namespace kerf
