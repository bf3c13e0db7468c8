// SPDX-License-Identifier: GPL-3.0-or-later
// Gap-tolerant snapping of open stroke ends. Inference runs in doubles (it decides what the
// artist meant, not topology); the planar map then makes the result exact. docs/snap.md.

#include <kerf/snap.h>

#include "segment_grid.h"
#include "large_alloc.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>

namespace kerf {
namespace {

struct Chord {
  std::uint32_t line, index;  // polyline, and chord i from points[i] to points[i + 1]
  Point a, b;
};

// Chords near a point, each once, in index order (deterministic).
class ChordIndex {
 public:
  ChordIndex(detail::LargeVector<Chord> chords, double cell) : grid_(std::move(chords), cell) {}
  const detail::LargeVector<Chord>& chords() const { return grid_.segs(); }
  void near(Point p, double r, std::vector<std::uint32_t>& out) const {
    out.clear();
    grid_.near(p, p, r, [&](std::uint32_t i) { out.push_back(i); });
    std::sort(out.begin(), out.end());
  }

 private:
  detail::SegmentGrid<Chord> grid_;
};

struct End {
  std::uint32_t line;
  bool at_start;
  Point p;
  Vec2 dir;  // outward unit tangent
};

// Chords near an end that belong to its own polyline within `gap` of arc length are not
// targets: they are the stroke itself. The arc length from the end to where the chord starts,
// when at most `limit`; infinity otherwise.
double own_arc(const Polyline& pl, bool at_start, std::uint32_t chord, double limit) {
  const std::size_t n = pl.points.size();
  double s = 0;
  if (at_start) {
    for (std::size_t i = 0; i + 1 < n && s <= limit; ++i) {
      if (i == chord) return s;
      s += distance(pl.points[i], pl.points[i + 1]);
    }
  } else {
    for (std::size_t i = n - 1; i > 0 && s <= limit; --i) {
      if (i - 1 == chord) return s;
      s += distance(pl.points[i - 1], pl.points[i]);
    }
  }
  return INFINITY;
}

// The arc length from the end of a stroke to its first contact with something, looking along
// its last stretch (arc length <= room): contact(a, b) gives the least parameter in [0, 1] at
// which chord ab (a on the end's side) touches it, or infinity. Infinity when nothing is met; a
// contact on the last chord may lie beyond `room`. The stretch ends inside the first chord
// longer than the room left (measured on the whole chord: the length of a cut piece can round
// below the room and must not let the next chord, farther than `room`, in). Chords are tested
// whole, never cut at the room: a cut end point is rounded, and whether a curve passing within
// rounding of the chord touches it must not depend on where the room ends.
template <class Contact>
double first_contact_along(const std::vector<Point>& pts, bool at_start, double room, Contact&& contact) {
  const std::size_t n = pts.size();
  double s = 0;
  for (std::size_t k = 0; k + 1 < n && s < room; ++k) {
    const Point a = at_start ? pts[k] : pts[n - 1 - k];
    const Point b = at_start ? pts[k + 1] : pts[n - 2 - k];
    const double len = distance(a, b), u = contact(a, b);
    if (u <= 1) return s + u * len;
    if (len > room - s) break;
    s += len;
  }
  return INFINITY;
}

// The least parameter u in [0, 1] of segment ab at which segment cd crosses or touches it;
// infinity when they are apart. Touching means an end point within `eta` of the other segment,
// as the on-curve rule does: exact zeros of orientations would make collinear contacts (a
// stroke running on along another, axis-parallel art) depend on the rounding of a rotation.
double first_contact(Point a, Point b, Point c, Point d, double eta) {
  if (distance_to_segment(a, c, d) <= eta) return 0;
  double u = INFINITY;
  if (distance_to_segment(c, a, b) <= eta) u = std::min(u, segment_parameter(c, a, b));
  if (distance_to_segment(d, a, b) <= eta) u = std::min(u, segment_parameter(d, a, b));
  if (distance_to_segment(b, c, d) <= eta) u = std::min(u, 1.0);
  auto orient = [](Point p, Point q, Point r) { return cross(q - p, r - p); };
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
    u = std::min(u, std::clamp(o3 / (o3 - o4), 0.0, 1.0));  // o3 and o4 of opposite signs: where ab crosses cd
  return u;
}

// Where an end or a connector meets a chord inside it, the point becomes a vertex of that
// polyline: the two then share an identical double point, hence one grid point in the planar
// map. A point computed on the chord in doubles (and an end that touches it as drawn) is
// generally not on the chord between the *rounded* end points, and can miss its pixel by a grid
// step, leaving the junction open.
struct Landing {
  std::uint32_t line, index;  // the chord
  double u;                   // where along it, in [0, 1]
  Point p;
};

// Inserts each landing point into its chord, in order along it; provenance is interpolated
// along the chord in the polyline's (segment + t) parameter, as the planar map does.
void insert_landings(Linework& lines, std::vector<Landing>& landings) {
  if (landings.empty()) return;
  std::sort(landings.begin(), landings.end(), [](const Landing& x, const Landing& y) {
    if (x.line != y.line) return x.line < y.line;
    if (x.index != y.index) return x.index < y.index;
    if (x.u != y.u) return x.u < y.u;
    return x.p.x < y.p.x || (x.p.x == y.p.x && x.p.y < y.p.y);
  });
  for (std::size_t k = 0; k < landings.size();) {
    Polyline& pl = lines.polylines[landings[k].line];
    const std::uint32_t last = pl.provenance.back().segment;
    auto value = [](Provenance pr) { return pr.segment + pr.t; };
    std::vector<Point> pts;
    std::vector<Provenance> prov;
    std::vector<std::uint32_t> on_chord;
    pts.reserve(pl.points.size() + 4);
    prov.reserve(pl.points.size() + 4);
    std::size_t next = k, old_on_chord = 0;
    for (std::uint32_t i = 0; i < pl.points.size(); ++i) {
      if (old_on_chord < pl.on_chord.size() && pl.on_chord[old_on_chord] == i) {
        on_chord.push_back(static_cast<std::uint32_t>(pts.size()));
        ++old_on_chord;
      }
      pts.push_back(pl.points[i]);
      prov.push_back(pl.provenance[i]);
      for (; next < landings.size() && landings[next].line == landings[k].line && landings[next].index == i; ++next) {
        const Landing& l = landings[next];
        if (l.p == pts.back()) continue;  // two landings at one point
        const double v0 = value(pl.provenance[i]), v1 = value(pl.provenance[i + 1]);
        const double v = std::clamp(v0 + l.u * (v1 - v0), std::min(v0, v1), std::max(v0, v1));
        const auto seg = std::min(static_cast<std::uint32_t>(std::max(v, 0.0)), last);
        on_chord.push_back(static_cast<std::uint32_t>(pts.size()));
        pts.push_back(l.p);
        prov.push_back({seg, std::clamp(v - seg, 0.0, 1.0)});
      }
    }
    pl.points = std::move(pts);
    pl.provenance = std::move(prov);
    pl.on_chord = std::move(on_chord);
    k = next;  // every landing of this line was inserted (chord indices are below the size)
  }
}

std::string junction_id(const char* kind, Point p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s@%.3f,%.3f", kind, p.x, p.y);
  return buf;
}

}  // namespace

Expected<Snapped> snap(Linework lines, const SnapOptions& options) {
  const detail::CallScope arena;  // the call's medium-sized scratch (src/large_alloc.h)
  const double gap = options.gap_mm;
  if (!std::isfinite(gap) || gap < 0)
    return Error{ErrorKind::InvalidArgument, "the snapping gap must be a finite number of mm >= 0", {}};
  Snapped out;
  if (gap > 0 && gap <= 2 * lines.tolerance_mm)
    return Error{ErrorKind::InvalidArgument,
                 "the snapping gap must exceed twice the flattening tolerance (so flattening cannot decide a near miss)", {}};

  // Open ends, with outward tangents (classified below).
  std::vector<End> ends;
  for (std::uint32_t l = 0; l < lines.polylines.size(); ++l) {
    const Polyline& pl = lines.polylines[l];
    if (pl.closed || pl.points.size() < 2 || pl.points.front() == pl.points.back()) continue;
    for (bool at_start : {true, false}) {
      const std::size_t n = pl.points.size();
      const Point p = at_start ? pl.points[0] : pl.points[n - 1];
      // Tangent from the first vertex at least a little away (skips zero-length chords).
      Vec2 d{};
      for (std::size_t k = 1; k < n && length(d) == 0; ++k) d = p - (at_start ? pl.points[k] : pl.points[n - 1 - k]);
      if (length(d) == 0) continue;
      ends.push_back({l, at_start, p, (1 / length(d)) * d});
    }
  }
  if (ends.empty()) {  // nothing to snap: every curve closed
    out.lines = std::move(lines);
    return out;
  }
  // Closer than this to a chord, an end touches it as drawn (gap 0 still makes those exact).
  const double on_curve = kGridQuantumMm / 4;
  const double reach = gap > 0 ? gap : on_curve;  // how far the rules look
  // Measures within a grid step of the gap are borderline (Snapped::borderline): the queries
  // look that much farther, to see the measures just beyond the gap too.
  const double band = gap > 0 ? kGridQuantumMm : 0, look = reach + band;

  // Chords and the spatial index. Only chords that come within `look` of some end can be a
  // candidate of any query below (every query is a disk of radius look around an end, and every
  // test on a candidate is exact), so only those are indexed: cells of size gap around the ends
  // mark where they may be; a chord whose box spans many cells is kept without looking.
  std::unordered_map<std::uint64_t, char> near_end;
  auto cell = [&](double v) { return static_cast<std::int64_t>(std::floor(v / reach)); };
  auto key = [](std::int64_t x, std::int64_t y) { return (static_cast<std::uint64_t>(x) << 32) ^ static_cast<std::uint32_t>(y); };
  for (const End& e : ends)
    for (std::int64_t x = cell(e.p.x - look); x <= cell(e.p.x + look); ++x)
      for (std::int64_t y = cell(e.p.y - look); y <= cell(e.p.y + look); ++y) near_end[key(x, y)] = 1;
  auto may_be_near = [&](Point a, Point b) {
    const std::int64_t x0 = cell(std::min(a.x, b.x)), x1 = cell(std::max(a.x, b.x));
    const std::int64_t y0 = cell(std::min(a.y, b.y)), y1 = cell(std::max(a.y, b.y));
    if ((x1 - x0 + 1) * (y1 - y0 + 1) > 64) return true;
    for (std::int64_t x = x0; x <= x1; ++x)
      for (std::int64_t y = y0; y <= y1; ++y)
        if (near_end.count(key(x, y))) return true;
    return false;
  };
  detail::LargeVector<Chord> chords;
  for (std::uint32_t l = 0; l < lines.polylines.size(); ++l) {
    const auto& pts = lines.polylines[l].points;
    for (std::uint32_t i = 0; i + 1 < pts.size(); ++i) {
      // A zero-length chord is no target: the map drops it, so an end "on" a lone dot would
      // be joined to nothing (its neighbours cover the point where the polyline has extent).
      if (!(pts[i] == pts[i + 1]) && may_be_near(pts[i], pts[i + 1])) chords.push_back({l, i, pts[i], pts[i + 1]});
    }
  }
  // Cells for the queries (a disk of radius gap around each end): with cells of side c, the
  // index costs about L / c entries for chords of total length L over the ends' box of area A,
  // and each of the N ends' queries scans about λ (c + 2 gap)² / c chords, λ = L / A the ink
  // per area; their sum is least at c = sqrt(A / N + 4 gap²), whatever L. (Cells sized by the
  // chords instead, twice their mean length, made a drawing of long crossing strokes a few
  // cells and every query a scan of most chords: 100,000 random lines took minutes to snap.)
  Box end_box;
  for (const End& e : ends) end_box.add(e.p);
  const double query_cell = std::sqrt(end_box.width() * end_box.height() / static_cast<double>(ends.size()) + 4 * reach * reach);
  const ChordIndex index(std::move(chords), std::max(reach, query_cell));
  const auto& all = index.chords();
  std::vector<std::uint32_t> cand;

  std::vector<char> borderline(ends.size(), 0);
  // Whether a chord is a target for end i (not the end's own stroke within `reach` of arc
  // length). An own chord starting within a grid step of that arc length is borderline for the
  // end when it comes closer to the end than along the stroke, within the queries' reach (a
  // straight stroke's next chord is exactly as far as the arc, so beyond the gap whenever the
  // gap would make it a target).
  auto target_ok = [&](std::size_t i, const Chord& c) {
    const End& e = ends[i];
    if (c.line != e.line) return true;
    const double arc = own_arc(lines.polylines[e.line], e.at_start, c.index, look);
    if (gap > 0 && std::abs(arc - reach) <= band) {
      const double d = distance_to_segment(e.p, c.a, c.b);
      if (d <= look && d < arc) borderline[i] = 1;
    }
    return !(arc <= reach);
  };

  std::vector<Landing> landings;  // inserted into their polylines at the end (insert_landings)
  auto land = [&](const Chord& c, Point p) {
    if (p == c.a || p == c.b) return;  // a vertex already
    landings.push_back({c.line, c.index, segment_parameter(p, c.a, c.b), p});
  };

  std::vector<char> free_end(ends.size(), 1);
  auto on_threshold = [&](double measure) { return std::abs(measure - gap) <= band; };
  // Whether end i's last stretch (arc length <= gap) meets what `contact` looks for (see
  // first_contact_along); the arc length to the first contact is the measure.
  auto overshoots = [&](std::size_t i, auto&& contact) {
    const double arc = first_contact_along(lines.polylines[ends[i].line].points, ends[i].at_start, gap + band, contact);
    if (on_threshold(arc)) borderline[i] = 1;
    return arc <= gap;
  };
  for (std::size_t i = 0; i < ends.size(); ++i) {
    const End& e = ends[i];
    index.near(e.p, look, cand);
    for (std::uint32_t ci : cand) {
      const Chord& c = all[ci];
      if (!target_ok(i, c)) continue;
      if (distance_to_segment(e.p, c.a, c.b) <= on_curve) {
        free_end[i] = 0;  // on a curve already: the chord is made to pass through the end
        land(c, e.p);
        break;
      }
    }
    if (!free_end[i] || gap == 0) continue;
    // Overshoot: the last stretch (arc length <= gap) of the stroke crosses another curve.
    if (overshoots(i, [&](Point a, Point b) {
          double u = INFINITY;
          for (std::uint32_t ci : cand)
            if (all[ci].line != e.line) u = std::min(u, first_contact(a, b, all[ci].a, all[ci].b, on_curve));
          return u;
        }))
      free_end[i] = 0;
  }
  if (gap == 0) {  // snapping off: only the touching ends above are made exact
    insert_landings(lines, landings);
    out.lines = std::move(lines);
    return out;
  }

  std::vector<Polyline> connectors;  // one per junction, same order
  // `onto`: the chord the connector lands inside, if any.
  auto add = [&](const char* kind, const End& e, Point to, std::vector<std::uint32_t> curves, const Chord* onto) {
    Junction j;
    j.kind = kind;
    j.id = junction_id(kind, e.p);
    j.curves = std::move(curves);
    j.at = e.p;
    j.to = to;
    j.distance = distance(e.p, to);
    if (std::find(options.veto.begin(), options.veto.end(), j.id) != options.veto.end()) return;
    if (onto) land(*onto, to);
    const Polyline& src = lines.polylines[e.line];
    Polyline conn;
    conn.curve = src.curve;
    conn.connector = true;
    const Provenance pr = e.at_start ? src.provenance.front() : src.provenance.back();
    conn.points = {e.p, to};
    conn.provenance = {pr, pr};
    connectors.push_back(std::move(conn));
    out.junctions.push_back(std::move(j));
  };

  auto before = [](Point a, Point b) { return a.x < b.x || (a.x == b.x && a.y < b.y); };

  // 1. Extension: each free end along its tangent to the first curve it meets within the gap.
  //    Independent per end, so the result does not depend on the order of anything.
  std::vector<std::pair<Point, Point>> extensions;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    if (!free_end[i]) continue;
    const End& e = ends[i];
    index.near(e.p, look, cand);
    double best_t = gap, min_t = INFINITY;  // min_t: the first hit at any distance
    Point hit{};
    std::uint32_t hit_chord = 0;
    bool found = false;
    for (std::uint32_t ci : cand) {
      const Chord& c = all[ci];
      if (!target_ok(i, c)) continue;
      const Vec2 cd = c.b - c.a;
      const double den = cross(e.dir, cd);
      // Parallel, or collinear with the ray up to a quarter grid step (both ends that close to
      // its line: then den and the hit are rounding noise, and a turned drawing would hit where
      // the drawn one does not): no hit; the pairing or nearest-point rule sees such a chord.
      if (den == 0 || (std::abs(cross(e.dir, c.a - e.p)) <= on_curve && std::abs(cross(e.dir, c.b - e.p)) <= on_curve)) continue;
      const Vec2 w = c.a - e.p;
      const double t = cross(w, cd) / den, u = cross(w, e.dir) / den;
      if (t > 0 && u >= 0 && u <= 1) min_t = std::min(min_t, t);
      if (t > 0 && u >= 0 && u <= 1 && (t < best_t || (t == best_t && (!found || before(c.a, hit))))) {  // up to the gap, inclusive
        best_t = t;
        hit = u <= 0 ? c.a : u >= 1 ? c.b : c.a + u * cd;
        hit_chord = ci;
        found = true;
      }
    }
    if (on_threshold(min_t)) borderline[i] = 1;
    if (!found) continue;
    free_end[i] = 0;
    extensions.emplace_back(e.p, hit);
    const Chord& c = all[hit_chord];
    add("extend", e, hit, {lines.polylines[e.line].curve, lines.polylines[c.line].curve}, &c);
  }

  // 2. An end whose last stretch (arc length <= gap) meets a connector just made overshoots the
  //    new junction: it is a tail, left for sanitize to trim.
  for (std::size_t i = 0; i < ends.size() && !extensions.empty(); ++i) {
    if (!free_end[i]) continue;
    const End& e = ends[i];
    // The connector lands on a stroke at q (computed in doubles, so "on" means within a
    // rounding-sized distance); it may also cross the stretch outright.
    if (overshoots(i, [&](Point a, Point b) {
          double u = INFINITY;
          for (const auto& [p, q] : extensions) {
            if (p == e.p) continue;
            u = std::min(u, first_contact(a, b, p, q, on_curve));
            if (distance_to_segment(q, a, b) <= 1e-9 * (1 + std::abs(q.x) + std::abs(q.y))) u = std::min(u, segment_parameter(q, a, b));
          }
          return u;
        }))
      free_end[i] = 0;
  }

  // 3. Pairs of free ends within the gap, closest first (ties by position): order-independent.
  struct Pair {
    double d;
    std::size_t i, j;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    if (!free_end[i]) continue;
    for (std::size_t j = i + 1; j < ends.size(); ++j) {
      if (!free_end[j]) continue;
      const double d = distance(ends[i].p, ends[j].p);
      if (d > look) continue;
      // The two ends of one short stroke are not a gap to close.
      if (ends[i].line == ends[j].line) {
        double len = 0;
        const auto& pts = lines.polylines[ends[i].line].points;
        for (std::size_t k = 1; k < pts.size(); ++k) len += distance(pts[k - 1], pts[k]);
        if (std::abs(len - 3 * gap) <= 3 * band) borderline[i] = borderline[j] = 1;  // 3 gap moves 3 times as far
        if (len <= 3 * gap) continue;
      }
      if (on_threshold(d)) borderline[i] = borderline[j] = 1;
      if (d <= gap) pairs.push_back({d, i, j});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [&](const Pair& x, const Pair& y) {
    if (x.d != y.d) return x.d < y.d;
    const Point xa = before(ends[x.i].p, ends[x.j].p) ? ends[x.i].p : ends[x.j].p;
    const Point ya = before(ends[y.i].p, ends[y.j].p) ? ends[y.i].p : ends[y.j].p;
    return before(xa, ya);
  });
  for (const Pair& pr : pairs) {
    if (!free_end[pr.i] || !free_end[pr.j]) continue;
    free_end[pr.i] = free_end[pr.j] = 0;
    const bool i_first = before(ends[pr.i].p, ends[pr.j].p);
    const End& a = ends[i_first ? pr.i : pr.j];
    const End& b = ends[i_first ? pr.j : pr.i];
    add("join-ends", a, b.p, {lines.polylines[a.line].curve, lines.polylines[b.line].curve}, nullptr);
  }

  // 4. Remaining free ends: to the nearest curve point within the gap.
  for (std::size_t i = 0; i < ends.size(); ++i) {
    if (!free_end[i]) continue;
    const End& e = ends[i];
    index.near(e.p, look, cand);
    double best_d = gap, min_d = INFINITY;
    Point nearest_pt{};
    std::uint32_t near_chord = 0;
    bool near_found = false;
    for (std::uint32_t ci : cand) {
      const Chord& c = all[ci];
      if (!target_ok(i, c)) continue;
      const Point q = c.a + segment_parameter(e.p, c.a, c.b) * (c.b - c.a);
      const double d = distance(e.p, q);
      min_d = std::min(min_d, d);
      if (d < best_d || (d == best_d && (!near_found || before(q, nearest_pt)))) {  // up to the gap, inclusive
        best_d = d;
        nearest_pt = q;
        near_chord = ci;
        near_found = true;
      }
    }
    if (on_threshold(min_d)) borderline[i] = 1;
    if (!near_found) continue;
    const Chord& c = all[near_chord];
    add("join-curve", e, nearest_pt, {lines.polylines[e.line].curve, lines.polylines[c.line].curve}, &c);
  }
  insert_landings(lines, landings);
  // Deterministic order: connectors and junctions sorted by junction id.
  std::vector<std::size_t> perm(out.junctions.size());
  for (std::size_t k = 0; k < perm.size(); ++k) perm[k] = k;
  std::sort(perm.begin(), perm.end(), [&](std::size_t x, std::size_t y) { return out.junctions[x].id < out.junctions[y].id; });
  std::vector<Junction> js;
  out.lines = std::move(lines);
  for (std::size_t k : perm) {
    js.push_back(std::move(out.junctions[k]));
    out.lines.polylines.push_back(std::move(connectors[k]));
  }
  out.junctions = std::move(js);
  for (std::size_t i = 0; i < ends.size(); ++i)
    if (borderline[i]) out.borderline.push_back(ends[i].p);
  std::sort(out.borderline.begin(), out.borderline.end(), before);
  out.borderline.erase(std::unique(out.borderline.begin(), out.borderline.end()), out.borderline.end());
  return out;
}

}  // namespace kerf
