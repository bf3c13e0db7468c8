// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/rectangle_fit.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace kerf {

std::vector<Point> convex_hull(std::vector<Point> p) {
  std::sort(p.begin(), p.end(), [](Point a, Point b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  p.erase(std::unique(p.begin(), p.end(), [](Point a, Point b) { return a.x == b.x && a.y == b.y; }), p.end());
  if (p.size() < 3) return p;
  std::vector<Point> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

RectangleFit fit_rectangle(std::span<const Point> hull, double W, double H) {
  RectangleFit best;
  const std::size_t k = hull.size();
  if (k < 2) return best;  // a point fits anything
  // Coordinates relative to the first vertex keep the dot products small.
  const Point o = hull[0];
  auto at = [&](std::size_t i) { return hull[i % k] - o; };
  // Support vertices change where u or v meets an edge's outward normal, i.e. at the normal
  // angles modulo π / 2 (w and h have period π; a breakpoint of v is one of u shifted by π/2).
  std::vector<double> cuts{0.0, std::numbers::pi};
  for (std::size_t i = 0; i < k; ++i) {
    const Vec2 d = at(i + 1) - at(i);
    double phi = std::atan2(-d.x, d.y);  // the direction of (d.y, -d.x), the outward normal
    phi = std::fmod(phi, 0.5 * std::numbers::pi);
    if (phi < 0) phi += 0.5 * std::numbers::pi;
    cuts.push_back(phi), cuts.push_back(phi + 0.5 * std::numbers::pi);
  }
  std::sort(cuts.begin(), cuts.end());
  // Four supports (max and min along u, max and min along v), each advancing counter-clockwise
  // as θ grows: along a convex polygon p·u is unimodal in the vertex order, so from the previous
  // interval's support the new one is reached by stepping while the next vertex is better.
  std::size_t s[4] = {0, 0, 0, 0};
  auto dir = [](int j, Vec2 u) {
    switch (j) {
      case 0: return u;
      case 1: return Vec2{-u.x, -u.y};
      case 2: return Vec2{-u.y, u.x};
      default: return Vec2{u.y, -u.x};
    }
  };
  bool first = true;
  best.scale = INFINITY;
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
    const double a = cuts[c], b = cuts[c + 1];
    if (!(b > a)) continue;
    const double m = 0.5 * (a + b);
    const Vec2 um{std::cos(m), std::sin(m)};
    for (int j = 0; j < 4; ++j) {
      const Vec2 u = dir(j, um);
      if (first) {
        for (std::size_t i = 1; i < k; ++i)
          if (dot(at(i), u) > dot(at(s[j]), u)) s[j] = i;
      } else {
        for (std::size_t steps = 0; steps < k && dot(at(s[j] + 1), u) > dot(at(s[j]), u); ++steps) s[j] = (s[j] + 1) % k;
      }
    }
    first = false;
    // On [a, b]: w(θ) = d · u(θ), h(θ) = e · v(θ) with fixed support differences d and e.
    const Vec2 d = at(s[0]) - at(s[1]), e = at(s[2]) - at(s[3]);
    auto scale_at = [&](double th) {
      const double cs = std::cos(th), sn = std::sin(th);
      const double w = d.x * cs + d.y * sn, h = -e.x * sn + e.y * cs;
      return std::max(w / W, h / H);
    };
    auto consider = [&](double th) {
      const double sc = scale_at(th);
      if (sc < best.scale) best.scale = sc, best.angle = th;
    };
    consider(a), consider(b);
    // w/W − h/H = A cos θ + B sin θ vanishes at θ = atan2(−A, B) (mod π).
    const double A = d.x / W - e.y / H, B = d.y / W + e.x / H;
    if (A != 0 || B != 0) {
      double th = std::atan2(-A, B);
      th = std::fmod(th, std::numbers::pi);
      if (th < 0) th += std::numbers::pi;
      if (th > a && th < b) consider(th);
    }
  }
  if (best.angle >= std::numbers::pi) best.angle -= std::numbers::pi;
  return best;
}

bool fits_rectangle(std::span<const Point> hull, double W, double H) {
  if (hull.size() < 2) return true;
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY, area2 = 0;
  double s0 = INFINITY, s1 = -INFINITY, d0 = INFINITY, d1 = -INFINITY;  // along (1, 1) and (1, -1)
  const Point o = hull[0];
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Vec2 p = hull[i] - o;
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    s0 = std::min(s0, p.x + p.y), s1 = std::max(s1, p.x + p.y), d0 = std::min(d0, p.x - p.y), d1 = std::max(d1, p.x - p.y);
    if (i + 1 < hull.size()) area2 += cross(p, hull[i + 1] - o);
  }
  // fit_rectangle's extents at θ = 0 are differences of these coordinates relative to the first
  // vertex (cos 0 = 1, sin 0 = 0), taken between supports no farther out than the extremes.
  if (x1 - x0 <= W && y1 - y0 <= H) return true;
  // A rectangle holding the hull has at least its area: the scale is at least the square root
  // of the area ratio, which the margin keeps clear of rounding.
  if (0.5 * area2 > W * H * (1 + 1e-6)) return false;
  // Nor when it is longer in some direction than the rectangle's diagonal.
  const double diag2 = (W * W + H * H) * (1 + 1e-6);
  const double ext2 = std::max({(x1 - x0) * (x1 - x0), (y1 - y0) * (y1 - y0), 0.5 * (s1 - s0) * (s1 - s0), 0.5 * (d1 - d0) * (d1 - d0)});
  if (ext2 > diag2) return false;
  return fit_rectangle(hull, W, H).fits();
}

}  // namespace kerf
