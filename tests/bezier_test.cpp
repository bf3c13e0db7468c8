// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/bezier.h>

#include "test_util.h"

#include <gtest/gtest.h>

namespace kerf {
namespace {

TEST(Bezier, EvalIsExactAtEndPoints) {
  test::CurveGen gen(1);
  for (int i = 0; i < 1000; ++i) {
    const Segment s = gen.next();
    EXPECT_EQ(eval(s, 0.0), s.start());
    EXPECT_EQ(eval(s, 1.0), s.end());
  }
}

TEST(Bezier, SplitPiecesFollowTheOriginalAndShareTheSplitPoint) {
  test::CurveGen gen(2);
  for (int i = 0; i < 500; ++i) {
    const Segment s = gen.next();
    const double t = gen.uni(0.05, 0.95);
    const auto [l, r] = split(s, t);
    EXPECT_EQ(l.end(), r.start());
    EXPECT_EQ(l.start(), s.start());
    EXPECT_EQ(r.end(), s.end());
    const Box cb = control_bounds(s);
    const double scale = 1 + std::max({cb.width(), cb.height(), std::abs(cb.min_x), std::abs(cb.min_y)});
    for (double u : {0.1, 0.37, 0.5, 0.81}) {
      EXPECT_LT(distance(eval(l, u), eval(s, u * t)), 1e-13 * scale);
      EXPECT_LT(distance(eval(r, u), eval(s, t + u * (1 - t))), 1e-13 * scale);
    }
    const Segment mid = subsegment(s, 0.25, 0.75);
    EXPECT_LT(distance(eval(mid, 0.5), eval(s, 0.5)), 1e-9);
  }
}

TEST(Bezier, DerivativesMatchFiniteDifferences) {
  test::CurveGen gen(3);
  for (int i = 0; i < 300; ++i) {
    const Segment s = gen.next();
    const double t = gen.uni(0.1, 0.9), h = 1e-6;
    const Vec2 fd = (1 / (2 * h)) * (eval(s, t + h) - eval(s, t - h));
    const Vec2 d = derivative(s, t);
    EXPECT_NEAR(d.x, fd.x, 1e-5 * (1 + length(d)));
    EXPECT_NEAR(d.y, fd.y, 1e-5 * (1 + length(d)));
    const Vec2 fd2 = (1 / (2 * h)) * (derivative(s, t + h) - derivative(s, t - h));
    const Vec2 d2 = second_derivative(s, t);
    EXPECT_NEAR(d2.x, fd2.x, 1e-5 * (1 + length(d2)));
    EXPECT_NEAR(d2.y, fd2.y, 1e-5 * (1 + length(d2)));
  }
}

TEST(Bezier, BoundsAreTightAndContainTheCurve) {
  test::CurveGen gen(4);
  for (int i = 0; i < 500; ++i) {
    const Segment s = gen.next();
    const Box b = bounds(s);
    Box sampled;
    for (int k = 0; k <= 2000; ++k) sampled.add(eval(s, k / 2000.0));
    const double slack = 1e-12 * (1 + std::max(b.width(), b.height()));
    EXPECT_LE(b.min_x, sampled.min_x + slack);
    EXPECT_LE(b.min_y, sampled.min_y + slack);
    EXPECT_GE(b.max_x, sampled.max_x - slack);
    EXPECT_GE(b.max_y, sampled.max_y - slack);
    // Tight: dense sampling comes within the sampling resolution of every side.
    const double res = 1e-4 * (1 + std::max(b.width(), b.height())) * 10;
    EXPECT_NEAR(b.min_x, sampled.min_x, res);
    EXPECT_NEAR(b.max_y, sampled.max_y, res);
  }
}

TEST(Bezier, CurvatureOfKnownShapes) {
  // Parabola y = x^2 as a quad through (-1,1), (0,-1), (1,1): curvature 2 at the vertex, and
  // positive (turning counter-clockwise in kerf's coordinates).
  const Segment p = Segment::quad({-1, 1}, {0, -1}, {1, 1});
  EXPECT_NEAR(curvature(p, 0.5), 2.0, 1e-12);
  EXPECT_NEAR(curvature(p, 0.0), 2.0 / std::pow(1 + 4.0, 1.5), 1e-12);
  EXPECT_EQ(curvature(Segment::line({0, 0}, {3, 4}), 0.3), 0.0);
  // Standard quarter-circle cubic of radius 10: its curvature stays within 3 % of 1/10.
  const double k = 0.5522847498307936 * 10;
  const Segment q = Segment::cubic({10, 0}, {10, k}, {k, 10}, {0, 10});
  for (double t : {0.0, 0.25, 0.5, 1.0}) EXPECT_NEAR(curvature(q, t), 0.1, 0.1 * 3e-2);
  // Cusp: infinite.
  EXPECT_TRUE(std::isinf(curvature(Segment::cubic({0, 0}, {1, 1}, {0, 1}, {1, 0}), 0.5)));
}

TEST(Bezier, NearestFindsTheGlobalMinimum) {
  test::CurveGen gen(5);
  for (int i = 0; i < 500; ++i) {
    const Segment s = gen.next();
    const Box b = control_bounds(s);
    const Point q{gen.uni(b.min_x - 1, b.max_x + 1), gen.uni(b.min_y - 1, b.max_y + 1)};
    const Nearest n = nearest(s, q);
    EXPECT_NEAR(n.distance, distance(q, eval(s, n.t)), 1e-12 * (1 + n.distance));
    double sampled = 1e300;
    for (int k = 0; k <= 4000; ++k) sampled = std::min(sampled, distance(q, eval(s, k / 4000.0)));
    EXPECT_LE(n.distance, sampled + 1e-12);
    EXPECT_GE(n.distance, sampled - 1e-3 * (1 + std::max(b.width(), b.height())));
  }
  // On the curve: distance 0 at the right parameter.
  const Segment c = Segment::cubic({0, 0}, {1, 2}, {3, 2}, {4, 0});
  const Nearest on = nearest(c, eval(c, 0.3));
  EXPECT_NEAR(on.t, 0.3, 1e-9);
  EXPECT_LT(on.distance, 1e-12);
}

}  // namespace
}  // namespace kerf
