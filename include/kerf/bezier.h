// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file bezier.h
/// Line, quadratic and cubic Bézier segments as one plain value type, with evaluation,
/// derivatives, de Casteljau splitting, tight bounds, curvature and nearest-point queries.
/// Header-only. Parameters t are in [0, 1]; coordinates are whatever the caller uses (kerf: mm).

#include <kerf/detail/poly.h>
#include <kerf/geometry.h>

#include <array>
#include <cstdint>
#include <limits>
#include <utility>

namespace kerf {

/// The degree of a segment: Line = 1, Quad = 2, Cubic = 3.
enum class SegmentKind : std::uint8_t { Line = 1, Quad = 2, Cubic = 3 };

/// One polynomial Bézier segment. Only `p[0..degree()]` are meaningful; the rest are ignored.
struct Segment {
  SegmentKind kind = SegmentKind::Line;
  std::array<Point, 4> p{};

  static constexpr Segment line(Point a, Point b) { return {SegmentKind::Line, {a, b, b, b}}; }
  static constexpr Segment quad(Point a, Point b, Point c) {
    return {SegmentKind::Quad, {a, b, c, c}};
  }
  static constexpr Segment cubic(Point a, Point b, Point c, Point d) {
    return {SegmentKind::Cubic, {a, b, c, d}};
  }

  constexpr int degree() const { return static_cast<int>(kind); }
  constexpr Point start() const { return p[0]; }
  constexpr Point end() const { return p[static_cast<int>(kind)]; }
  /// True when every control point coincides (the segment is a single point).
  constexpr bool is_point() const {
    for (int i = 1; i <= degree(); ++i)
      if (!(p[i] == p[0])) return false;
    return true;
  }
  friend constexpr bool operator==(const Segment& a, const Segment& b) {
    if (a.kind != b.kind) return false;
    for (int i = 0; i <= a.degree(); ++i)
      if (!(a.p[i] == b.p[i])) return false;
    return true;
  }
};

/// Stable lower-case name: "line", "quad" or "cubic".
constexpr const char* to_string(SegmentKind k) {
  return k == SegmentKind::Line ? "line" : k == SegmentKind::Quad ? "quad" : "cubic";
}

/// The point at parameter t (Bernstein form). Exact at t = 0 and t = 1: returns p[0] and end().
constexpr Point eval(const Segment& s, double t) {
  const double mt = 1 - t;
  switch (s.kind) {
    case SegmentKind::Line:
      return {mt * s.p[0].x + t * s.p[1].x, mt * s.p[0].y + t * s.p[1].y};
    case SegmentKind::Quad: {
      const double w0 = mt * mt, w1 = 2 * mt * t, w2 = t * t;
      return {w0 * s.p[0].x + w1 * s.p[1].x + w2 * s.p[2].x,
              w0 * s.p[0].y + w1 * s.p[1].y + w2 * s.p[2].y};
    }
    case SegmentKind::Cubic: {
      const double w0 = mt * mt * mt, w1 = 3 * mt * mt * t, w2 = 3 * mt * t * t, w3 = t * t * t;
      return {w0 * s.p[0].x + w1 * s.p[1].x + w2 * s.p[2].x + w3 * s.p[3].x,
              w0 * s.p[0].y + w1 * s.p[1].y + w2 * s.p[2].y + w3 * s.p[3].y};
    }
  }
  return s.p[0];
}

/// First derivative dB/dt at t.
constexpr Vec2 derivative(const Segment& s, double t) {
  const double mt = 1 - t;
  switch (s.kind) {
    case SegmentKind::Line:
      return s.p[1] - s.p[0];
    case SegmentKind::Quad:
      return 2 * (mt * (s.p[1] - s.p[0]) + t * (s.p[2] - s.p[1]));
    case SegmentKind::Cubic:
      return 3 * (mt * mt * (s.p[1] - s.p[0]) + 2 * mt * t * (s.p[2] - s.p[1]) +
                  t * t * (s.p[3] - s.p[2]));
  }
  return {};
}

/// Second derivative d²B/dt² at t.
constexpr Vec2 second_derivative(const Segment& s, double t) {
  switch (s.kind) {
    case SegmentKind::Line:
      return {};
    case SegmentKind::Quad:
      return 2 * ((s.p[2] - s.p[1]) - (s.p[1] - s.p[0]));
    case SegmentKind::Cubic: {
      const Vec2 a = (s.p[2] - s.p[1]) - (s.p[1] - s.p[0]);
      const Vec2 b = (s.p[3] - s.p[2]) - (s.p[2] - s.p[1]);
      return 6 * ((1 - t) * a + t * b);
    }
  }
  return {};
}

/// Signed curvature at t (1/mm for mm input): positive where the curve turns counter-clockwise
/// in kerf's y-down coordinates. Infinite at a cusp (zero first derivative); 0 for lines.
inline double curvature(const Segment& s, double t) {
  const Vec2 d1 = derivative(s, t);
  const double speed = length(d1);
  const double c = cross(d1, second_derivative(s, t));
  if (speed == 0) return std::numeric_limits<double>::infinity();
  return c / (speed * speed * speed);
}

/// de Casteljau split at t: returns the pieces on [0, t] and [t, 1], of the same kind.
/// The split point is shared exactly: first.end() == second.start().
constexpr std::pair<Segment, Segment> split(const Segment& s, double t) {
  std::array<Point, 4> w = s.p;
  const int n = s.degree();
  Segment left{s.kind, {}}, right{s.kind, {}};
  left.p[0] = w[0];
  right.p[n] = w[n];
  for (int level = 1; level <= n; ++level) {
    for (int i = 0; i + level <= n; ++i) w[i] = lerp(w[i], w[i + 1], t);
    left.p[level] = w[0];
    right.p[n - level] = w[n - level];
  }
  for (int i = n + 1; i < 4; ++i) left.p[i] = left.p[n], right.p[i] = right.p[n];
  return {left, right};
}

/// The piece of `s` on [t0, t1] (t0 < t1), reparametrised to [0, 1].
/// Its end points are eval(s, t0) and eval(s, t1) up to rounding; use `eval` when exact agreement
/// with other vertices matters.
constexpr Segment subsegment(const Segment& s, double t0, double t1) {
  if (t0 <= 0 && t1 >= 1) return s;
  Segment r = t1 >= 1 ? s : split(s, t1).first;
  if (t0 > 0) r = split(r, t0 / t1).second;
  return r;
}

/// Tight axis-aligned bounds (end points plus interior extrema of x(t) and y(t)).
inline Box bounds(const Segment& s) {
  Box b;
  b.add(s.start());
  b.add(s.end());
  if (s.kind == SegmentKind::Line) return b;
  // Derivative components as quadratics a t^2 + b t + c (a = 0 for quads).
  auto extrema = [&](double p0, double p1, double p2, double p3, double ts[2]) {
    if (s.kind == SegmentKind::Quad) {
      // B'(t)/2 = (p1 - p0) + t (p0 - 2 p1 + p2)
      return detail::quadratic_roots_01(0, p0 - 2 * p1 + p2, p1 - p0, ts);
    }
    const double a = -p0 + 3 * p1 - 3 * p2 + p3;
    const double bb = 2 * (p0 - 2 * p1 + p2);
    const double c = p1 - p0;
    return detail::quadratic_roots_01(a, bb, c, ts);
  };
  double ts[2];
  const int nx = extrema(s.p[0].x, s.p[1].x, s.p[2].x, s.p[3].x, ts);
  for (int i = 0; i < nx; ++i) b.add(eval(s, ts[i]));
  const int ny = extrema(s.p[0].y, s.p[1].y, s.p[2].y, s.p[3].y, ts);
  for (int i = 0; i < ny; ++i) b.add(eval(s, ts[i]));
  return b;
}

/// Bounds of the control polygon; contains the segment (convex hull property).
inline Box control_bounds(const Segment& s) {
  Box b;
  for (int i = 0; i <= s.degree(); ++i) b.add(s.p[i]);
  return b;
}

namespace detail {
/// Power-basis coefficients of x(t) and y(t): x(t) = x[0] + x[1] t + ... up to the degree
/// (the rest left untouched).
inline void power_basis(const Segment& s, double x[4], double y[4]) {
  const Point* p = s.p.data();
  switch (s.degree()) {
    case 1:
      x[0] = p[0].x, x[1] = p[1].x - p[0].x;
      y[0] = p[0].y, y[1] = p[1].y - p[0].y;
      break;
    case 2:
      x[0] = p[0].x, x[1] = 2 * (p[1].x - p[0].x), x[2] = p[0].x - 2 * p[1].x + p[2].x;
      y[0] = p[0].y, y[1] = 2 * (p[1].y - p[0].y), y[2] = p[0].y - 2 * p[1].y + p[2].y;
      break;
    default:
      x[0] = p[0].x, x[1] = 3 * (p[1].x - p[0].x), x[2] = 3 * (p[0].x - 2 * p[1].x + p[2].x);
      x[3] = -p[0].x + 3 * p[1].x - 3 * p[2].x + p[3].x;
      y[0] = p[0].y, y[1] = 3 * (p[1].y - p[0].y), y[2] = 3 * (p[0].y - 2 * p[1].y + p[2].y);
      y[3] = -p[0].y + 3 * p[1].y - 3 * p[2].y + p[3].y;
  }
}
}  // namespace detail

/// Result of `nearest`.
struct Nearest {
  double t = 0;         ///< parameter of the closest point
  double distance = 0;  ///< distance from the query to eval(s, t)
};

/// The closest point of `s` to `q`: all critical points of |B(t) - q|² are isolated by Bernstein
/// subdivision (no sampling), so the global minimum is found; accuracy is that of double
/// bisection on t (about 1e-15 relative).
inline Nearest nearest(const Segment& s, Point q) {
  Nearest best{0, distance(q, s.start())};
  const double de = distance(q, s.end());
  if (de < best.distance) best = {1, de};
  // Power-basis coefficients of x(t) - qx, y(t) - qy.
  const int n = s.degree();
  double px[4] = {}, py[4] = {};
  detail::power_basis(s, px, py);
  px[0] -= q.x;
  py[0] -= q.y;
  // f'(t)/2 = x x' + y y', degree 2n - 1.
  double g[6] = {};
  for (int i = 0; i <= n; ++i)
    for (int j = 1; j <= n; ++j) g[i + j - 1] += j * (px[i] * px[j] + py[i] * py[j]);
  const auto poly = detail::to_bernstein<6>(g, 2 * n - 1);
  detail::bernstein_roots(poly, 0.0, 1.0, [&](double t) {
    const double d = distance(q, eval(s, t));
    if (d < best.distance) best = {t, d};
  });
  return best;
}

}  // namespace kerf
