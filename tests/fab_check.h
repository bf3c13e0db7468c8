// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The invariants of a fabrication job's result, as data: the planar map and pieces (exact,
// map_check.h), areas adding up, runs and trimmed Béziers following the polygon, and the fill
// uniform over each piece (decided here independently from the art's own polylines); and the fab
// SVG read back giving the very pieces and cuts. Used by the tests and by fuzz/fab_fuzz.cpp.

#include <kerf/fabricate.h>
#include <kerf/svg.h>

#include "map_check.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

namespace kerf::test {

struct FabValidity {
  std::vector<std::string> problems;
  std::size_t fill_samples = 0;  ///< points where the fill was checked
  bool ok() const { return problems.empty(); }
};

namespace fab_check_detail {

// Winding number of p with respect to a polyline closed by the line from its end to its start.
inline int winding_of(const std::vector<Point>& pts, Point p) {
  int w = 0;
  for (std::size_t i = 0, n = pts.size(); i < n; ++i) {
    const Point a = pts[i], b = pts[(i + 1) % n];
    const double c = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
    if (a.y <= p.y && b.y > p.y && c > 0) ++w;
    if (a.y > p.y && b.y <= p.y && c < 0) --w;
  }
  return w;
}

inline bool inside(const std::vector<Point>& ring, Point p) { return winding_of(ring, p) != 0; }

inline double edge_distance(const std::vector<Point>& ring, Point p) {
  double d = INFINITY;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) d = std::min(d, distance_to_segment(p, ring[i], ring[(i + 1) % n]));
  return d;
}

// A point of an art curve at a normalised parameter.
inline Point curve_at(const ArtCurve& c, double T) {
  const auto n = static_cast<double>(c.segments.size());
  const double x = std::clamp(T, 0.0, 1.0) * n;
  const auto k = static_cast<std::size_t>(std::min(std::floor(x), n - 1));
  return eval(c.segments[k], x - static_cast<double>(k));
}

inline std::string at(const std::string& what, const Piece& p) { return what + ": piece " + std::to_string(p.id); }

}  // namespace fab_check_detail

/// The fill is a property of the whole piece: every boundary of a filled region is an edge of the
/// map, so at points well inside a piece (next to the middle of its longest outer edges) the
/// topmost filled shape containing the point is the piece's fill. "Well inside" is more than 4
/// grid steps from the piece's boundary: a map edge lies within 1.7 steps of the chord it rounds,
/// so nearer points may lie across the drawn boundary from the piece. Pieces that absorbed a
/// merged sliver or small piece are sampled only outside the absorbed region.
inline void check_uniform_fill(const FabResult& f, const std::string& what, FabValidity& v) {
  using namespace fab_check_detail;
  std::vector<const Polyline*> own(f.art.curves.size(), nullptr);
  for (const Polyline& pl : f.lines.polylines)
    if (!pl.connector) own[pl.curve] = &pl;
  auto fill_at = [&](Point p) -> std::optional<Color> {
    for (std::size_t s = f.art.shapes.size(); s-- > 0;) {
      const ArtShape& sh = f.art.shapes[s];
      if (!sh.style.fill || sh.style.fill->a == 0) continue;
      int w = 0;
      for (std::uint32_t c = sh.first_curve; c < sh.first_curve + sh.curve_count; ++c)
        if (own[c]) w += winding_of(own[c]->points, p);
      if (sh.style.fill_rule == FillRule::EvenOdd ? w % 2 != 0 : w != 0) return sh.style.fill;
    }
    return std::nullopt;
  };
  for (const Piece& pc : f.pieces) {
    const auto n = pc.outer.size();
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    auto len = [&](std::size_t i) { return distance(pc.outer[i], pc.outer[(i + 1) % n]); };
    std::partial_sort(order.begin(), order.begin() + std::min<std::size_t>(3, n), order.end(),
                      [&](std::size_t a, std::size_t b) { return len(a) > len(b); });
    for (std::size_t k = 0; k < std::min<std::size_t>(3, n); ++k) {
      const Point a = pc.outer[order[k]], b = pc.outer[(order[k] + 1) % n];
      const double eps = std::min(1e-4, 0.25 * len(order[k])), clear = std::max(0.5 * eps, 4 * f.map.quantum_mm);
      const Vec2 u = (1 / len(order[k])) * (b - a);
      const Point p = Point{(a.x + b.x) / 2, (a.y + b.y) / 2} + eps * Vec2{-u.y, u.x};  // left of a CCW ring
      bool in = inside(pc.outer, p) && edge_distance(pc.outer, p) > clear;
      for (const auto& h : pc.holes) in = in && !inside(h, p) && edge_distance(h, p) > clear;
      for (const Removal& r : f.removed)
        for (const auto& path : r.paths)
          if (r.merged && path.size() >= 3 && (inside(path, p) || edge_distance(path, p) <= eps)) in = false;
      if (!in) continue;
      ++v.fill_samples;
      const auto want = fill_at(p);
      const std::string where = at(what, pc) + " at " + std::to_string(p.x) + "," + std::to_string(p.y);
      if (want.has_value() != pc.fill.has_value()) v.problems.push_back(where + ": fill present " + std::to_string(pc.fill.has_value()) + ", expected " + std::to_string(want.has_value()));
      else if (want && want->hex() != pc.fill->hex()) v.problems.push_back(where + ": fill " + pc.fill->hex() + ", expected " + want->hex());
    }
  }
}

/// Runs' contract: each end parameter is a point of the curve within the flattening tolerance
/// (plus grid rounding) of the ring vertex where the run ends. piece_curves' contract: each ring a
/// closed chain of segments meeting at identical points, every point of it within twice that of
/// the piece's polygon (the curve is within the tolerance; moving its ends onto the ring vertices
/// adds at most the same again).
inline void check_curves_follow_polygon(const FabResult& f, const std::string& what, FabValidity& v) {
  using namespace fab_check_detail;
  const double tol = f.lines.tolerance_mm, grid = 2 * f.map.quantum_mm;
  for (const auto& p : f.pieces)
    for (const Run& run : p.runs) {
      if (run.connector || run.ring > p.holes.size() || run.curve >= f.art.curves.size()) continue;  // reported by check_fab
      const auto& ring = run.ring == 0 ? p.outer : p.holes[run.ring - 1];
      const ArtCurve& c = f.art.curves[run.curve];
      if (distance(curve_at(c, run.t0), ring[run.first_vertex % ring.size()]) > tol + grid)
        v.problems.push_back(at(what, p) + ": run start off its vertex");
      if (distance(curve_at(c, run.t1), ring[(run.first_vertex + run.vertex_count - 1) % ring.size()]) > tol + grid)
        v.problems.push_back(at(what, p) + ": run end off its vertex");
    }
  for (const auto& p : f.pieces) {
    const auto rings = piece_curves(p, f.art);
    if (rings.size() != 1 + p.holes.size()) {
      v.problems.push_back(at(what, p) + ": piece_curves gives " + std::to_string(rings.size()) + " rings");
      continue;
    }
    for (std::size_t r = 0; r < rings.size(); ++r) {
      const auto& ring = rings[r];
      const auto& poly = r == 0 ? p.outer : p.holes[r - 1];
      if (ring.empty()) {
        v.problems.push_back(at(what, p) + ": empty curve ring " + std::to_string(r));
        continue;
      }
      for (std::size_t k = 0; k < ring.size(); ++k)
        if (!(ring[k].end() == ring[(k + 1) % ring.size()].start())) v.problems.push_back(at(what, p) + ": curve ring " + std::to_string(r) + " not chained");
      for (const auto& s : ring)
        for (double t : {0.25, 0.5, 0.75})
          if (edge_distance(poly, eval(s, t)) > 2 * (tol + grid))
            v.problems.push_back(at(what, p) + ": curve ring " + std::to_string(r) + " leaves its polygon");
    }
  }
}

/// Every invariant of a fab job's map and pieces (offsets and checks have their own oracles);
/// the trimmed Béziers too with `curves`. With `filled_only` (PieceOptions) the pieces are the
/// filled faces only: each must have a fill, and they cover at most the enclosed area.
inline FabValidity check_fab(const FabResult& f, const std::string& what = "", bool curves = true, bool filled_only = false) {
  FabValidity v;
  check_uniform_fill(f, what, v);
  if (f.map.euler_defect() != 0) v.problems.push_back(what + ": Euler defect " + std::to_string(f.map.euler_defect()));
  for (const auto& p : validate_map_edges(f.map).problems) v.problems.push_back(what + ": " + p);
  for (const auto& p : validate_pieces(f.pieces, f.map.quantum_mm).problems) v.problems.push_back(what + ": " + p);
  // Piece areas add up to the area the map encloses (minus the unbounded face's cycles).
  double enclosed = 0;
  for (const auto& c : f.map.faces[0].cycles) enclosed -= cycle_area(f.map, c);
  double sum = 0;
  for (const Piece& p : f.pieces) sum += p.area;
  const double eps = 1e-9 * (1 + std::abs(enclosed));
  if (filled_only ? !(sum <= enclosed + eps) : !(std::abs(sum - enclosed) <= eps))
    v.problems.push_back(what + ": piece areas " + std::to_string(sum) + " against the enclosed " + std::to_string(enclosed));
  if (filled_only)
    for (const Piece& p : f.pieces)
      if (!p.fill) v.problems.push_back(fab_check_detail::at(what, p) + ": no fill, with filled_only");
  for (const Piece& p : f.pieces) {
    double rings = ring_area(p.outer);
    for (const auto& r : p.holes) rings += ring_area(r);
    if (!(std::abs(p.area - rings) <= 1e-6 * (1 + p.area))) v.problems.push_back(fab_check_detail::at(what, p) + ": area is not its rings'");
    for (const Run& r : p.runs) {
      if (r.curve >= f.art.curves.size()) v.problems.push_back(fab_check_detail::at(what, p) + ": run names no curve");
      if (!(r.t0 >= 0 && r.t0 <= 1 && r.t1 >= 0 && r.t1 <= 1)) v.problems.push_back(fab_check_detail::at(what, p) + ": run parameters outside [0, 1]");
      if (r.ring > p.holes.size()) v.problems.push_back(fab_check_detail::at(what, p) + ": run on no ring");
    }
  }
  if (curves) check_curves_follow_polygon(f, what, v);
  return v;
}

/// The fab SVG (`fab_svg(f, false)`) read back with kerf's own reader: every ring of every piece
/// (paths `piece-<id>`) and of every cut (`cut-<index>`) comes back as the same closed polygon,
/// vertex for vertex and bit for bit once the page's origin is added back (the origin is on the
/// output grid, so moving it to the viewport's rounds nothing), and nothing else of those names.
inline FabValidity check_fab_svg_reads_back(const FabResult& f, const std::string& svg, const std::string& what = "") {
  FabValidity v;
  const auto back = read_svg(svg);
  if (!back) {
    v.problems.push_back(what + ": the fab SVG does not read back: " + back.error().describe());
    return v;
  }
  std::vector<const std::vector<Point>*> piece_rings, cut_rings;  // in the order written
  std::vector<std::string> piece_ids, cut_ids;
  for (const Piece& p : f.pieces) {
    for (std::size_t k = 0; k <= p.holes.size(); ++k) {
      piece_rings.push_back(k ? &p.holes[k - 1] : &p.outer);
      piece_ids.push_back("piece-" + std::to_string(p.id) + "#" + std::to_string(k));
    }
  }
  for (std::size_t c = 0; c < f.cuts.size(); ++c) {
    for (std::size_t k = 0; k <= f.cuts[c].holes.size(); ++k) {
      cut_rings.push_back(k ? &f.cuts[c].holes[k - 1] : &f.cuts[c].outer);
      cut_ids.push_back("cut-" + std::to_string(c) + "#" + std::to_string(k));
    }
  }
  // The page's origin, which the reader moves to the viewport's: (0, 0) unless the drawing
  // reaches below it.
  double x0 = 0, y0 = 0;
  if (const auto at = svg.find("viewBox=\""); at != std::string::npos) {
    char* end = nullptr;
    x0 = std::strtod(svg.c_str() + at + 9, &end);
    y0 = std::strtod(end, nullptr);
  }
  std::size_t next_piece = 0, next_cut = 0;
  for (const ArtCurve& c : back->curves) {
    const bool is_piece = c.id.rfind("piece-", 0) == 0, is_cut = c.id.rfind("cut-", 0) == 0;
    if (!is_piece && !is_cut) continue;
    std::size_t& next = is_piece ? next_piece : next_cut;
    const auto& rings = is_piece ? piece_rings : cut_rings;
    const auto& ids = is_piece ? piece_ids : cut_ids;
    if (next >= rings.size() || c.id != ids[next]) {
      v.problems.push_back(what + ": read back " + c.id + ", expected " + (next < ids.size() ? ids[next] : std::string("nothing")));
      return v;
    }
    const std::vector<Point>& ring = *rings[next++];
    bool same = c.closed && !c.implied_close && c.segments.size() == ring.size();
    for (std::size_t i = 0; same && i < ring.size(); ++i) {
      const Segment& s = c.segments[i];
      const Point a = ring[i], b = ring[(i + 1) % ring.size()];
      same = s.kind == SegmentKind::Line && s.p[0].x + x0 == a.x && s.p[0].y + y0 == a.y && s.p[1].x + x0 == b.x && s.p[1].y + y0 == b.y;
    }
    if (!same) v.problems.push_back(what + ": " + c.id + " reads back other than written");
  }
  if (next_piece != piece_rings.size() || next_cut != cut_rings.size())
    v.problems.push_back(what + ": " + std::to_string(next_piece) + " of " + std::to_string(piece_rings.size()) + " piece rings and " +
                         std::to_string(next_cut) + " of " + std::to_string(cut_rings.size()) + " cut rings read back");
  return v;
}

}  // namespace kerf::test
