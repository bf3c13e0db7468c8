// SPDX-License-Identifier: GPL-3.0-or-later
// Certified flattening. Placement follows the parabola-integral method (Levien 2019) for near-
// minimal vertex counts; every chord is then certified against the true segment with an exact
// polynomial bound, and a chord that fails is bisected. docs/flatten.md has the argument.

#include <kerf/flatten.h>
#include <kerf/tolerance.h>

#include "format.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace kerf {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Range of a Bernstein polynomial of degree n <= 3 over [0, 1]: its values at 0, 1 and at the
// roots of its derivative, so the range is exact up to rounding.
struct Range {
  double lo, hi;
};
Range bernstein_range(const double* c, int n) {
  Range r{std::min(c[0], c[n]), std::max(c[0], c[n])};
  auto value = [&](double u) {
    const double m = 1 - u;
    if (n == 2) return m * m * c[0] + 2 * m * u * c[1] + u * u * c[2];
    return m * m * m * c[0] + 3 * m * m * u * c[1] + 3 * m * u * u * c[2] + u * u * u * c[3];
  };
  double roots[2];
  int k = 0;
  if (n == 2) {
    const double e0 = c[1] - c[0], e1 = c[2] - c[1];
    k = detail::quadratic_roots_01(0, e1 - e0, e0, roots);
  } else if (n == 3) {
    const double e0 = c[1] - c[0], e1 = c[2] - c[1], e2 = c[3] - c[2];
    k = detail::quadratic_roots_01(e0 - 2 * e1 + e2, 2 * (e1 - e0), e0, roots);
  }
  for (int i = 0; i < k; ++i) {
    const double v = value(roots[i]);
    r.lo = std::min(r.lo, v);
    r.hi = std::max(r.hi, v);
  }
  return r;
}

double max_abs_coordinate(const Segment& s) {
  double m = 0;
  for (int i = 0; i <= s.degree(); ++i) m = std::max({m, std::abs(s.p[i].x), std::abs(s.p[i].y)});
  return m;
}

// Levien's closed-form approximations of the integral of sqrt(curvature) along the unit
// parabola y = x^2 and of its inverse (constants from "Flattening quadratic Béziers", 2019).
double approx_parabola_integral(double x) {
  constexpr double kD = 0.67;
  constexpr double kD4 = kD * kD * kD * kD;
  return x / (1 - kD + std::sqrt(std::sqrt(kD4 + 0.25 * x * x)));
}
double approx_parabola_inv_integral(double x) {
  constexpr double kB = 0.39;
  return x * (1 - kB + std::sqrt(kB * kB + 0.25 * x * x));
}

// A quadratic mapped onto the unit parabola: where to put vertices for uniform error.
struct ParabolaParams {
  double a0 = 0, a2 = 0, u0 = 0, uscale = 0;
  double val = 0;  // count of chords needed is val / (2 sqrt(tol))
  bool degenerate = true;

  double t_at(double x) const {  // x in [0, 1] of the integral -> parameter t of the quad
    if (degenerate) return x;
    const double u = approx_parabola_inv_integral(a0 + (a2 - a0) * x);
    return (u - u0) * uscale;
  }
};

ParabolaParams parabola_params(Point p0, Point p1, Point p2, double sqrt_tol) {
  ParabolaParams r;
  const Vec2 d01 = p1 - p0, d12 = p2 - p1, dd = d01 - d12;
  const double cr = cross(p2 - p0, dd);
  const double x0 = dot(d01, dd) / cr, x2 = dot(d12, dd) / cr;
  const double scale = std::abs(cr / (std::sqrt(dot(dd, dd)) * (x2 - x0)));
  if (!(std::isfinite(x0) && std::isfinite(x2) && std::isfinite(scale)) || scale == 0 ||
      x0 == x2) {
    return r;  // straight (collinear control points): one chord; certification decides
  }
  r.a0 = approx_parabola_integral(x0);
  r.a2 = approx_parabola_integral(x2);
  const double da = std::abs(r.a2 - r.a0);
  const double sqrt_scale = std::sqrt(scale);
  if (std::signbit(x0) == std::signbit(x2)) {
    r.val = da * sqrt_scale;
  } else {  // the parabola's vertex (curvature peak) is inside: cap its contribution
    const double xmin = sqrt_tol / sqrt_scale;
    r.val = sqrt_tol * da / approx_parabola_integral(xmin);
  }
  r.u0 = approx_parabola_inv_integral(r.a0);
  const double u2 = approx_parabola_inv_integral(r.a2);
  r.uscale = 1 / (u2 - r.u0);
  r.degenerate = !(std::isfinite(r.val) && std::isfinite(r.uscale));
  if (r.degenerate) r.val = 0;
  return r;
}

// Fraction of the tolerance the placement aims at, so that the approximate integrals rarely
// place a chord that fails certification (a failure costs a bisection, i.e. one extra vertex).
constexpr double kPlacementFraction = 0.97;
// Cubics are placed via quadratic approximations with this share of the tolerance.
constexpr double kCubicToQuadFraction = 0.1;

// Rounding allowance of the bound computation for a segment (docs/flatten.md, "Rounding").
double rounding_margin(const Segment& s) { return 32 * kEps * max_abs_coordinate(s); }

// The bound for the chord from a = eval(s, t0) to b = eval(s, t1), given those points.
// `tolerance_hint`: when a cheap upper bound already meets it, that bound is returned instead of
// the exact range (the result is an upper bound either way).
double chord_bound(const Segment& s, double t0, Point a, double t1, Point b, double margin,
                   double tolerance_hint = 0) {
  if (s.kind == SegmentKind::Line) return margin;
  const int n = s.degree();
  // Control points of s restricted to [t0, t1], from the end points and end derivatives (the
  // hodograph form of the sub-curve): q1 = a + h B'(t0) / n, q_{n-1} = b - h B'(t1) / n.
  const double h = (t1 - t0) / n;
  Point q[4];
  q[0] = a;
  q[n] = b;
  q[1] = a + h * derivative(s, t0);
  if (n == 3) q[2] = b - h * derivative(s, t1);
  const Vec2 d = b - a;
  const double len = std::sqrt(dot(d, d));
  if (len == 0 || len < 1e-9 * std::max(std::abs(a.x), std::abs(a.y))) {
    double m = 0;
    for (int i = 1; i <= n; ++i) m = std::max(m, distance(q[i], a));
    return m + len + margin;
  }
  const Vec2 u{d.x / len, d.y / len};  // not (1 / len) * d: 1 / len overflows for subnormal chords
  double perp[4], along[4];
  bool inside = true;  // projection of the control polygon within the chord
  for (int i = 0; i <= n; ++i) {
    perp[i] = cross(u, q[i] - a);
    along[i] = dot(u, q[i] - a);
    inside = inside && along[i] >= 0 && along[i] <= len;
  }
  // Over [0, 1] the sub-curve's signed distance from the chord's line and its projection onto
  // the line are Bernstein polynomials with these coefficients; their exact ranges bound the
  // distance from the curve to the chord segment (docs/flatten.md).
  double max_perp;
  // Cheap bound first: with perp[0] = 0, |d(u)| = |3u(1-u)((1-u)c1 + u c2) + u^3 c3| is at most
  // (3/4) max(|c1|, |c2|) + |c3| (quads: |c1|/2 + |c2|); it is exact for symmetric arcs, which
  // most short chords of smooth curves are, and the exact range is computed only when needed.
  const double cheap = n == 3 ? 0.75 * std::max(std::abs(perp[1]), std::abs(perp[2])) + std::abs(perp[3])
                              : 0.5 * std::abs(perp[1]) + std::abs(perp[2]);
  if (inside && cheap + margin <= tolerance_hint) {
    max_perp = cheap;
  } else {
    const Range pr = bernstein_range(perp, n);
    max_perp = std::max(-pr.lo, pr.hi);
  }
  if (inside) return max_perp + margin;  // convex hull: the projection stays on the chord
  const Range ar = bernstein_range(along, n);
  const double overshoot = std::max({0.0, -ar.lo, ar.hi - len});
  return std::sqrt(max_perp * max_perp + overshoot * overshoot) + margin;
}

struct Emitter {
  const Segment& s;
  double tol;
  std::vector<Point>& points;
  std::vector<double>& ts;
  double margin = rounding_margin(s);
  double t_prev = 0;
  Point p_prev = s.start();

  void chord_to(double t, int depth = 0) {
    if (!(t > t_prev)) return;
    const Point p = eval(s, t);
    // Written so that a NaN bound counts as a failure, never as a pass.
    if (depth < 48 && !(chord_bound(s, t_prev, p_prev, t, p, margin, tol) <= tol)) {
      const double mid = 0.5 * (t_prev + t);
      if (mid > t_prev && mid < t) {
        chord_to(mid, depth + 1);
        chord_to(t, depth + 1);
        return;
      }
    }
    points.push_back(p);
    ts.push_back(t);
    t_prev = t;
    p_prev = p;
  }
};

}  // namespace

double chord_deviation_bound(const Segment& s, double t0, double t1) {
  return chord_bound(s, t0, eval(s, t0), t1, eval(s, t1), rounding_margin(s));
}

void flatten_segment(const Segment& s, double tolerance, std::vector<Point>& points,
                     std::vector<double>& ts) {
  Emitter em{s, tolerance, points, ts};
  if (s.kind == SegmentKind::Line) {
    em.chord_to(1);
    return;
  }
  const double target = kPlacementFraction * tolerance;
  if (s.kind == SegmentKind::Quad) {
    const double sqrt_tol = std::sqrt(target);
    const ParabolaParams pp = parabola_params(s.p[0], s.p[1], s.p[2], sqrt_tol);
    const double count = std::ceil(0.5 * pp.val / sqrt_tol);
    const int n = count >= 1 && count < 1e7 ? static_cast<int>(count) : 1;
    for (int i = 1; i < n; ++i) em.chord_to(pp.t_at(static_cast<double>(i) / n));
    em.chord_to(1);
    return;
  }
  // Cubic: approximate by quads (error bound (sqrt(3)/36)|p3 - 3p2 + 3p1 - p0| h^3 for a
  // parameter fraction h), then distribute vertices over all quads by their integrals.
  const Vec2 third = (s.p[3] - s.p[0]) + 3.0 * ((s.p[1] - s.p[2]));
  const double quad_tol = kCubicToQuadFraction * tolerance;
  const double err = (std::sqrt(3.0) / 36.0) * length(third);
  const double nq_real = std::ceil(std::cbrt(err / quad_tol));
  const int nq = std::clamp(std::isfinite(nq_real) ? static_cast<int>(nq_real) : 1, 1, 64);
  // Placement aims at the whole target: certification, not placement, guarantees the bound, so
  // no share of the tolerance needs reserving for the quadratic approximation.
  const double sqrt_tol = std::sqrt(target);
  ParabolaParams params[64];
  double total = 0;
  // Sub-cubic on [a, b] from end points and end derivatives (hodograph form), sharing each knot's
  // point and derivative between neighbouring pieces; its mid-point quadratic has control point
  // (3 (q1 + q2) - q0 - q3) / 4.
  const double h = 1.0 / nq;
  Point pa = s.p[0];
  Vec2 da = derivative(s, 0.0);
  for (int i = 0; i < nq; ++i) {
    const double tb = static_cast<double>(i + 1) / nq;
    const Point pb = i + 1 == nq ? s.p[3] : eval(s, tb);
    const Vec2 db = derivative(s, tb);
    const Point q1 = pa + (h / 3) * da, q2 = pb - (h / 3) * db;
    const Point ctrl{(3 * (q1.x + q2.x) - pa.x - pb.x) / 4, (3 * (q1.y + q2.y) - pa.y - pb.y) / 4};
    params[i] = parabola_params(pa, ctrl, pb, sqrt_tol);
    total += params[i].val;
    pa = pb;
    da = db;
  }
  const double count = std::ceil(0.5 * total / sqrt_tol);
  const int n = count >= 1 && count < 1e7 ? static_cast<int>(count) : 1;
  const double step = total / n;
  double before = 0;  // integral of quads before quad q
  int q = 0;
  for (int i = 1; i < n; ++i) {
    const double target_val = step * i;
    while (q < nq - 1 && before + params[q].val < target_val) before += params[q++].val;
    const double x = params[q].val > 0 ? std::clamp((target_val - before) / params[q].val, 0.0, 1.0)
                                       : 0.0;
    em.chord_to((q + params[q].t_at(x)) / nq);
  }
  em.chord_to(1);
}

std::size_t Linework::vertex_count() const {
  std::size_t n = 0;
  for (const auto& p : polylines) n += p.points.size();
  return n;
}

Expected<Linework> flatten(const Art& art, double tolerance_mm, std::size_t max_vertices) {
  if (!std::isfinite(tolerance_mm) || tolerance_mm <= 0) {
    return Error{ErrorKind::InvalidArgument,
                 "flattening tolerance must be a positive finite number of mm", {}};
  }
  double max_coord = 0;
  for (const auto& c : art.curves)
    for (const auto& s : c.segments)
      for (int i = 0; i <= s.degree(); ++i) {
        if (!is_finite(s.p[i]))
          return Error{ErrorKind::InvalidInput, "curve " + c.id + " has a non-finite point", {}};
        max_coord = std::max({max_coord, std::abs(s.p[i].x), std::abs(s.p[i].y)});
      }
  if (tolerance_mm < kMinRelativeFlattenTolerance * max_coord) {
    return Error{ErrorKind::InvalidArgument,
                 "flattening tolerance " + std::to_string(tolerance_mm) +
                     " mm is below double precision for coordinates up to " +
                     std::to_string(max_coord) + " mm",
                 {}};
  }
  Linework out;
  out.tolerance_mm = tolerance_mm;
  std::vector<Point> pts;
  std::vector<double> ts;
  std::size_t vertices = 0;
  for (std::uint32_t ci = 0; ci < art.curves.size(); ++ci) {
    const ArtCurve& c = art.curves[ci];
    if (c.segments.empty()) continue;
    Polyline pl;
    pl.curve = ci;
    pl.closed = c.closed;
    pl.points.push_back(c.segments.front().start());
    pl.provenance.push_back({0, 0.0});
    const auto nseg = static_cast<std::uint32_t>(c.segments.size());
    for (std::uint32_t k = 0; k < nseg; ++k) {
      pts.clear();
      ts.clear();
      flatten_segment(c.segments[k], tolerance_mm, pts, ts);
      vertices += pts.size() + (k == 0);
      if (vertices > max_vertices)
        return Error{ErrorKind::LimitExceeded,
                     "flattening to " + detail::number(tolerance_mm) + " mm makes more than " + std::to_string(max_vertices) +
                         " polyline vertices (curve " + c.id + " and those before it): the curves are very large for this tolerance; use a coarser one",
                     {}};
      for (std::size_t i = 0; i < pts.size(); ++i) {
        pl.points.push_back(pts[i]);
        // The end vertex of segment k is the start of segment k + 1 (the same double point).
        if (ts[i] == 1.0 && k + 1 < nseg)
          pl.provenance.push_back({k + 1, 0.0});
        else
          pl.provenance.push_back({k, ts[i]});
      }
    }
    out.polylines.push_back(std::move(pl));
  }
  return out;
}

}  // namespace kerf
