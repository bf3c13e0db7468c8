// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/flatten.h>
#include <kerf/svg.h>

#include "test_util.h"

#include <gtest/gtest.h>

#include <iostream>

namespace kerf {
namespace {

struct Flat {
  std::vector<Point> pts;
  std::vector<double> ts;
};

Flat flatten_one(const Segment& s, double tol) {
  Flat f{{s.start()}, {0.0}};
  flatten_segment(s, tol, f.pts, f.ts);
  return f;
}

// Measures both directions of the Hausdorff distance between segment and polyline directly:
// curve -> polyline by dense samples of the curve against the whole polyline, and polyline ->
// curve by dense samples of each chord against the curve with `nearest` (global minimum).
double measured_hausdorff(const Segment& s, const Flat& f, int samples_per_chord = 24) {
  double worst = 0;
  const std::size_t n = f.pts.size();
  for (std::size_t i = 1; i < n; ++i) {
    for (int k = 0; k <= samples_per_chord; ++k) {
      const double u = static_cast<double>(k) / samples_per_chord;
      // curve -> polyline: distance to the nearest chord (searching neighbouring chords too, so
      // the measurement does not assume which chord a point belongs to).
      const Point c = eval(s, f.ts[i - 1] + u * (f.ts[i] - f.ts[i - 1]));
      double dc = 1e300;
      for (std::size_t j = (i > 3 ? i - 3 : 1); j < std::min(n, i + 4); ++j)
        dc = std::min(dc, distance_to_segment(c, f.pts[j - 1], f.pts[j]));
      // polyline -> curve
      const Point q = lerp(f.pts[i - 1], f.pts[i], u);
      const double dq = nearest(s, q).distance;
      worst = std::max({worst, dc, dq});
    }
  }
  return worst;
}

TEST(Flatten, HausdorffDistanceIsWithinToleranceOverRandomCurves) {
  test::CurveGen gen(42);
  int curves = 0;
  for (double tol : {1e-1, 1e-2, 1e-3, 1e-4}) {
    double worst_ratio = 0;
    for (int i = 0; i < 1500; ++i) {
      const Segment s = gen.next();
      const Flat f = flatten_one(s, tol);
      ASSERT_EQ(f.ts.back(), 1.0);
      ASSERT_EQ(f.pts.back(), s.end());
      const double h = measured_hausdorff(s, f);
      ASSERT_LE(h, tol) << "tol " << tol << " curve " << i;
      worst_ratio = std::max(worst_ratio, h / tol);
      ++curves;
    }
    // Not vacuous: some curves use most of the allowed deviation.
    EXPECT_GT(worst_ratio, 0.5) << "tol " << tol;
  }
  EXPECT_EQ(curves, 6000);
}

TEST(Flatten, ChordBoundIsAnUpperBoundAndTight) {
  test::CurveGen gen(7);
  double tightest = 1e300;
  int loose = 0, cases = 0;
  for (int i = 0; i < 2000; ++i) {
    const Segment s = gen.next();
    if (s.kind == SegmentKind::Line) continue;
    double t0 = gen.uni(0, 0.9), t1 = gen.uni(t0 + 0.01, 1);
    const double bound = chord_deviation_bound(s, t0, t1);
    const Point a = eval(s, t0), b = eval(s, t1);
    double sampled = 0;
    for (int k = 0; k <= 400; ++k)
      sampled = std::max(sampled, distance_to_segment(eval(s, t0 + (t1 - t0) * k / 400.0), a, b));
    EXPECT_GE(bound, sampled);
    if (sampled > 1e-6) tightest = std::min(tightest, bound / sampled);
    ++cases;
    if (bound > sampled * 1.5 + 1e-9) ++loose;  // only near-degenerate chords (overshoot, tiny chord)
  }
  EXPECT_LT(tightest, 1.01);
  EXPECT_LT(loose, cases / 100) << "the bound is loose on too many chords";
}

// Greedy longest certified chords: the fewest vertices on the curve for this chord test (the
// deviation of a sub-arc from its chord grows with the arc), used as the reference minimum.
std::size_t greedy_count(const Segment& s, double tol) {
  std::size_t n = 0;
  double t = 0;
  while (t < 1) {
    double lo = t, hi = 1;
    if (chord_deviation_bound(s, t, 1) <= tol) {
      lo = 1;
    } else {
      for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi);
        (chord_deviation_bound(s, t, mid) <= tol ? lo : hi) = mid;
      }
    }
    if (lo <= t) lo = hi;
    t = lo;
    ++n;
  }
  return n;
}

TEST(Flatten, SegmentCountIsCloseToTheMinimum) {
  test::CurveGen gen(9);
  for (double tol : {1e-2, 1e-3, 1e-4}) {
    std::size_t ours = 0, best = 0;
    for (int i = 0; i < 400; ++i) {
      Segment s = gen.next();
      if (s.kind == SegmentKind::Line) continue;
      ours += flatten_one(s, tol).pts.size() - 1;
      best += greedy_count(s, tol);
    }
    const double ratio = static_cast<double>(ours) / static_cast<double>(best);
    std::cout << "  tol " << tol << ": " << ours << " segments, greedy minimum " << best << " (ratio " << ratio << ")\n";
    EXPECT_LE(ratio, 1.2) << "tol " << tol;
    // Greedy is (nearly) the minimum; the deviation is not strictly monotone in the interval.
    EXPECT_GE(ratio, 0.98);
  }
}

TEST(Flatten, VertexLimitIsExactAndRefusedWithLimitExceeded) {
  // Large circles at a fine tolerance: the limit accepts exactly the count they need and
  // refuses one less, naming the curve where it was passed.
  auto art = read_svg(R"~(<svg xmlns="http://www.w3.org/2000/svg" width="1000mm" height="1000mm" viewBox="0 0 1000 1000">
    <circle id="a" cx="500" cy="500" r="400" fill="none" stroke="black"/>
    <circle id="b" cx="500" cy="500" r="450" fill="none" stroke="black"/></svg>)~");
  ASSERT_TRUE(art);
  auto all = flatten(*art, 1e-3);
  ASSERT_TRUE(all);
  const std::size_t n = all->vertex_count();
  ASSERT_GT(n, 2000u);
  EXPECT_TRUE(flatten(*art, 1e-3, n));
  auto r = flatten(*art, 1e-3, n - 1);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::LimitExceeded);
  EXPECT_NE(r.error().message.find("b#0"), std::string::npos) << r.error().message;
  // A limit the first circle alone passes names it.
  r = flatten(*art, 1e-3, all->polylines[0].points.size() - 1);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("a#0"), std::string::npos) << r.error().message;
}

TEST(Flatten, DegenerateCurvesBehave) {
  const double tol = 1e-3;
  // All control points equal except the last: a straight, non-uniformly parametrised cubic.
  for (const Segment& s : {Segment::cubic({0, 0}, {0, 0}, {0, 0}, {10, 0}),
                           Segment::cubic({0, 0}, {10, 0}, {-5, 0}, {5, 0}),  // backtracking line
                           Segment::cubic({0, 0}, {1, 1}, {0, 1}, {1, 0}),    // cusp
                           Segment::cubic({0, 0}, {20, 20}, {-20, 20}, {0, 0.001}),  // loop, ends nearly meet
                           Segment::cubic({3, 3}, {3, 3}, {3, 3}, {3, 3}),    // a point
                           Segment::quad({0, 0}, {1e-7, 1e-7}, {2e-7, 0}),    // far below tolerance
                           Segment::cubic({0, 0}, {1, 0}, {2, 0}, {3, 1e-12})}) {
    const Flat f = flatten_one(s, tol);
    EXPECT_LE(measured_hausdorff(s, f, 64), tol);
    EXPECT_LT(f.pts.size(), 2000u);
  }
  EXPECT_EQ(flatten_one(Segment::quad({0, 0}, {1e-7, 1e-7}, {2e-7, 0}), tol).pts.size(), 2u);
  EXPECT_EQ(flatten_one(Segment::line({0, 0}, {5, 5}), tol).pts.size(), 2u);
}

TEST(Flatten, ProvenanceRoundTripsExactly) {
  auto art = read_svg(R"~(<svg xmlns="http://www.w3.org/2000/svg" width="50mm" height="50mm" viewBox="0 0 50 50">
      <path d="M1 1 C 10 0 20 30 30 10 S 45 45 25 40 Q 5 45 1 1 Z M 40 5 l 5 5 a 3 4 10 1 1 -5 5"/>
      <circle cx="25" cy="25" r="12.5"/></svg>)~");
  ASSERT_TRUE(art);
  auto lw = flatten(*art, 1e-3);
  ASSERT_TRUE(lw);
  ASSERT_EQ(lw->polylines.size(), art->curves.size());
  for (const Polyline& p : lw->polylines) {
    const ArtCurve& c = art->curves[p.curve];
    ASSERT_EQ(p.points.size(), p.provenance.size());
    for (std::size_t i = 0; i < p.points.size(); ++i) {
      const Provenance pr = p.provenance[i];
      ASSERT_LT(pr.segment, c.segments.size());
      EXPECT_EQ(eval(c.segments[pr.segment], pr.t), p.points[i]);
      if (i > 0) {
        EXPECT_TRUE(pr.segment > p.provenance[i - 1].segment ||
                    (pr.segment == p.provenance[i - 1].segment && pr.t > p.provenance[i - 1].t));
      }
    }
    if (c.closed) {
      EXPECT_EQ(p.points.front(), p.points.back());
    }
  }
}

TEST(Flatten, RejectsUnusableTolerances) {
  Art art;
  art.shapes.push_back({});
  ArtCurve c;
  c.segments.push_back(Segment::cubic({0, 0}, {1e5, 0}, {1e5, 1e5}, {0, 1e5}));
  art.curves.push_back(c);
  for (double bad : {0.0, -1.0, std::nan(""), 1.0 / 0.0, 1e-9}) {
    auto r = flatten(art, bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.error().kind, ErrorKind::InvalidArgument);
  }
  art.curves[0].segments[0].p[1].x = std::nan("");
  auto r = flatten(art, 1e-3);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::InvalidInput);
}

TEST(Flatten, IsDeterministic) {
  test::CurveGen gen(3);
  for (int i = 0; i < 200; ++i) {
    const Segment s = gen.next();
    const Flat a = flatten_one(s, 1e-3), b = flatten_one(s, 1e-3);
    EXPECT_EQ(a.pts, b.pts);
    EXPECT_EQ(a.ts, b.ts);
  }
}

}  // namespace
}  // namespace kerf
