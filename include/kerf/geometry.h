// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file geometry.h
/// Plain 2D value types: points, vectors, boxes and affine transforms, in millimetres unless a
/// function says otherwise. Coordinates follow SVG: x to the right, y down. "Counter-clockwise"
/// anywhere in kerf means positive signed area in these coordinates (shoelace formula), which
/// appears clockwise on screen.

#include <algorithm>
#include <cmath>
#include <limits>

namespace kerf {

/// A displacement. `Point - Point` gives a `Vec2`; `Point + Vec2` gives a `Point`.
struct Vec2 {
  double x = 0;
  double y = 0;

  friend constexpr Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
  friend constexpr Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
  friend constexpr Vec2 operator-(Vec2 a) { return {-a.x, -a.y}; }
  friend constexpr Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
  friend constexpr Vec2 operator*(Vec2 a, double s) { return {s * a.x, s * a.y}; }
  friend constexpr bool operator==(Vec2, Vec2) = default;
};

/// A location.
struct Point {
  double x = 0;
  double y = 0;

  friend constexpr Point operator+(Point p, Vec2 v) { return {p.x + v.x, p.y + v.y}; }
  friend constexpr Point operator-(Point p, Vec2 v) { return {p.x - v.x, p.y - v.y}; }
  friend constexpr Vec2 operator-(Point a, Point b) { return {a.x - b.x, a.y - b.y}; }
  friend constexpr bool operator==(Point, Point) = default;
};

/// Dot product.
constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
/// z of the 3D cross product; positive when `b` is counter-clockwise of `a`.
constexpr double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
/// Euclidean length.
inline double length(Vec2 v) { return std::hypot(v.x, v.y); }
/// Euclidean distance.
inline double distance(Point a, Point b) { return length(a - b); }
/// Affine combination `a + t (b - a)`; exact at t = 0 and t = 1.
constexpr Point lerp(Point a, Point b, double t) {
  return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
}
/// Midpoint of two points.
constexpr Point midpoint(Point a, Point b) { return {0.5 * (a.x + b.x), 0.5 * (a.y + b.y)}; }
/// True when both coordinates are finite.
inline bool is_finite(Point p) { return std::isfinite(p.x) && std::isfinite(p.y); }

/// The parameter t in [0, 1] of the point of the closed segment `a`–`b` nearest `q` (0 when
/// a == b): that point is a + t (b − a).
inline double segment_parameter(Point q, Point a, Point b) {
  const Vec2 d = b - a;
  const double len2 = dot(d, d);
  return len2 > 0 ? std::clamp(dot(q - a, d) / len2, 0.0, 1.0) : 0.0;
}

/// Squared distance from `q` to the closed segment `a`–`b`, for nearest searches.
inline double squared_distance_to_segment(Point q, Point a, Point b) {
  const Vec2 e = q - (a + segment_parameter(q, a, b) * (b - a));
  return dot(e, e);
}

/// Distance from `q` to the closed segment `a`–`b` (a point when a == b).
inline double distance_to_segment(Point q, Point a, Point b) {
  if (a == b) return distance(q, a);
  return distance(q, lerp(a, b, segment_parameter(q, a, b)));
}

/// Axis-aligned box; `empty()` until a point is added.
struct Box {
  double min_x = std::numeric_limits<double>::infinity();
  double min_y = std::numeric_limits<double>::infinity();
  double max_x = -std::numeric_limits<double>::infinity();
  double max_y = -std::numeric_limits<double>::infinity();

  constexpr bool empty() const { return min_x > max_x || min_y > max_y; }
  constexpr double width() const { return empty() ? 0 : max_x - min_x; }
  constexpr double height() const { return empty() ? 0 : max_y - min_y; }
  constexpr Point centre() const { return {0.5 * (min_x + max_x), 0.5 * (min_y + max_y)}; }
  constexpr void add(Point p) {
    min_x = std::min(min_x, p.x);
    min_y = std::min(min_y, p.y);
    max_x = std::max(max_x, p.x);
    max_y = std::max(max_y, p.y);
  }
  constexpr void add(const Box& b) {
    if (b.empty()) return;
    add(Point{b.min_x, b.min_y});
    add(Point{b.max_x, b.max_y});
  }
  constexpr bool contains(Point p) const {
    return p.x >= min_x && p.x <= max_x && p.y >= min_y && p.y <= max_y;
  }
  friend constexpr bool operator==(const Box&, const Box&) = default;
};

/// Affine map `p -> (a x + c y + e, b x + d y + f)`, SVG's `matrix(a b c d e f)`.
struct Affine {
  double a = 1, b = 0, c = 0, d = 1, e = 0, f = 0;

  static constexpr Affine translate(double tx, double ty) { return {1, 0, 0, 1, tx, ty}; }
  static constexpr Affine scale(double sx, double sy) { return {sx, 0, 0, sy, 0, 0}; }
  /// Rotation by `degrees` (positive turns +x towards +y).
  static Affine rotate(double degrees) {
    const double r = degrees * (3.14159265358979323846 / 180.0);
    const double cs = std::cos(r), sn = std::sin(r);
    return {cs, sn, -sn, cs, 0, 0};
  }
  static Affine skew_x(double degrees) {
    return {1, 0, std::tan(degrees * (3.14159265358979323846 / 180.0)), 1, 0, 0};
  }
  static Affine skew_y(double degrees) {
    return {1, std::tan(degrees * (3.14159265358979323846 / 180.0)), 0, 1, 0, 0};
  }

  constexpr Point apply(Point p) const { return {a * p.x + c * p.y + e, b * p.x + d * p.y + f}; }
  constexpr Vec2 apply(Vec2 v) const { return {a * v.x + c * v.y, b * v.x + d * v.y}; }
  constexpr double determinant() const { return a * d - b * c; }
  /// Largest singular value: the most any length can grow under this map.
  double max_scale() const {
    // sqrt of the largest eigenvalue of M^T M.
    const double p = a * a + b * b, q = a * c + b * d, r = c * c + d * d;
    const double mean = 0.5 * (p + r);
    const double dev = std::sqrt(0.25 * (p - r) * (p - r) + q * q);
    return std::sqrt(mean + dev);
  }
  bool is_finite() const {
    return std::isfinite(a) && std::isfinite(b) && std::isfinite(c) && std::isfinite(d) &&
           std::isfinite(e) && std::isfinite(f);
  }
  friend constexpr bool operator==(const Affine&, const Affine&) = default;
};

/// Composition: `(l * r).apply(p) == l.apply(r.apply(p))`.
constexpr Affine operator*(const Affine& l, const Affine& r) {
  return {l.a * r.a + l.c * r.b,       l.b * r.a + l.d * r.b,       l.a * r.c + l.c * r.d,
          l.b * r.c + l.d * r.d,       l.a * r.e + l.c * r.f + l.e, l.b * r.e + l.d * r.f + l.f};
}

}  // namespace kerf
