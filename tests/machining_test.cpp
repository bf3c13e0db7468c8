// SPDX-License-Identifier: GPL-3.0-or-later
// Machinability checks: hand cases with known answers, attribution to art curves, compensation.
#include <kerf/fabricate.h>
#include <kerf/machining.h>
#include <kerf/morphology.h>

#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <random>

namespace kerf {
namespace {

constexpr double kBit = 3.175, kR = kBit / 2;

FabResult fab(const std::string& body, double fit = 0, double size = 100) {
  const std::string s = std::to_string(size);
  FabOptions o;
  o.snap.gap_mm = 0;
  o.fit = fit > 0;
  o.offset.fit_mm = fit > 0 ? fit : 0.1;
  auto r = fabricate("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + s + "mm\" height=\"" + s + "mm\" viewBox=\"0 0 " + s + " " + s +
                         "\" fill=\"none\" stroke=\"black\">" + body + "</svg>",
                     o);
  EXPECT_TRUE(r) << (r ? "" : r.error().describe());
  if (!r) return FabResult{};
  // Without a fit the machine cuts the pieces themselves: those are the cuts to check.
  if (!o.fit) r->cuts = outline_cuts(r->pieces);
  return std::move(r).value();
}

MachiningReport check(const FabResult& f, double bit = kBit, CheckOptions o = {}, Stock stock = {}) {
  auto r = check_machinability(f.art, f.pieces, f.cuts, Tool{bit}, stock, o);
  EXPECT_TRUE(r) << (r ? "" : r.error().describe());
  return r ? std::move(r).value() : MachiningReport{};
}

std::vector<MachiningIssue> of_kind(const MachiningReport& rep, const std::string& kind) {
  std::vector<MachiningIssue> v;
  for (const auto& i : rep.issues)
    if (i.kind == kind) v.push_back(i);
  return v;
}

// The distance between two sets of interior-disjoint regions: the least from a vertex of one to
// the boundary of the other, both ways.
double regions_apart(const std::vector<Region>& a, const std::vector<Region>& b) {
  double d = INFINITY;
  auto vertices_to = [&](const std::vector<Region>& from, const std::vector<Region>& to) {
    for (const Region& r : from) {
      std::vector<Point> pts = r.outer;
      for (const auto& h : r.holes) pts.insert(pts.end(), h.begin(), h.end());
      for (const Point& p : pts)
        for (const Region& t : to) d = std::min(d, distance_to_boundary(t, p));
    }
  };
  vertices_to(a, b);
  vertices_to(b, a);
  return d;
}

// The segment of an art curve at normalised parameter t and the local parameter on it; at a
// joint between two segments the later one, or with `end_of_previous` the earlier one's end.
std::pair<std::size_t, double> curve_at(const ArtCurve& curve, double t, bool end_of_previous = false) {
  const auto K = static_cast<double>(curve.segments.size());
  const double x = std::clamp(t * K, 0.0, K);
  auto k = static_cast<std::size_t>(std::min(std::floor(x), K - 1));
  if (end_of_previous && k > 0 && x == static_cast<double>(k)) --k;
  return {k, x - static_cast<double>(k)};
}

const char* kL = R"~(<path id="L" d="M0 0 H20 V10 H10 V20 H0 Z"/>)~";

TEST(Machining, LCornerDepthLocationAndCurve) {
  const FabResult f = fab(kL);
  ASSERT_EQ(f.pieces.size(), 1u);
  const auto rep = check(f);
  const auto u = of_kind(rep, "unreachable");
  ASSERT_EQ(u.size(), 1u);
  EXPECT_EQ(u[0].severity, "error");
  EXPECT_NEAR(u[0].measured, kR * (std::sqrt(2.0) - 1), 0.01);  // r (√2 − 1) at a right angle
  EXPECT_NEAR(u[0].at.x, 10, 0.01);
  EXPECT_NEAR(u[0].at.y, 10, 0.01);
  // The corner is the vertex between segments 2 and 3 of the six-segment curve: t = 1/2; the
  // fillet's tangent points are r from the corner along each 10 mm edge.
  ASSERT_EQ(u[0].curves.size(), 1u);
  EXPECT_EQ(f.art.curves[u[0].curves[0].curve].id, "L#0");
  const double reach = kR / 10 / 6;
  EXPECT_LT(u[0].curves[0].t0, 0.5);
  EXPECT_GT(u[0].curves[0].t1, 0.5);
  EXPECT_GT(u[0].curves[0].t0, 0.5 - reach - 0.002);
  EXPECT_LT(u[0].curves[0].t1, 0.5 + reach + 0.002);
  // Convex corners are always reachable; straight art has no curvature finding.
  EXPECT_TRUE(of_kind(rep, "concave-curvature").empty());
  // A bit small enough leaves less than the deviation limit: nothing to report.
  const auto fine = check(f, 0.1);
  EXPECT_TRUE(of_kind(fine, "unreachable").empty());
}

// The same L drawn from its inner corner: the corner is the closed curve's seam, so the finding's
// curve span wraps through it (t0 > t1) and stays near the corner instead of naming the whole
// curve (it did, before spans on a run around a whole ring took the largest gap into account).
TEST(Machining, FindingAtTheSeamOfAClosedCurveWraps) {
  const FabResult f = fab(R"~(<path id="L" d="M10 10 V20 H0 V0 H20 V10 Z"/>)~");
  ASSERT_EQ(f.pieces.size(), 1u);
  const auto u = of_kind(check(f), "unreachable");
  ASSERT_EQ(u.size(), 1u);
  ASSERT_EQ(u[0].curves.size(), 1u);
  const CurveSpan& c = u[0].curves[0];
  const double reach = kR / 10 / 6;  // as above; the corner is at t = 0 = 1
  EXPECT_GT(c.t0, c.t1);
  EXPECT_GT(c.t0, 1 - reach - 0.002);
  EXPECT_LT(c.t1, reach + 0.002);
}

// A concave arc with the closed curve's seam in its middle is one stretch: one finding whose span
// wraps, with the arc's radius (two findings at the seam until 2026-12-25).
TEST(Machining, ConcaveSpanAcrossTheSeamWraps) {
  // The circle through (0, 0), (10, 6), (20, 0): centre (10, -16/3), radius 34/3, bowing into the square.
  const FabResult f = fab(R"~(<path id="bow" d="M10 6 A11.33333 11.33333 0 0 0 20 0 V20 H0 V0 A11.33333 11.33333 0 0 0 10 6 Z"/>)~");
  ASSERT_EQ(f.pieces.size(), 1u);
  const auto cc = of_kind(check(f, 30.0), "concave-curvature");
  ASSERT_EQ(cc.size(), 1u);
  ASSERT_EQ(cc[0].curves.size(), 1u);
  const CurveSpan& c = cc[0].curves[0];
  EXPECT_GT(c.t0, c.t1);  // across t = 0 = 1, at (10, 6)
  EXPECT_NEAR(cc[0].measured, 34.0 / 3, 0.01);
  EXPECT_NEAR(distance(cc[0].at, Point{10, -16.0 / 3}), 34.0 / 3, 0.01);
  // Each end of the span is an end of the arc: (20, 0) and (0, 0).
  const ArtCurve& curve = f.art.curves[c.curve];
  auto point = [&](double t) {
    const auto [k, u] = curve_at(curve, t);
    return eval(curve.segments[k], u);
  };
  EXPECT_NEAR(distance(point(c.t1), Point{20, 0}), 0, 1e-6);
  EXPECT_NEAR(distance(point(c.t0), Point{0, 0}), 0, 1e-6);
}

// A straight cubic drawn with its control points on its ends ("C a a b b", openmoji's habit)
// does not bend: no concave span on it. Its speed vanishes at both ends and its power-form
// curvature is rounding; it was reported as a bend of radius 0 at its end, and in another
// drawing as one of infinite radius (until 2026-12-25).
TEST(Machining, StraightCubicWithControlPointsOnItsEndsIsNoBend) {
  const FabResult f = fab(
      R"~(<path d="M32.5713,17.1167 c1.9902,0.8755,4.7285,1.1484,6.5957,0.085v-3.6973l-3.4522-4.0855l-3.1435,3.9883 C32.5713,13.4072,32.5713,17.1167,32.5713,17.1167z"/>)~");
  ASSERT_EQ(f.pieces.size(), 1u);
  ASSERT_EQ(f.art.curves.size(), 1u);
  ASSERT_EQ(f.art.curves[0].segments.size(), 5u);  // the straight cubic is the last, t in [0.8, 1]
  for (const auto& i : of_kind(check(f, 1.0), "concave-curvature")) {
    EXPECT_TRUE(std::isfinite(i.measured) && i.measured < i.limit);
    const CurveSpan& c = i.curves[0];
    EXPECT_LT(std::max(c.t0, c.t1), 0.8 + 1e-12) << c.t0 << " " << c.t1;
  }
}

TEST(Machining, LCornerWithFitOffsetIsFoundOnTheCut) {
  const FabResult f = fab(kL, 0.1);
  ASSERT_EQ(f.cuts.size(), 1u);
  const auto u = of_kind(check(f), "unreachable");
  ASSERT_EQ(u.size(), 1u);
  EXPECT_NEAR(u[0].measured, kR * (std::sqrt(2.0) - 1), 0.01);
  // The cut's concave corner is δ inside the piece along the bisector... of a reflex corner:
  // for the L the cut corner sits at (10.1, 10.1)... outward, i.e. (10 - 0.1, 10 - 0.1).
  EXPECT_NEAR(distance(u[0].at, Point{10, 10}), 0.1 * std::sqrt(2.0), 0.01);
}

TEST(Machining, SlotNarrowerThanTheBit) {
  const FabResult f = fab(R"~(<path id="slotted" d="M0 0 H14 V10 H16 V0 H30 V20 H0 Z"/>)~");
  ASSERT_EQ(f.pieces.size(), 1u);
  const auto u = of_kind(check(f), "unreachable");
  ASSERT_EQ(u.size(), 1u);
  EXPECT_NEAR(u[0].width, 2.0, 0.01);  // the drawn slot width
  EXPECT_GT(u[0].measured, 9.0);       // the slot stays full almost to its mouth
  EXPECT_GE(u[0].at.x, 14 - 0.01);
  EXPECT_LE(u[0].at.x, 16 + 0.01);
  // The slot's three walls are curve segments 1, 2, 3 of 8: t in [1/8, 4/8].
  ASSERT_EQ(u[0].curves.size(), 1u);
  EXPECT_NEAR(u[0].curves[0].t0, 1.0 / 8, 0.01);
  EXPECT_NEAR(u[0].curves[0].t1, 4.0 / 8, 0.01);
  // A 1 mm bit clears the slot; only its two bottom corners remain, each r (√2 − 1) deep.
  const auto small = of_kind(check(f, 1.0), "unreachable");
  ASSERT_EQ(small.size(), 2u);
  for (const auto& i : small) {
    EXPECT_NEAR(i.measured, 0.5 * (std::sqrt(2.0) - 1), 0.01);
    EXPECT_NEAR(i.at.y, 10, 0.01);
  }
}

// A gap 1 mm wide and 5 mm long through the side of a square ring, open at both ends: the bit
// enters 0.08 mm at either end, so the gap is deepest halfway, on its straight walls, between
// the cut's corners (which are all shallow). Only boundary samples find that depth.
TEST(Machining, ChannelOpenAtBothEndsIsDeepestHalfway) {
  const FabResult f = fab(R"~(<path id="ring" d="M0 0 H20 V20 H0 V10.5 H5 V15 H15 V5 H5 V9.5 H0 Z"/>)~");
  ASSERT_EQ(f.pieces.size(), 1u);
  const auto u = of_kind(check(f), "unreachable");
  // The gap and the four inner corners of the ring (r (√2 − 1) deep each).
  ASSERT_EQ(u.size(), 5u);
  int gaps = 0;
  for (const auto& i : u) {
    if (std::abs(i.at.y - 10) > 1) {  // an inner corner, at (5 or 15, 5 or 15)
      EXPECT_NEAR(std::abs(i.at.x - 10), 5, 0.01);
      EXPECT_NEAR(i.measured, kR * (std::sqrt(2.0) - 1), 0.01);
      continue;
    }
    ++gaps;
    // Halfway along a wall: to the bit at either end, centred sqrt(r² − 0.25) outside the gap.
    const double centre = std::sqrt(kR * kR - 0.25);
    EXPECT_NEAR(i.measured, std::hypot(2.5 + centre, 0.5) - kR, 0.01);
    EXPECT_NEAR(i.at.x, 2.5, 0.03);
    EXPECT_NEAR(std::abs(i.at.y - 10), 0.5, 0.01);
    EXPECT_NEAR(i.width, 1.0, 0.01);
    // Both walls, each a stretch of its own (segments 4 and 10 of 12): the boundary between
    // them runs around the hole or the outside, not along the finding.
    ASSERT_EQ(i.curves.size(), 2u);
    for (const CurveSpan& c : i.curves) EXPECT_EQ(f.art.curves[c.curve].id, "ring#0");
    EXPECT_GE(i.curves[0].t0, 4 / 12.0 - 1e-3);
    EXPECT_LE(i.curves[0].t1, 5 / 12.0 + 1e-3);
    EXPECT_GE(i.curves[1].t0, 10 / 12.0 - 1e-3);
    EXPECT_LE(i.curves[1].t1, 11 / 12.0 + 1e-3);
  }
  EXPECT_EQ(gaps, 1);
}

TEST(Machining, SmallRoundHoleIsUnreachableAndTooCurved) {
  const FabResult f = fab(R"~(<rect id="plate" x="0" y="0" width="20" height="20"/><circle id="hole" cx="10" cy="10" r="1"/>)~");
  ASSERT_EQ(f.pieces.size(), 2u);  // the plate with its hole, and the disk
  const auto rep = check(f);
  const auto u = of_kind(rep, "unreachable");
  ASSERT_EQ(u.size(), 1u);
  EXPECT_NEAR(u[0].width, 2.0, 0.01);
  ASSERT_FALSE(u[0].curves.empty());
  bool hole_blamed = false;
  for (const auto& c : u[0].curves) hole_blamed |= f.art.curves[c.curve].id == "hole#0";
  EXPECT_TRUE(hole_blamed);
  // Concave curvature: the hole's whole circle, radius 1 < r, on the plate's side only.
  const auto cc = of_kind(rep, "concave-curvature");
  ASSERT_FALSE(cc.empty());
  double covered = 0;
  for (const auto& i : cc) {
    EXPECT_EQ(f.art.curves[i.curves[0].curve].id, "hole#0");
    EXPECT_NEAR(i.measured, 1.0, 0.005);
    EXPECT_EQ(i.limit, kR);
    EXPECT_NEAR(distance(i.at, Point{10, 10}), 1.0, 1e-3);
    covered += i.curves[0].t1 - i.curves[0].t0;
    const auto& plate = f.pieces[0].holes.empty() ? f.pieces[1] : f.pieces[0];
    EXPECT_EQ(i.piece, plate.id);
  }
  EXPECT_NEAR(covered, 1.0, 1e-6);
  // A hole wider than the bit is neither.
  const auto big = check(fab(R"~(<rect x="0" y="0" width="20" height="20"/><circle cx="10" cy="10" r="5"/>)~"));
  EXPECT_TRUE(of_kind(big, "unreachable").empty());
  EXPECT_TRUE(of_kind(big, "concave-curvature").empty());
}

// The reported radius is the least along its span: never above the radius sampled anywhere in
// it, finite, below the limit, at a point of the span. Random closed cubic and quadratic curves,
// a third of them with a control point on its end point, where the radius tends to 0 (one such
// bend alone: reported 0.81 mm until 2026-12-25; a rounding-negative squared speed made others
// infinite, at the curve's start).
TEST(Machining, ConcaveRadiusIsTheLeastAlongItsSpan) {
  std::mt19937 rng(20261225);
  std::uniform_real_distribution<double> coord(0, 40);
  auto pt = [&] { return std::to_string(coord(rng)) + " " + std::to_string(coord(rng)) + " "; };
  std::size_t spans = 0, degenerate = 0;
  for (int doc = 0; doc < 8; ++doc) {
    std::string body;
    for (int k = 0; k < 6; ++k) {
      const std::string p0 = pt();
      std::string d = "M" + p0;
      std::string last = p0;
      for (int seg = 0; seg < 3; ++seg) {
        const int kind = static_cast<int>(rng() % 6);
        const std::string p3 = pt();
        auto add = [&](std::initializer_list<std::string> parts) {
          for (const std::string& part : parts) d += part;
        };
        if (kind == 0) add({"Q", pt(), p3});
        else if (kind == 1) add({"C", last, pt(), p3}), ++degenerate;  // first control point on the start
        else if (kind == 2) add({"C", pt(), p3, p3}), ++degenerate;    // second on the end
        else add({"C", pt(), pt(), p3});
        last = p3;
      }
      body += "<path d=\"" + d + "Z\"/>";
    }
    const FabResult f = fab(body, 0, 40);
    const auto rep = check(f, 6.0);  // r = 3: many spans
    for (const auto& i : of_kind(rep, "concave-curvature")) {
      ++spans;
      ASSERT_EQ(i.curves.size(), 1u);
      const ArtCurve& curve = f.art.curves[i.curves[0].curve];
      EXPECT_TRUE(std::isfinite(i.measured) && i.measured >= 0 && i.measured < i.limit) << i.measured;
      double least = INFINITY, near = INFINITY, spacing = 0;
      Point prev{};
      const double t0 = i.curves[0].t0, t1 = i.curves[0].t1;
      const double length = t1 >= t0 ? t1 - t0 : t1 + 1 - t0;  // a span across a closed curve's seam wraps
      for (int n = 0; n <= 2000; ++n) {
        double t = t0 + length * n / 2000.0;
        if (t > 1) t -= 1;
        // Past its start, a span on a segment's end is that segment's, not the next one's start.
        const auto [k, u] = curve_at(curve, t, n > 0);
        const Segment& s = curve.segments[k];
        if (const double kappa = std::abs(curvature(s, u)); kappa > 0) least = std::min(least, std::isinf(kappa) ? 0.0 : 1 / kappa);
        const Point q = eval(s, u);
        near = std::min(near, distance(q, i.at));
        if (n > 0) spacing = std::max(spacing, distance(q, prev));
        prev = q;
      }
      EXPECT_LE(i.measured, least * (1 + 1e-9) + 1e-9) << curve.id << " [" << t0 << ", " << t1 << "]";
      EXPECT_LE(near, spacing + 1e-9) << curve.id;  // on the span
    }
  }
  EXPECT_GT(spans, 50u);
  EXPECT_GT(degenerate, 20u);
}

TEST(Machining, ThinSliverIsFragileSquareIsNot) {
  CheckOptions o;
  o.min_feature_mm = 1.0;
  const FabResult f = fab(R"~(<rect id="sliver" x="0" y="0" width="10" height="0.5"/><rect id="block" x="0" y="10" width="10" height="10"/>)~");
  ASSERT_EQ(f.pieces.size(), 2u);
  const auto fr = of_kind(check(f, kBit, o), "fragile");
  ASSERT_EQ(fr.size(), 1u);
  EXPECT_NEAR(fr[0].measured, 0.5, 0.01);
  EXPECT_NEAR(fr[0].at.y, 0.25, 0.01);
  ASSERT_EQ(fr[0].curves.size(), 1u);
  EXPECT_EQ(f.art.curves[fr[0].curves[0].curve].id, "sliver#0");
  // A thin tail on a block: located in the tail, attributed to the curve.
  const FabResult g = fab(R"~(<path id="flag" d="M0 0 H10 V4.75 H16 V5.25 H10 V10 H0 Z"/>)~");
  const auto tail = of_kind(check(g, kBit, o), "fragile");
  ASSERT_EQ(tail.size(), 1u);
  EXPECT_NEAR(tail[0].measured, 0.5, 0.01);
  EXPECT_GT(tail[0].at.x, 10);
  EXPECT_NEAR(tail[0].at.y, 5, 0.01);
}

// Two 10 x 10 blocks joined by a neck `len` long and `w` wide along y = 5, turned by `angle` and
// moved by (tx, ty): one closed path "pair" of 12 lines (the neck's sides are lines 2 and 8).
std::string blocks_joined_by_a_neck(double w, double len, double angle = 0, double tx = 0, double ty = 0) {
  const double c = std::cos(angle), s = std::sin(angle);
  const Point pts[] = {{0, 0}, {10, 0}, {10, 5 - w / 2}, {10 + len, 5 - w / 2}, {10 + len, 0}, {20 + len, 0},
                       {20 + len, 10}, {10 + len, 10}, {10 + len, 5 + w / 2}, {10, 5 + w / 2}, {10, 10}, {0, 10}};
  std::string d = "M";
  char buf[64];
  for (const Point& p : pts) {
    std::snprintf(buf, sizeof buf, " %.12f %.12f", c * p.x - s * p.y + tx, s * p.x + c * p.y + ty);
    d += buf;
  }
  return "<path id=\"pair\" d=\"" + d + " Z\"/>";
}

// Two blocks joined by a neck 2 mm long: 0.2 mm wide, and two grid steps wide (the width two
// outlines meant to meet get from rounded coordinates). Either way the piece comes apart there
// and the neck is one fragile finding, on it and on its two sides' stretches of the curve; the
// hairline lies within the band the fragile regions leave along the boundary and was missed.
TEST(Machining, NeckJoiningTwoBlocksIsFragileHoweverThin) {
  CheckOptions o;
  o.min_feature_mm = 1.0;
  for (const double half : {0.1, 0.0000005}) {
    SCOPED_TRACE(half);
    const FabResult f = fab(blocks_joined_by_a_neck(2 * half, 2));
    ASSERT_EQ(f.pieces.size(), 1u);
    const MachiningReport rep = check(f, 0.5, o);
    const auto fr = of_kind(rep, "fragile");
    ASSERT_EQ(fr.size(), 1u);
    EXPECT_GT(fr[0].at.x, 10);
    EXPECT_LT(fr[0].at.x, 12);
    EXPECT_NEAR(fr[0].at.y, 5, 0.01 + half);
    EXPECT_LE(fr[0].width, 2 * half + 0.01);
    EXPECT_EQ(fr[0].limit, 1.0);
    ASSERT_FALSE(fr[0].curves.empty());
    bool top = false, bottom = false;  // the neck's sides: segments 2 (y = lo) and 8 (y = hi) of 12
    for (const CurveSpan& c : fr[0].curves) {
      EXPECT_EQ(f.art.curves[c.curve].id, "pair#0");
      const bool on2 = c.t0 >= 2 / 12.0 - 1e-3 && c.t1 <= 3 / 12.0 + 1e-3, on8 = c.t0 >= 8 / 12.0 - 1e-3 && c.t1 <= 9 / 12.0 + 1e-3;
      EXPECT_TRUE(on2 || on8) << c.t0 << " " << c.t1;
      top |= on2, bottom |= on8;
    }
    EXPECT_TRUE(top && bottom);
    ASSERT_EQ(fr[0].region.size(), 1u);
    EXPECT_TRUE(contains(fr[0].region[0], fr[0].at) || distance_to_boundary(fr[0].region[0], fr[0].at) < 1e-6);
  }
}

// The same pair of blocks turned, moved, with necks from 5 nm to 0.4 mm wide (log-uniform:
// half of them inside the band, half the regular fragile regions' business) and 0.5–3 mm
// long: always one fragile finding, on the neck, naming the curve.
TEST(Machining, NecksOfEveryWidthAndDirectionAreOneFindingOnTheNeck) {
  std::mt19937 rng(20261224);
  std::uniform_real_distribution<double> u(0, 1);
  CheckOptions o;
  o.min_feature_mm = 1.0;
  int hairlines = 0;
  for (int k = 0; k < 48; ++k) {
    const double w = 5e-6 * std::pow(0.4 / 5e-6, u(rng)), len = 0.5 + 2.5 * u(rng), a = 6.283185307179586 * u(rng);
    const double tx = 100 * u(rng) - 50, ty = 100 * u(rng) - 50, c = std::cos(a), s = std::sin(a);
    auto at = [&](double x, double y) { return Point{c * x - s * y + tx, s * x + c * y + ty}; };
    const std::string path = blocks_joined_by_a_neck(w, len, a, tx, ty);
    SCOPED_TRACE(path);
    const FabResult f = fab(path, 0, 200);
    ASSERT_EQ(f.pieces.size(), 1u);
    const auto fr = of_kind(check(f, 0.5, o), "fragile");
    ASSERT_EQ(fr.size(), 1u) << "width " << w;
    EXPECT_LT(distance_to_segment(fr[0].at, at(10, 5), at(10 + len, 5)), w / 2 + 0.01) << "width " << w;
    EXPECT_LT(fr[0].width, std::max(2.1 * w, w + 0.01));
    ASSERT_FALSE(fr[0].curves.empty());
    for (const CurveSpan& cs : fr[0].curves) EXPECT_EQ(f.art.curves[cs.curve].id, "pair#0");
    hairlines += fr[0].width < 0.005;
  }
  EXPECT_GE(hairlines, 12);  // the sub-band necks were among them
}

// An hourglass: a bar 8 × 2 mm pinched by two V notches to a waist g wide, with a minimum
// feature of 0.8 mm. Its erosion by 0.4 comes apart at the waist; what the opening loses there
// are wedges beside the notches' tips, touching both halves (a bridge), a few micrometres
// across, whose own width (0.004 mm until 2026-12-25) is not the waist's. The finding's width
// is the bottleneck between the two halves, within twice the arc tolerance.
TEST(Machining, BridgeIsAsWideAsItsWaist) {
  CheckOptions o;
  o.min_feature_mm = 0.8;
  for (const double g : {0.6, 0.3}) {
    SCOPED_TRACE(g);
    const double lo = 1 - g / 2, hi = 1 + g / 2;
    char d[256];
    std::snprintf(d, sizeof d, "<path d=\"M0 0 L3.5 0 L4 %.6f L4.5 0 L8 0 L8 2 L4.5 2 L4 %.6f L3.5 2 L0 2 Z\"/>", lo, hi);
    const FabResult f = fab(d);
    ASSERT_EQ(f.pieces.size(), 1u);
    const auto fr = of_kind(check(f, 0.5, o), "fragile");
    ASSERT_FALSE(fr.empty());
    for (const auto& i : fr) {
      EXPECT_NEAR(i.width, g, 2 * o.arc_tolerance_mm + 1e-6) << i.at.x << ", " << i.at.y;
      EXPECT_LT(distance(i.at, {4, 1}), 0.5) << i.at.x << ", " << i.at.y;
    }
  }
}

// A waist just under the minimum feature is a break of the erosion whose lost parts (wedges
// beside the notches' tips) are thinner than the band along the boundary: until 2026-12-25 an
// hourglass with a 0.78 mm waist and a 0.8 mm minimum feature got no finding, and whether such
// a waist was found depended on the placement (openclipart Twitter_Penwin). Every waist under
// the minimum feature, steep (V notches) or gentle (circular walls), in four turns, is one
// finding: a steep waist's at the waist, as wide as the waist within twice the arc tolerance
// (the bisection's stated accuracy); waists over it are none.
TEST(Machining, EveryWaistUnderTheMinimumFeatureIsFound) {
  CheckOptions o;
  o.min_feature_mm = 0.8;
  for (const double turn : {0.0, 23.7, 101.0, 137.0}) {
    const double c = std::cos(turn * std::numbers::pi / 180), s = std::sin(turn * std::numbers::pi / 180);
    const Point centre{50 + 4 * c - s, 50 + 4 * s + c};
    for (const double g : {0.79, 0.78, 0.75, 0.7, 0.6, 0.82, 0.9})
      for (const bool gentle : {false, true}) {
        SCOPED_TRACE(std::to_string(turn) + (gentle ? " gentle " : " steep ") + std::to_string(g));
        const double lo = 1 - g / 2, hi = 1 + g / 2;
        char d[400];
        if (gentle) {
          const double R = (16 + lo * lo) / (2 * lo);  // the arc through (0, 0), (4, lo), (8, 0)
          std::snprintf(d, sizeof d, "<path transform=\"translate(50 50) rotate(%g)\" d=\"M0 0 A%.6f %.6f 0 0 0 8 0 L8 2 A%.6f %.6f 0 0 0 0 2 Z\"/>",
                        turn, R, R, R, R);
        } else {
          std::snprintf(d, sizeof d,
                        "<path transform=\"translate(50 50) rotate(%g)\" d=\"M0 0 L3.5 0 L4 %.6f L4.5 0 L8 0 L8 2 L4.5 2 L4 %.6f L3.5 2 L0 2 Z\"/>", turn,
                        lo, hi);
        }
        const FabResult f = fab(d);
        ASSERT_EQ(f.pieces.size(), 1u);
        const auto fr = of_kind(check(f, 0.5, o), "fragile");
        if (g > 0.8) {
          EXPECT_TRUE(fr.empty()) << fr.size() << " findings, the first " << fr[0].width << " wide";
          continue;
        }
        std::string all;
        for (const auto& i : fr) all += " " + std::to_string(i.width) + " at " + std::to_string(i.at.x) + "," + std::to_string(i.at.y);
        EXPECT_EQ(fr.size(), 1u) << all;
        if (fr.empty()) continue;
        EXPECT_FALSE(fr[0].curves.empty());
        if (!gentle) {  // a bridge: the bottleneck, at the waist
          EXPECT_NEAR(fr[0].width, g, 2 * o.arc_tolerance_mm + 1e-6);
          EXPECT_LT(distance(fr[0].at, centre), 0.5) << fr[0].at.x << ", " << fr[0].at.y;
          continue;
        }
        // Narrower than the minimum feature over a stretch: the lost part is deep, its width
        // the widest circle in it (at least the waist), at a place of that width.
        const double dx = fr[0].at.x - 50, dy = fr[0].at.y - 50;
        const double x = c * dx + s * dy, R = (16 + lo * lo) / (2 * lo);
        const double strip = 2 - 2 * (lo - R + std::sqrt(R * R - (x - 4) * (x - 4)));
        EXPECT_GE(fr[0].width, g - 0.01);
        EXPECT_LE(strip, fr[0].width + 0.02) << "at x = " << x;
      }
  }
}

TEST(Machining, StockFitTriesEveryRotation) {
  const Stock stock{80, 80, 6};
  // 100 x 10 fits an 80 x 80 sheet diagonally; 100 x 50 fits in no rotation.
  const auto thin = check(fab(R"~(<rect x="0" y="0" width="100" height="10"/>)~", 0, 200), kBit, {}, stock);
  EXPECT_TRUE(of_kind(thin, "oversize").empty());
  const auto wide = check(fab(R"~(<rect id="big" x="0" y="0" width="100" height="50"/>)~", 0, 200), kBit, {}, stock);
  const auto o = of_kind(wide, "oversize");
  ASSERT_EQ(o.size(), 1u);
  EXPECT_EQ(o[0].severity, "error");
  EXPECT_GT(o[0].measured, 1.0);
  EXPECT_NEAR(o[0].measured, 100.0 / 80, 0.01);  // best: unrotated, 100/80 along the length
  ASSERT_FALSE(o[0].curves.empty());
  // The suggested split: a line across the 50 mm side (the shortest cut), both sides within the
  // 80 mm sheet — its x between 20 and 80 — running from one long edge to the other.
  ASSERT_EQ(o[0].split.size(), 2u);
  EXPECT_NEAR(distance(o[0].split[0], o[0].split[1]), 50, 1.0);
  for (const Point& p : o[0].split) {
    EXPECT_GE(p.x, 20 - 1e-6);
    EXPECT_LE(p.x, 80 + 1e-6);
  }
  EXPECT_NEAR(std::min(o[0].split[0].y, o[0].split[1].y), 0, 1e-6);
  EXPECT_NEAR(std::max(o[0].split[0].y, o[0].split[1].y), 50, 1e-6);
  // No single straight cut can make a 200 x 200 piece fit: no split is suggested.
  const auto huge = check(fab(R"~(<rect x="0" y="0" width="200" height="200"/>)~", 0, 300), kBit, {}, stock);
  const auto oh = of_kind(huge, "oversize");
  ASSERT_EQ(oh.size(), 1u);
  EXPECT_TRUE(oh[0].split.empty());
  // Undersize against a handling minimum.
  CheckOptions co;
  co.min_area_mm2 = 10;
  const auto tiny = check(fab(R"~(<rect x="0" y="0" width="2" height="2"/><rect x="10" y="0" width="5" height="5"/>)~"), kBit, co);
  const auto us = of_kind(tiny, "undersize");
  ASSERT_EQ(us.size(), 1u);
  EXPECT_NEAR(us[0].measured, 4, 1e-9);
}

// The checks judge what the machine cuts. A sliver 0.15 mm wide vanishes under a 0.1 mm fit (it
// is narrower than 2δ): nothing of it is cut, so the fab job reports it vanished and gives it no
// cut finding. Without the fit the machine cuts the sliver itself, which is fragile and, 30 mm
// long on a 5 mm sheet, oversize: the same job with checks only reports both.
TEST(Machining, APieceThatVanishesUnderTheFitHasNothingToMachine) {
  const std::string svg = R"~(<svg xmlns="http://www.w3.org/2000/svg" width="40mm" height="40mm" viewBox="0 0 40 40" fill="none" stroke="black"><rect x="5" y="5" width="30" height="0.15"/></svg>)~";
  FabOptions o;
  o.snap.gap_mm = 0;
  o.fit = true;
  o.offset.fit_mm = 0.1;
  o.check = true;
  o.tool = Tool{1};
  o.stock = Stock{5, 5, 1};
  o.checks.min_feature_mm = 1;
  auto fitted = fabricate(svg, o);
  ASSERT_TRUE(fitted) << fitted.error().describe();
  ASSERT_EQ(fitted->pieces.size(), 1u);
  EXPECT_TRUE(fitted->cuts.empty());
  EXPECT_TRUE(std::any_of(fitted->issues.begin(), fitted->issues.end(), [](const OffsetIssue& i) { return i.kind == "vanished"; }));
  for (const MachiningIssue& i : fitted->machining.issues) EXPECT_EQ(i.kind, "concave-curvature") << i.kind;
  // check_machinability itself: no cuts, nothing cut.
  auto none = check_machinability(fitted->art, fitted->pieces, {}, o.tool, o.stock, o.checks);
  ASSERT_TRUE(none);
  EXPECT_TRUE(none->issues.empty());
  o.fit = false;
  auto as_drawn = fabricate(svg, o);
  ASSERT_TRUE(as_drawn) << as_drawn.error().describe();
  const auto fragile = of_kind(as_drawn->machining, "fragile");
  ASSERT_EQ(fragile.size(), 1u);
  EXPECT_NEAR(fragile[0].width, 0.15, 0.01);
  EXPECT_EQ(of_kind(as_drawn->machining, "oversize").size(), 1u);
}

TEST(Machining, RejectsBadOptions) {
  const FabResult f = fab(kL);
  CheckOptions o;
  EXPECT_FALSE(check_machinability(f.art, f.pieces, {}, Tool{0}, {}, o));
  EXPECT_FALSE(check_machinability(f.art, f.pieces, {}, Tool{NAN}, {}, o));
  o.arc_tolerance_mm = 0.1;  // more than a quarter of the deviation limit
  EXPECT_FALSE(check_machinability(f.art, f.pieces, {}, Tool{kBit}, {}, o));
  o = {};
  o.min_feature_mm = -1;
  EXPECT_FALSE(check_machinability(f.art, f.pieces, {}, Tool{kBit}, {}, o));
  EXPECT_FALSE(check_machinability(f.art, f.pieces, {}, Tool{kBit}, Stock{INFINITY, 1, 1}, {}));
  // A bit whose milling would leave the coordinate range is refused as too large, by name; the
  // largest that stays in it is checked.
  const auto cuts = outline_cuts(f.pieces);
  for (const double huge : {1e300, 2.1e6}) {
    auto r = check_machinability(f.art, f.pieces, cuts, Tool{huge}, {}, {});
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().kind, ErrorKind::InvalidArgument);
    EXPECT_NE(r.error().message.find("too large"), std::string::npos) << r.error().message;
  }
  o = {};
  o.min_feature_mm = 1e300;
  EXPECT_FALSE(check_machinability(f.art, f.pieces, cuts, Tool{kBit}, {}, o));
  EXPECT_TRUE(check_machinability(f.art, f.pieces, cuts, Tool{1e5}, {}, {}));
}

// Distance between two region sets' boundaries, and whether they overlap.
double gap_between(const std::vector<Region>& a, const std::vector<Region>& b) {
  double d = INFINITY;
  auto rings = [](const Region& r) {
    std::vector<const std::vector<Point>*> v{&r.outer};
    for (const auto& h : r.holes) v.push_back(&h);
    return v;
  };
  for (const Region& ra : a)
    for (const Region& rb : b)
      for (const auto* p : rings(ra))
        for (const auto* q : rings(rb))
          for (std::size_t i = 0; i < p->size(); ++i)
            for (std::size_t j = 0; j < q->size(); ++j) {
              const Point a0 = (*p)[i], a1 = (*p)[(i + 1) % p->size()], b0 = (*q)[j], b1 = (*q)[(j + 1) % q->size()];
              d = std::min({d, distance_to_segment(a0, b0, b1), distance_to_segment(a1, b0, b1), distance_to_segment(b0, a0, a1),
                            distance_to_segment(b1, a0, a1)});
            }
  auto overlap = intersection(a, b);
  EXPECT_TRUE(overlap);
  if (overlap && !overlap->empty()) return 0;
  return d;
}

std::vector<Region> milled(const std::vector<Cut>& cuts, std::uint32_t piece, double r, double tol) {
  std::vector<Region> out;
  for (const Cut& c : cuts)
    if (c.piece == piece) {
      auto k = closing({Region{c.outer, c.holes, c.area}}, r, tol);
      EXPECT_TRUE(k);
      if (k) out.insert(out.end(), k->begin(), k->end());
    }
  return out;
}

TEST(Machining, CompensationKeepsTheGapAfterMilling) {
  const double fit = 0.1;
  // An L and the square that fills its notch: the L's concave corner meets the square's convex one.
  const FabResult f = fab(R"~(<path id="L" d="M0 0 H20 V10 H10 V20 H0 Z"/><path id="sq" d="M10 10 H20 V20 H10 Z"/>)~", fit);
  ASSERT_EQ(f.pieces.size(), 2u);
  CheckOptions o;
  o.fit_mm = fit;
  const double tol = o.arc_tolerance_mm;
  // Without compensation the milled L comes within 2δ of the square's cut (and overlaps it).
  const auto plain = check(f, kBit, o);
  const double before = gap_between(milled(plain.compensated, 1, kR, tol), milled(plain.compensated, 2, kR, tol));
  EXPECT_LT(before, 2 * fit - 0.05);
  o.compensate = true;
  const auto rep = check(f, kBit, o);
  const auto comp = of_kind(rep, "compensated");
  ASSERT_EQ(comp.size(), 1u);
  const Piece& square = f.pieces[0].outer.size() == 4 ? f.pieces[0] : f.pieces[1];
  EXPECT_EQ(comp[0].piece, square.id);
  EXPECT_GT(comp[0].measured, 0.1);  // the rounded corner, not approximation noise
  // The square loses only its corner: well under a square millimetre.
  double before_area = 0, after_area = 0;
  for (const Cut& c : f.cuts) before_area += c.piece == square.id ? c.area : 0;
  for (const Cut& c : rep.compensated) after_area += c.piece == square.id ? c.area : 0;
  EXPECT_GT(after_area, before_area - 1.0);
  EXPECT_LT(after_area, before_area - 0.05);
  EXPECT_NEAR(comp[0].at.x, 10.1 + 0.0, 1.0);
  ASSERT_FALSE(comp[0].curves.empty());
  EXPECT_EQ(f.art.curves[comp[0].curves[0].curve].id.substr(0, 2), "sq");
  const double after = gap_between(milled(rep.compensated, 1, kR, tol), milled(rep.compensated, 2, kR, tol));
  EXPECT_GE(after, 2 * fit);  // the as-milled pair seats with the full 2δ gap
}

// Boxes.py cut sheets: with a 1 mm bit no slot is unreachable — only corners, each no deeper
// than the right-angle depth r (√2 − 1) (their corners are right angles or wider); with the
// 3.175 mm bit the sheets' 3 mm finger slots are, and every region found is narrower than the bit.
TEST(Machining, BoxesPyCutSheets) {
  const std::string dir = test::corpus_dir();
  if (dir.empty()) GTEST_SKIP() << "no corpus";
  std::size_t files = 0, wide = 0;
  for (const std::string& file : test::files_under(dir + "/fabrication-boxespy", ".svg")) {
    FabOptions fo;
    auto f = fabricate(test::read_file(file), fo);
    ASSERT_TRUE(f) << file;
    if (f->pieces.empty()) continue;
    ++files;
    for (double bit : {1.0, kBit}) {
      const double r = bit / 2;
      CheckOptions co;
      co.threads = 0;  // one per hardware thread (the report does not depend on it: below)
      auto rep = check_machinability(f->art, f->pieces, outline_cuts(f->pieces), Tool{bit}, {}, co);
      ASSERT_TRUE(rep) << file;
      for (const auto& i : rep->issues) {
        if (i.kind != "unreachable") continue;
        EXPECT_LE(i.width, bit + 0.01) << file << " piece " << i.piece;
        EXPECT_FALSE(i.curves.empty()) << file << " piece " << i.piece;
        if (bit == 1.0) {
          EXPECT_LE(i.measured, r * (std::sqrt(2.0) - 1) + 0.01) << file << " piece " << i.piece;
        }
        if (bit == kBit && i.width > 2.5) ++wide;
      }
    }
  }
  EXPECT_GT(files, 10u);
  EXPECT_GT(wide, 0u);  // finger slots of about the material thickness
}

// The unreachable check against an independent computation with the public morphology: on real
// drawings, every region of closing(cut) \ cut whose sampled depth (distance to the boundary of
// the cut's dilation, minus r) exceeds the limit by more than the approximations can differ is
// reported on its piece, and every reported finding is that deep where it is reported. The
// checks settle most regions without measuring them (docs/machining.md); a settling test that
// is too lax drops regions just over the limit, which this finds (settling with the limit
// raised by 8 band instead of lowered makes it fail on the sad penguin, a region 0.056 deep).
TEST(Machining, EveryDeepRegionIsReportedAndEveryFindingIsDeep) {
  const std::string dir = test::corpus_dir();
  if (dir.empty()) GTEST_SKIP() << "no corpus";
  const double tol = 0.002, slack = 0.005;
  std::size_t deep = 0, findings = 0;
  for (const char* name : {"/filled-simple-icons/teepublic.svg", "/lineart-openclipart/openclipart-004.svg",
                           "/lineart-openclipart/openclipart-sad-penguin.svg", "/lineart-openclipart/openclipart-Bird_Black_NEW.svg"}) {
    const std::string file = dir + name;
    FabOptions fo;
    fo.fit = true;
    auto f = fabricate(test::read_file(file), fo);
    ASSERT_TRUE(f) << file;
    CheckOptions co;
    co.threads = 0;
    const MachiningReport rep = check(*f, kBit, co);
    const auto found = of_kind(rep, "unreachable");
    // Per cut (a piece may have several when the fit offset splits it): its dilation, and the
    // depth of a point against it.
    std::vector<std::vector<Region>> dilations;
    for (const Cut& cut : f->cuts) {
      auto D = dilate({{cut.outer, cut.holes, cut.area}}, kR, tol, DiskBound::Outside);
      ASSERT_TRUE(D) << file;
      dilations.push_back(std::move(*D));
    }
    auto depth = [&](std::size_t c, Point p) {
      double d = INFINITY;
      for (const Region& r : dilations[c]) d = std::min(d, distance_to_boundary(r, p));
      return d - kR;
    };
    for (std::size_t c = 0; c < f->cuts.size(); ++c) {
      const Cut& cut = f->cuts[c];
      const std::vector<Region> C{{cut.outer, cut.holes, cut.area}};
      // closing \ (cut grown by 5 µm): the strip the approximate closing leaves along the cut
      // (thinner than that) would join every pocket of a cut into one region.
      auto K = closing(C, kR, tol);
      auto G = dilate(C, 0.005, 0.001, DiskBound::Outside);
      ASSERT_TRUE(K && G) << file;
      auto U = difference(*K, *G);
      ASSERT_TRUE(U) << file;
      for (const Region& u : *U) {
        Point where{};
        double most = -INFINITY;
        auto consider = [&](Point p) {
          if (const double d = depth(c, p); d > most) most = d, where = p;
        };
        consider(largest_inscribed_circle(u, 0.001).centre);
        for (std::size_t k = 0; k < u.outer.size(); ++k) {
          const Point a = u.outer[k], b = u.outer[(k + 1) % u.outer.size()];
          const int n = std::clamp(static_cast<int>(std::ceil(distance(a, b) / 0.005)), 1, 1000);
          for (int i = 0; i < n; ++i) consider(lerp(a, b, static_cast<double>(i) / n));
        }
        if (!(most > co.max_deviation_mm + slack)) continue;
        ++deep;
        bool reported = false;
        for (const auto& is : found)
          if (is.piece == cut.piece)
            for (const Region& d : is.region) reported |= contains(d, where) || distance_to_boundary(d, where) <= slack;
        EXPECT_TRUE(reported) << file << " piece " << cut.piece << " depth " << most << " at " << where.x << "," << where.y;
      }
    }
    // One finding per pocket: the regions of two findings on one piece lie farther apart than
    // the slack (the checks merge regions nearer than the corners' reach, 8 band). The
    // approximation used to split a pocket's corner off as a second finding a micrometre away,
    // with the corner's depth: 19 such pairs on these four drawings.
    for (std::size_t i = 0; i < found.size(); ++i)
      for (std::size_t j = i + 1; j < found.size(); ++j)
        if (found[i].piece == found[j].piece) {
          EXPECT_GT(regions_apart(found[i].region, found[j].region), slack)
              << file << " piece " << found[i].piece << " at " << found[i].at.x << "," << found[i].at.y << " and " << found[j].at.x << "," << found[j].at.y;
        }
    for (const auto& is : found) {
      ++findings;
      double most = -INFINITY;
      for (std::size_t c = 0; c < f->cuts.size(); ++c)
        if (f->cuts[c].piece == is.piece) most = std::max(most, depth(c, is.at));
      EXPECT_GT(most, co.max_deviation_mm - slack) << file << " piece " << is.piece << " at " << is.at.x << "," << is.at.y;
    }
  }
  EXPECT_GT(deep, 30u);  // 52 and 55 on these four drawings (74 findings before 2026-12-25: one per pocket)
  EXPECT_GT(findings, 40u);
}

// One finding per place: no two unreachable or two fragile findings on one piece have regions
// within 5 um of each other (the checks group those nearer than 8 band, ~15 um). Every eighth
// line drawing, 1 mm bit, 1 mm minimum feature, 0.1 mm fit. The approximation split pockets and
// strips into pieces a micrometre apart (a strip narrowing to a hairline was a fragile region
// and a neck finding beside it), each reported (until 2026-12-25).
TEST(Machining, FindingsAreOnePerPlace) {
  const std::string dir = test::corpus_dir();
  if (dir.empty()) GTEST_SKIP() << "no corpus";
  const auto files = test::files_under(dir + "/lineart-openclipart", ".svg");
  std::size_t compared = 0;
  for (std::size_t n = 0; n < files.size(); n += 8) {
    FabOptions fo;
    fo.fit = true;
    auto f = fabricate(test::read_file(files[n]), fo);
    ASSERT_TRUE(f) << files[n];
    CheckOptions co;
    co.min_feature_mm = 1;
    const MachiningReport rep = check(*f, 1.0, co);
    for (const char* kind : {"unreachable", "fragile"}) {
      const auto found = of_kind(rep, kind);
      for (std::size_t i = 0; i < found.size(); ++i)
        for (std::size_t j = i + 1; j < found.size(); ++j) {
          if (found[i].piece != found[j].piece) continue;
          ++compared;
          EXPECT_GT(regions_apart(found[i].region, found[j].region), 0.005) << files[n] << " " << kind << " piece " << found[i].piece << " at " << found[i].at.x << ","
                                                    << found[i].at.y << " and " << found[j].at.x << "," << found[j].at.y;
        }
    }
  }
  EXPECT_GT(compared, 100u);
}

// The report is the same on any number of threads: every cut is checked on its own and the
// findings are merged in cut order. Every check on (fragile, stock with splits, compensation),
// on Boxes.py sheets and on an L with the square that fills its notch.
TEST(Machining, ReportDoesNotDependOnTheThreadCount) {
  std::vector<FabResult> inputs;
  inputs.push_back(fab(std::string(kL) + R"~(<rect id="sq" x="10" y="10" width="10" height="10"/>)~", 0.1));
  const std::string dir = test::corpus_dir();
  if (!dir.empty()) {
    const auto files = test::files_under(dir + "/fabrication-boxespy", ".svg");
    for (std::size_t k = 0; k < files.size() && k < 12; k += 4) {
      FabOptions fo;
      fo.fit = true;
      auto f = fabricate(test::read_file(files[k]), fo);
      ASSERT_TRUE(f) << files[k];
      inputs.push_back(std::move(*f));
    }
  }
  std::size_t issues = 0;
  for (const FabResult& f : inputs) {
    CheckOptions co;
    co.min_feature_mm = 1;
    co.compensate = true;
    co.fit_mm = 0.1;
    co.min_area_mm2 = 50;
    const Stock stock{60, 40, 3};
    co.threads = 1;
    const MachiningReport one = check(f, kBit, co, stock);
    for (unsigned threads : {2u, 5u}) {
      co.threads = threads;
      const MachiningReport many = check(f, kBit, co, stock);
      ASSERT_EQ(many.issues.size(), one.issues.size()) << threads;
      for (std::size_t i = 0; i < one.issues.size(); ++i) {
        const MachiningIssue &a = one.issues[i], &b = many.issues[i];
        EXPECT_EQ(a.kind, b.kind);
        EXPECT_EQ(a.piece, b.piece);
        EXPECT_EQ(a.at.x, b.at.x);
        EXPECT_EQ(a.at.y, b.at.y);
        EXPECT_EQ(a.measured, b.measured);
        EXPECT_EQ(a.width, b.width);
        ASSERT_EQ(a.curves.size(), b.curves.size());
        for (std::size_t c = 0; c < a.curves.size(); ++c) {
          EXPECT_EQ(a.curves[c].curve, b.curves[c].curve);
          EXPECT_EQ(a.curves[c].t0, b.curves[c].t0);
          EXPECT_EQ(a.curves[c].t1, b.curves[c].t1);
        }
        EXPECT_EQ(a.split.size(), b.split.size());
        EXPECT_EQ(a.region.size(), b.region.size());
      }
      ASSERT_EQ(many.compensated.size(), one.compensated.size());
      for (std::size_t c = 0; c < one.compensated.size(); ++c) EXPECT_EQ(many.compensated[c].outer, one.compensated[c].outer);
    }
    issues += one.issues.size();
  }
  EXPECT_GT(issues, 10u);
}

// ---- Placement: the findings do not depend on where the drawing lies ----------------------

struct Placement {
  double xx, xy, yx, yy, tx, ty;
  Point operator()(Point p) const { return {xx * p.x + xy * p.y + tx, yx * p.x + yy * p.y + ty}; }
};

Art placed(Art art, const Placement& m) {
  for (auto& curve : art.curves)
    for (auto& seg : curve.segments)
      for (Point& p : seg.p) p = m(p);
  return art;
}

// The fab job of the placement tests: fit 0.1, 1 mm bit, 0.8 mm minimum feature.
FabOptions placement_options() {
  FabOptions o;
  o.fit = true;
  o.offset.fit_mm = 0.1;
  o.check = true;
  o.tool.diameter_mm = 1;
  o.checks.min_feature_mm = 0.8;
  return o;
}

// Two findings are of one place when they share a stretch of an art curve (spans compared as
// parameter ranges; a span that wraps through a closed curve's seam overlaps any of its curve).
bool same_stretch(const MachiningIssue& f, const MachiningIssue& g) {
  for (const CurveSpan& u : f.curves)
    for (const CurveSpan& v : g.curves) {
      if (u.curve != v.curve) continue;
      if (u.t0 > u.t1 || v.t0 > v.t1) return true;
      if (u.t0 <= v.t1 + 1e-3 && v.t0 <= u.t1 + 1e-3) return true;
    }
  return false;
}

// Every 16th corpus drawing through the fab job (fit 0.1, 1 mm bit, 0.8 mm minimum feature) as
// drawn, turned by 23.7° and moved 1.6 m, and mirrored. Pieces and cuts are the same up to the
// grid, so the findings must be, up to the approximations' stated accuracy: every unreachable
// finding deeper than the limit by more than twice the depth's accuracy e (arc tolerance plus
// half the sampling step) has, in the other placement, a finding on the same stretch of art at
// least its depth less 2e (one finding per place may join neighbouring pockets into the deeper
// one); every concave-curvature finding, decided on the art's polynomials, has one whose radius
// agrees within 1 % of the bit's, or both are under 2 % (towards a cusp the radius tends to 0
// and its value there is ill-conditioned); every fragile finding has one on the same stretch
// (until 2026-12-25 a bridge whose waist is just under the minimum feature was found only where
// the opening's wedges beside it came out wider than the band: openclipart Twitter_Penwin's
// 0.77 mm waist as drawn, not turned; docs/machining.md, "Breaks of the erosion").
TEST(Machining, FindingsDoNotDependOnWhereTheDrawingLies) {
  const std::string dir = test::corpus_dir();
  if (dir.empty()) GTEST_SKIP() << "no corpus";
  const double a = 23.7 * std::numbers::pi / 180, c = std::cos(a), s = std::sin(a);
  const Placement motions[] = {{c, -s, s, c, 1234.567, -987.654}, {-1, 0, 0, 1, 0, 0}};
  const FabOptions o = placement_options();
  const double e = o.checks.arc_tolerance_mm + std::max(o.checks.max_deviation_mm / 2, 2 * o.checks.arc_tolerance_mm) / 2;
  std::size_t files = 0, deep = 0, concave = 0, fragile = 0;
  const auto all = test::files_under(dir, ".svg");
  for (std::size_t k = 0; k < all.size(); k += 16) {
    auto art = read_svg(test::read_file(all[k]));
    if (!art || art->curves.empty()) continue;
    auto base = fabricate(*art, o);
    if (!base) continue;
    ++files;
    for (const Placement& m : motions) {
      auto moved = fabricate(placed(*art, m), o);
      ASSERT_TRUE(moved) << all[k];
      for (int dir_ = 0; dir_ < 2; ++dir_) {
        const auto& from = (dir_ ? *moved : *base).machining.issues;
        const auto& to = (dir_ ? *base : *moved).machining.issues;
        const std::string what = all[k] + (dir_ ? " placed, against as drawn" : " as drawn, against placed") + (&m == motions ? " (turned)" : " (mirrored)");
        for (const MachiningIssue& f : from) {
          if (f.kind == "unreachable" && f.measured > f.limit + 2 * e) {
            ++deep;
            EXPECT_TRUE(std::any_of(to.begin(), to.end(), [&](const MachiningIssue& g) {
              return g.kind == f.kind && same_stretch(f, g) && g.measured >= f.measured - 2 * e;
            })) << what << ": unreachable " << f.measured << " deep at " << f.at.x << ", " << f.at.y;
          } else if (f.kind == "fragile") {
            ++fragile;
            EXPECT_TRUE(std::any_of(to.begin(), to.end(), [&](const MachiningIssue& g) { return g.kind == f.kind && same_stretch(f, g); }))
                << what << ": fragile " << f.measured << " wide at " << f.at.x << ", " << f.at.y;
          } else if (f.kind == "concave-curvature") {
            ++concave;
            EXPECT_TRUE(std::any_of(to.begin(), to.end(), [&](const MachiningIssue& g) {
              return g.kind == f.kind && same_stretch(f, g) && (std::abs(g.measured - f.measured) <= 0.01 || std::max(g.measured, f.measured) < 0.02);
            })) << what << ": concave radius " << f.measured << " at " << f.at.x << ", " << f.at.y;
          }
        }
      }
    }
  }
  std::cout << "  placements: " << files << " drawings, " << deep << " deep unreachable, " << fragile << " fragile and " << concave << " concave findings matched\n";
  EXPECT_GT(files, 50u);
  EXPECT_GT(deep, 500u);
  EXPECT_GT(concave, 500u);
  EXPECT_GT(fragile, 500u);
}

// A speck of the opening's difference, smaller across than the arc tolerance, is no finding:
// mirrored, simple-icons' coze split a 0.4 x 0.1 um speck off the tip of a ring 0.12 mm wide,
// whose finding, joined with the speck's as one place, then said 0.0039 mm (2 band) for the
// ring. Each ring's fragile findings are now the same in both placements.
TEST(Machining, SpecksOfTheOpeningAreNoFindings) {
  const std::string dir = test::corpus_dir();
  if (dir.empty()) GTEST_SKIP() << "no corpus";
  auto art = read_svg(test::read_file(dir + "/filled-simple-icons/coze.svg"));
  ASSERT_TRUE(art);
  const FabOptions o = placement_options();
  const Placement mirror{-1, 0, 0, 1, 0, 0};
  auto drawn = fabricate(*art, o);
  auto mirrored = fabricate(placed(*art, mirror), o);
  ASSERT_TRUE(drawn && mirrored);
  std::size_t compared = 0;
  for (const MachiningIssue& f : drawn->machining.issues) {
    if (f.kind != "fragile") continue;
    // Its counterpart: on the same stretch of art (a curve bounds two pieces), the nearest.
    const MachiningIssue* g = nullptr;
    for (const MachiningIssue& h : mirrored->machining.issues)
      if (h.kind == "fragile" && same_stretch(f, h) && (!g || distance(h.at, mirror(f.at)) < distance(g->at, mirror(f.at)))) g = &h;
    ASSERT_NE(g, nullptr) << f.at.x << ", " << f.at.y;
    EXPECT_NEAR(g->measured, f.measured, 0.002) << f.at.x << ", " << f.at.y;
    ++compared;
  }
  EXPECT_GE(compared, 10u);
  const double band = 8 * kGridQuantumMm;  // a speck's width would be 2 (grow radius + band)
  for (const auto* r : {&*drawn, &*mirrored})
    for (const MachiningIssue& f : r->machining.issues)
      if (f.kind == "fragile") {
        EXPECT_GT(f.measured, 2 * (o.checks.arc_tolerance_mm + band)) << f.at.x << ", " << f.at.y;
      }
}

}  // namespace
}  // namespace kerf
