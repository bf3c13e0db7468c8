// SPDX-License-Identifier: GPL-3.0-or-later
// fit_rectangle against a dense scan of rotations on random point sets (the exact minimum can
// only be below every sampled value, and by no more than the extents can change between two
// samples), its witness rotation, and shapes with known answers; convex_hull against its
// definition (every point on the inner side of every hull edge, no collinear vertices).

#include <kerf/rectangle_fit.h>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using namespace kerf;

namespace {

// max(w/W, h/H) of all points at rotation θ.
double scale_at(const std::vector<Point>& pts, double th, double W, double H) {
  const Vec2 u{std::cos(th), std::sin(th)}, v{-u.y, u.x};
  double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
  for (const Point& p : pts) {
    const Vec2 q = p - Point{0, 0};
    u0 = std::min(u0, dot(q, u)), u1 = std::max(u1, dot(q, u)), v0 = std::min(v0, dot(q, v)), v1 = std::max(v1, dot(q, v));
  }
  return std::max((u1 - u0) / W, (v1 - v0) / H);
}

std::vector<Point> rect(double w, double h, double rot, Point at) {
  std::vector<Point> out;
  for (Point p : {Point{0, 0}, Point{w, 0}, Point{w, h}, Point{0, h}}) {
    const double c = std::cos(rot), s = std::sin(rot);
    out.push_back({at.x + c * p.x - s * p.y, at.y + s * p.x + c * p.y});
  }
  return out;
}

}  // namespace

TEST(RectangleFit, KnownAnswers) {
  // 100 x 50 in 80 x 80: best upright (1.25); any tilt makes the bounding box larger.
  auto f = fit_rectangle(convex_hull(rect(100, 50, 0, {0, 0})), 80, 80);
  EXPECT_NEAR(f.scale, 1.25, 1e-12);
  EXPECT_FALSE(f.fits());
  // 100 x 10 in 80 x 80 fits diagonally: at 45° both extents are 110 / √2.
  f = fit_rectangle(convex_hull(rect(100, 10, 0.3, {5, -7})), 80, 80);
  EXPECT_NEAR(f.scale, 110 / std::sqrt(2.0) / 80, 1e-12);
  EXPECT_TRUE(f.fits());
  // A rectangle drawn at 30° fits its own size exactly, at the rotation that undoes the tilt.
  f = fit_rectangle(convex_hull(rect(40, 20, std::numbers::pi / 6, {3, 4})), 40, 20);
  EXPECT_NEAR(f.scale, 1, 1e-12);
  EXPECT_NEAR(f.angle, std::numbers::pi / 6, 1e-9);
  // ... and the same rectangle turned a quarter in a 20 x 40 sheet.
  f = fit_rectangle(convex_hull(rect(40, 20, std::numbers::pi / 6, {3, 4})), 20, 40);
  EXPECT_NEAR(f.scale, 1, 1e-12);
  // A disk-like 720-gon of radius 10: 20 / 30 in a 30 x 50 sheet in any rotation.
  std::vector<Point> disk;
  for (int i = 0; i < 720; ++i) disk.push_back({10 * std::cos(i * std::numbers::pi / 360), 10 * std::sin(i * std::numbers::pi / 360)});
  EXPECT_NEAR(fit_rectangle(convex_hull(disk), 30, 50).scale, 20.0 / 30, 1e-4);
  // Degenerate shapes: a point fits anything; a segment of length 50 fits 40 x 40 diagonally.
  EXPECT_EQ(fit_rectangle(convex_hull({{1, 1}, {1, 1}}), 1, 1).scale, 0);
  f = fit_rectangle(convex_hull({{0, 0}, {30, 40}, {15, 20}}), 40, 40);
  EXPECT_NEAR(f.scale, 50 / std::sqrt(2.0) / 40, 1e-12);
}

TEST(RectangleFit, ConvexHullIsConvexAndContainsEveryPoint) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-10, 10);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Point> pts;
    const int n = 1 + trial % 40;
    for (int i = 0; i < n; ++i) {
      // On-grid values make collinear triples and repeated points common.
      Point p{uni(rng), uni(rng)};
      if (trial % 2) p = {std::round(p.x / 4) * 4, std::round(p.y / 4) * 4};
      pts.push_back(p);
    }
    const auto h = convex_hull(pts);
    ASSERT_FALSE(h.empty());
    if (h.size() < 3) continue;
    for (std::size_t i = 0; i < h.size(); ++i) {
      const Point a = h[i], b = h[(i + 1) % h.size()], c = h[(i + 2) % h.size()];
      EXPECT_GT(cross(b - a, c - b), 0) << "a collinear or reflex hull vertex";
      for (const Point& p : pts) EXPECT_GE(cross(b - a, p - a), 0) << "a point outside the hull";
    }
  }
}

TEST(RectangleFit, LeastScaleAgreesWithADenseScanOfRotations) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(0, 1);
  const int samples = 20000;
  for (int trial = 0; trial < 200; ++trial) {
    // Random blobs, thin slivers and a few large shapes, in random sheets.
    std::vector<Point> pts;
    const int n = 2 + trial % 30;
    const double sx = 1 + 99 * uni(rng), sy = sx * (trial % 5 == 0 ? 0.02 : 0.2 + uni(rng));
    const double rot = std::numbers::pi * uni(rng);
    for (int i = 0; i < n; ++i) {
      const double x = sx * uni(rng), y = sy * uni(rng);
      pts.push_back({x * std::cos(rot) - y * std::sin(rot) + 7, x * std::sin(rot) + y * std::cos(rot) - 3});
    }
    const double W = 1 + 99 * uni(rng), H = 1 + 99 * uni(rng);
    const auto hull = convex_hull(pts);
    const RectangleFit f = fit_rectangle(hull, W, H);
    // The witness attains the scale.
    EXPECT_NEAR(scale_at(pts, f.angle, W, H), f.scale, 1e-9 * (1 + f.scale));
    EXPECT_GE(f.angle, 0);
    EXPECT_LT(f.angle, std::numbers::pi);
    // Below every sampled rotation, and above the least sample minus what the extents can
    // change between two samples (each by at most 2 rho per radian).
    double rho = 0;
    for (const Point& p : pts) rho = std::max(rho, distance(p, pts[0]));
    double least = INFINITY;
    for (int s = 0; s < samples; ++s) {
      const double sc = scale_at(pts, std::numbers::pi * (s + 0.5) / samples, W, H);
      EXPECT_GE(sc, f.scale - 1e-9 * (1 + f.scale));
      least = std::min(least, sc);
    }
    const double between = 2 * rho * (0.5 * std::numbers::pi / samples) / std::min(W, H);
    EXPECT_LE(least - f.scale, between + 1e-12) << "trial " << trial;
  }
}

TEST(RectangleFit, QuickAnswersAgreeWithTheCalipers) {
  // fits_rectangle's bounds (axis-aligned box, area, extents against the diagonal) must give
  // fit_rectangle's answer, also on shapes scaled to fit exactly and a hair either side of it.
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> uni(0, 1);
  int accepted_by_box = 0, rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<Point> pts;
    const int n = 2 + trial % 25;
    const double sx = 1 + 49 * uni(rng), sy = sx * (trial % 4 == 0 ? 0.05 : uni(rng));
    const double rot = trial % 3 == 0 ? 0.0 : std::numbers::pi * uni(rng);
    for (int i = 0; i < n; ++i) {
      const double x = sx * uni(rng), y = sy * uni(rng);
      pts.push_back({x * std::cos(rot) - y * std::sin(rot) - 2, x * std::sin(rot) + y * std::cos(rot) + 9});
    }
    const auto hull = convex_hull(pts);
    double W = 1 + 49 * uni(rng), H = 1 + 49 * uni(rng);
    if (trial % 5 == 1) {  // at the boundary: the least scale's own sheet, nudged
      const double s = fit_rectangle(hull, W, H).scale * (1 + (static_cast<int>(trial % 3) - 1) * 1e-12);
      W *= s, H *= s;
    }
    if (!(W > 0 && H > 0)) continue;
    const bool exact = fit_rectangle(hull, W, H).fits();
    EXPECT_EQ(fits_rectangle(hull, W, H), exact) << "trial " << trial;
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (const Point& p : hull) x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    accepted_by_box += x1 - x0 <= W && y1 - y0 <= H;
    rejected += !exact;
  }
  // Both shortcuts were taken often enough to have been tested.
  EXPECT_GT(accepted_by_box, 300);
  EXPECT_GT(rejected, 300);
}
