// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Exact predicates on integer grid points. Coordinates are below 2^41 in magnitude (2^40 for
// points, one more bit for doubled coordinates), so differences fit 2^42 and every product
// below fits a signed 128-bit integer with room to spare. Private to src/.

#include <cstdint>
#include <functional>

namespace kerf::detail {

__extension__ typedef __int128 i128;

struct IPoint {
  std::int64_t x = 0, y = 0;
  friend bool operator==(IPoint, IPoint) = default;
  friend bool operator<(IPoint a, IPoint b) { return a.x < b.x || (a.x == b.x && a.y < b.y); }
};

inline int sign(i128 v) { return (v > 0) - (v < 0); }

/// std::llround (halves away from zero) for finite |x| < 2^52, inline: the truncation is exact
/// there and so is the fraction x - trunc(x). Branch-free: the fraction of input coordinates
/// is as good as random, and two unpredictable branches per coordinate were a tenth of the
/// planar map's first step.
/// `fraction` receives x - trunc(x), in (-1, 1): |fraction| is 1/2 exactly at a halfway point.
inline std::int64_t round_to_int(double x, double& fraction) {
  const auto r = static_cast<std::int64_t>(x);
  fraction = x - static_cast<double>(r);
  return r + static_cast<std::int64_t>(fraction >= 0.5) - static_cast<std::int64_t>(fraction <= -0.5);
}
inline std::int64_t round_to_int(double x) {
  double fraction;
  return round_to_int(x, fraction);
}

/// Twice the signed area of triangle abc: > 0 when c is left of a->b.
inline i128 orient(IPoint a, IPoint b, IPoint c) {
  return static_cast<i128>(b.x - a.x) * (c.y - a.y) - static_cast<i128>(b.y - a.y) * (c.x - a.x);
}

inline i128 dot(IPoint a, IPoint b, IPoint c) {  // (b - a) . (c - a)
  return static_cast<i128>(b.x - a.x) * (c.x - a.x) + static_cast<i128>(b.y - a.y) * (c.y - a.y);
}

/// floor(a / b) for b > 0.
inline i128 floor_div(i128 a, i128 b) {
  i128 q = a / b;
  if ((a % b != 0) && (a < 0)) --q;
  return q;
}

/// True when segments ab and cd cross at a single point interior to both.
inline bool properly_cross(IPoint a, IPoint b, IPoint c, IPoint d) {
  const int o1 = sign(orient(a, b, c)), o2 = sign(orient(a, b, d));
  if (o1 == 0 || o2 == 0 || o1 == o2) return false;
  const int o3 = sign(orient(c, d, a)), o4 = sign(orient(c, d, b));
  return o3 != 0 && o4 != 0 && o3 != o4;
}

/// The grid point whose pixel [g - 1/2, g + 1/2)^2 contains the crossing of ab and cd
/// (precondition: they cross properly). Exact: the crossing is a + (b - a) tn / td with
/// |tn|, |td| < 2^84 and |b - a| < 2^42, so (b - a) tn fits in 2^126.
inline IPoint crossing_pixel(IPoint a, IPoint b, IPoint c, IPoint d) {
  const IPoint ab{b.x - a.x, b.y - a.y}, cd{d.x - c.x, d.y - c.y};
  i128 td = static_cast<i128>(ab.x) * cd.y - static_cast<i128>(ab.y) * cd.x;
  i128 tn = static_cast<i128>(c.x - a.x) * cd.y - static_cast<i128>(c.y - a.y) * cd.x;
  if (td < 0) td = -td, tn = -tn;
  // round(a + ab * tn / td) with ties up: floor((2 ab tn + td) / (2 td)).
  auto round_coord = [&](std::int64_t base, std::int64_t delta) {
    const i128 num = 2 * (static_cast<i128>(delta) * tn) + td;
    return base + static_cast<std::int64_t>(floor_div(num, 2 * td));
  };
  return {round_coord(a.x, ab.x), round_coord(a.y, ab.y)};
}

/// True when the closed segment ab meets the half-open pixel [g - 1/2, g + 1/2)^2 of grid point
/// g. Works in doubled coordinates (pixel sides are then odd, grid points even) and treats the
/// excluded top and right sides by symbolic perturbation: they are moved inwards by an
/// infinitesimal. Segment end points are grid points, so they never lie on a pixel side.
inline bool segment_meets_pixel(IPoint a, IPoint b, IPoint g) {
  const std::int64_t lox = 2 * g.x - 1, hix = 2 * g.x + 1, loy = 2 * g.y - 1, hiy = 2 * g.y + 1;
  const std::int64_t ax = 2 * a.x, ay = 2 * a.y, bx = 2 * b.x, by = 2 * b.y;
  // Axis tests: [min, max] against [lo, hi - eps].
  if (std::max(ax, bx) < lox || std::min(ax, bx) >= hix) return false;
  if (std::max(ay, by) < loy || std::min(ay, by) >= hiy) return false;
  // Segment-normal test: the four (perturbed) corners strictly on one side means no contact.
  // The corners' orientations are o(centre) +- dx +- dy, so |o(centre)| against |dx| + |dy|
  // decides unless a corner lies exactly on the line; only then are the perturbed corners
  // needed.
  const i128 dx = bx - ax, dy = by - ay;
  {
    const i128 oc = dx * (2 * g.y - ay) - dy * (2 * g.x - ax);
    const i128 reach = (dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy);
    if (oc > reach || oc < -reach) return false;
    if (oc != reach && oc != -reach) return true;
  }
  auto side = [&](std::int64_t cx, std::int64_t cy, int shift_x, int shift_y) {
    // orient(a, b, (cx - shift_x eps, cy - shift_y eps)) = o + eps (dy shift_x - dx shift_y)
    const i128 o = dx * (cy - ay) - dy * (cx - ax);
    if (o != 0) return sign(o);
    return sign(dy * shift_x - dx * shift_y);
  };
  const int s0 = side(lox, loy, 0, 0), s1 = side(hix, loy, 1, 0), s2 = side(lox, hiy, 0, 1),
            s3 = side(hix, hiy, 1, 1);
  if (s0 > 0 && s1 > 0 && s2 > 0 && s3 > 0) return false;
  if (s0 < 0 && s1 < 0 && s2 < 0 && s3 < 0) return false;
  return true;
}

/// True when the closed segment ab meets the closed square [g - h, g + h]^2 (h grid steps):
/// the boxes overlap and the segment's line does not have all four corners strictly on one side.
inline bool segment_meets_square(IPoint a, IPoint b, IPoint g, std::int64_t h) {
  if (std::max(a.x, b.x) < g.x - h || std::min(a.x, b.x) > g.x + h) return false;
  if (std::max(a.y, b.y) < g.y - h || std::min(a.y, b.y) > g.y + h) return false;
  // The corners' orientations are o(g) +- h dx +- h dy: all strictly on one side exactly when
  // |o(g)| > h (|dx| + |dy|).
  const i128 dx = b.x - a.x, dy = b.y - a.y;
  const i128 og = dx * (g.y - a.y) - dy * (g.x - a.x);
  const i128 reach = h * ((dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy));
  return og <= reach && og >= -reach;
}

}  // namespace kerf::detail

template <>
struct std::hash<kerf::detail::IPoint> {
  std::size_t operator()(kerf::detail::IPoint p) const noexcept {
    const auto h = static_cast<std::uint64_t>(p.x) * 0x9E3779B97F4A7C15ull ^
                   (static_cast<std::uint64_t>(p.y) + 0x632BE59BD9B4E019ull + (static_cast<std::uint64_t>(p.x) << 6));
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};
