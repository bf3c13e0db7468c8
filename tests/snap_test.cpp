// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/fabricate.h>
#include <kerf/preview.h>
#include <kerf/report.h>
#include <kerf/snap.h>

#include "map_check.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

namespace kerf {
namespace {

// Separate straight strokes, then polyline strokes.
std::string line_svg(const std::vector<std::pair<Point, Point>>& lines, const std::vector<std::vector<Point>>& polylines = {}) {
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"100mm\" height=\"100mm\" viewBox=\"0 0 100 100\" fill=\"none\" stroke=\"black\">";
  char buf[200];
  for (const auto& [a, b] : lines) {
    std::snprintf(buf, sizeof buf, "<path d=\"M%.17g %.17g L%.17g %.17g\"/>", a.x, a.y, b.x, b.y);
    s += buf;
  }
  for (const auto& pl : polylines) {
    s += "<path d=\"";
    for (std::size_t i = 0; i < pl.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%s%.17g %.17g", i == 0 ? "M" : " L", pl[i].x, pl[i].y);
      s += buf;
    }
    s += "\"/>";
  }
  return s + "</svg>";
}

FabResult run(const std::string& svg, double gap) {
  FabOptions o;
  o.snap.gap_mm = gap;
  auto r = fabricate(svg, o);
  EXPECT_TRUE(r) << (r ? "" : r.error().describe());
  return r ? std::move(r).value() : FabResult{};
}

void expect_clean(const FabResult& f) {
  EXPECT_EQ(f.map.euler_defect(), 0);
  for (std::size_t e = 0; e < f.map.edges.size(); ++e)  // no tails left: every edge bounds a piece
    EXPECT_NE(f.map.half_face[2 * e], f.map.half_face[2 * e + 1]);
  const auto v = test::validate_pieces(f.pieces, f.map.quantum_mm);
  for (const auto& p : v.problems) ADD_FAILURE() << p;
}

// The seed paper's Figure 3: one region enclosed by three separate strokes, each stopping 0.2 mm
// short of the next stroke and starting 0.3 mm past the previous one.
std::vector<std::pair<Point, Point>> figure3() {
  const Point v[3] = {{20, 20}, {80, 25}, {45, 75}};
  std::vector<std::pair<Point, Point>> lines;
  for (int i = 0; i < 3; ++i) {
    const Point a = v[i], b = v[(i + 1) % 3];
    const Vec2 d = (1 / distance(a, b)) * (b - a);
    lines.emplace_back(a - 0.3 * d, b - 0.2 * d);
  }
  return lines;
}

TEST(Snap, Figure3ClosesAtHalfAMillimetreAndNotAtATenth) {
  const auto closed = run(line_svg(figure3()), 0.5);
  expect_clean(closed);
  ASSERT_EQ(closed.pieces.size(), 1u);
  EXPECT_EQ(closed.junctions.size(), 3u);
  for (const auto& j : closed.junctions) {
    EXPECT_EQ(j.kind, "extend");
    EXPECT_NEAR(j.distance, 0.2, 1e-9);
  }
  // The piece is the triangle, corners intact (extensions land on the other strokes).
  // (up to grid rounding: perimeter x 1 nm)
  EXPECT_NEAR(closed.pieces[0].area, 0.5 * std::abs(cross(Vec2{60, 5}, Vec2{25, 55})), 200 * 1e-6);
  const auto open = run(line_svg(figure3()), 0.1);
  expect_clean(open);
  EXPECT_EQ(open.pieces.size(), 0u);
  EXPECT_TRUE(open.junctions.empty());
}

// "Gaps up to `gap`" includes a gap of exactly `gap`, for every rule (exact in doubles here:
// the drawing's units are millimetres and the distances are dyadic).
TEST(Snap, AGapOfExactlyTheGapIsClosedByEveryRule) {
  const double gap = 0.5;
  // Extension: the end's tangent meets the vertical stroke at exactly the gap.
  auto f = run(line_svg({{{5, 20}, {10, 20}}, {{10.5, 10}, {10.5, 30}}}), gap);
  ASSERT_EQ(f.junctions.size(), 1u);
  EXPECT_EQ(f.junctions[0].kind, "extend");
  EXPECT_EQ(f.junctions[0].distance, gap);
  // Nearest point: the tangent meets the other stroke beyond the gap; its nearest point is at
  // exactly the gap.
  f = run(line_svg({{{-20, 60}, {10, 20}}, {{10.5, 0}, {10.5, 40}}}), gap);
  ASSERT_EQ(f.junctions.size(), 1u);
  EXPECT_EQ(f.junctions[0].kind, "join-curve");
  EXPECT_EQ(f.junctions[0].distance, gap);
  // End to end: two ends exactly the gap apart, pointing past each other.
  f = run(line_svg({{{10, 25}, {10, 20}}, {{10.5, 25}, {10.5, 20}}}), gap);
  ASSERT_GE(f.junctions.size(), 1u);
  EXPECT_EQ(f.junctions[0].kind, "join-ends");
  EXPECT_EQ(f.junctions[0].distance, gap);
}

// Straight strokes as linework for `snap` (one curve each, provenance along the chords).
Linework strokes(const std::vector<std::vector<Point>>& polylines) {
  Linework lw;
  lw.tolerance_mm = 0.001;
  for (const auto& pts : polylines) {
    Polyline pl;
    pl.curve = static_cast<std::uint32_t>(lw.polylines.size());
    pl.points = pts;
    for (std::size_t i = 0; i < pts.size(); ++i)
      pl.provenance.push_back({static_cast<std::uint32_t>(std::min(i, pts.size() - 2)), i + 1 == pts.size() ? 1.0 : 0.0});
    lw.polylines.push_back(std::move(pl));
  }
  return lw;
}

// One end whose deciding measure is gap + delta, for each rule, in a frame turned by `angle`
// about `centre`: "extend" (the end's tangent meets a stroke), "join-curve" (a stroke beside the
// end that its tangent meets beyond the gap), "join-ends" (two ends of strokes that diverge from
// them, pointing past each other) and "overshoot" (the stroke
// crosses another at arc length gap + delta from its end, and a third stroke half a gap ahead
// would be extended to unless it overshoots). Returns the linework and the end.
std::pair<Linework, Point> threshold_case(int rule, double gap, double delta, double angle, Point centre) {
  const double c = std::cos(angle), s = std::sin(angle);
  auto at = [&](double x, double y) { return Point{centre.x + c * x - s * y, centre.y + s * x + c * y}; };
  const double m = gap + delta;
  switch (rule) {
    case 0: return {strokes({{at(-10, 0), at(0, 0)}, {at(m, -5), at(m, 5)}}), at(0, 0)};
    case 1: return {strokes({{at(-3, -4), at(0, 0)}, {at(m, -20), at(m, 20)}}), at(0, 0)};
    case 2: return {strokes({{at(-5, 10), at(0, 0)}, {at(m + 5, 10), at(m, 0)}}), at(0, 0)};
    default: return {strokes({{at(-10, 0), at(0, 0)}, {at(-m, -5), at(-m, 5)}, {at(gap / 2, -5), at(gap / 2, 5)}}), at(0, 0)};
  }
}

// Snapped::borderline names every end a rule measured within a grid step of the gap, and no
// other: checked for each rule on ends placed at the gap (up to the rounding of a turned
// frame), a quarter grid step from it, four grid steps from it and far from it, on both sides.
TEST(Snap, EndsMeasuredAtTheGapAreReportedBorderlineAndNoOthers) {
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> angle(0, 2 * 3.141592653589793), where(-500, 500);
  const double gap = 0.1, q = kGridQuantumMm;
  const double deltas[] = {0, q / 4, -q / 4, 4 * q, -4 * q, 0.3 * gap, -0.3 * gap};
  int flagged = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const double a = trial == 0 ? 0 : angle(rng);
    const Point centre = trial == 0 ? Point{0, 0} : Point{where(rng), where(rng)};
    for (int rule = 0; rule < 4; ++rule)
      for (double delta : deltas) {
        const auto made = threshold_case(rule, gap, delta, a, centre);
        const Linework& lw = made.first;
        const Point end = made.second;  // not a structured binding: lambdas capture it below
        SnapOptions o;
        o.gap_mm = gap;
        const auto r = snap(lw, o);
        ASSERT_TRUE(r);
        const bool near = std::abs(delta) <= q / 4;
        const bool listed = std::any_of(r->borderline.begin(), r->borderline.end(), [&](Point p) { return p == end; });
        EXPECT_EQ(listed, near) << "rule " << rule << ", delta " << delta << ", trial " << trial;
        EXPECT_EQ(r->borderline.size(), near ? (rule == 2 ? 2u : 1u) : 0u) << "rule " << rule << ", delta " << delta;
        flagged += listed;
        if (near) continue;
        // Away from the threshold the decision is the gap's: the closing rules join below it
        // and not above; an overshoot (crossing within the gap) keeps the end from the stroke ahead.
        const bool joined = !r->junctions.empty();
        EXPECT_EQ(joined, rule == 3 ? delta > 0 : delta < 0) << "rule " << rule << ", delta " << delta << ", trial " << trial;
      }
  }
  EXPECT_EQ(flagged, 100 * 4 * 3);
}

TEST(Snap, GapZeroDisablesAndTooSmallGapsAreRejected) {
  const auto f = run(line_svg(figure3()), 0);
  EXPECT_TRUE(f.junctions.empty());
  EXPECT_EQ(f.pieces.size(), 0u);
  Linework lw;
  lw.tolerance_mm = 0.01;
  SnapOptions o;
  o.gap_mm = 0.015;
  EXPECT_FALSE(snap(lw, o));
  o.gap_mm = -1;
  EXPECT_FALSE(snap(lw, o));
}

TEST(Snap, VetoedJunctionsAreNotApplied) {
  const auto all = run(line_svg(figure3()), 0.5);
  ASSERT_EQ(all.junctions.size(), 3u);
  FabOptions o;
  o.snap.gap_mm = 0.5;
  o.snap.veto = {all.junctions[1].id};
  auto r = fabricate(line_svg(figure3()), o);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->junctions.size(), 2u);
  EXPECT_EQ(r->pieces.size(), 0u);  // one corner left open
  EXPECT_TRUE(r->warnings.empty());
}

TEST(Snap, VetoesThatBlockNothingAreReported) {
  const auto all = run(line_svg(figure3()), 0.5);
  ASSERT_EQ(all.junctions.size(), 3u);
  auto warned = [](const FabResult& f) {
    std::vector<std::string> out;
    for (const Warning& w : f.warnings)
      if (w.code == "veto-unmatched") out.push_back(w.message);
    return out;
  };
  FabOptions o;
  o.snap.gap_mm = 0.5;
  // A real id, a made-up one (twice), and a real junction's end under another kind: the first
  // blocks its junction, the others block nothing and are each reported once.
  const std::string& real = all.junctions[2].id;
  const std::string other_kind = (real.rfind("extend", 0) == 0 ? "join-ends" : "extend") + real.substr(real.find('@'));
  o.snap.veto = {all.junctions[0].id, "extend@1.000,2.000", "extend@1.000,2.000", other_kind};
  auto r = fabricate(line_svg(figure3()), o);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->junctions.size(), 2u);
  const auto w = warned(*r);
  ASSERT_EQ(w.size(), 2u);
  for (const std::string& id : {std::string("extend@1.000,2.000"), other_kind})
    EXPECT_EQ(std::count_if(w.begin(), w.end(), [&](const std::string& m) { return m.find("'" + id + "'") != std::string::npos; }), 1) << id;
  // Every id the drawing infers blocks its junction when vetoed: no warning for any of them.
  o.snap.veto.clear();
  for (const auto& j : all.junctions) o.snap.veto.push_back(j.id);
  r = fabricate(line_svg(figure3()), o);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->junctions.empty());
  EXPECT_TRUE(warned(*r).empty());
}

TEST(Snap, CornersWhereBothStrokesStopShortAreJoinedEndToEnd) {
  const auto f = run(line_svg({{{10, 10}, {49.8, 10}}, {{50, 10.2}, {50, 50}}, {{50, 50}, {10, 50}}, {{10, 50}, {10, 10}}}), 0.5);
  expect_clean(f);
  ASSERT_EQ(f.pieces.size(), 1u);
  ASSERT_EQ(f.junctions.size(), 1u);
  EXPECT_EQ(f.junctions[0].kind, "join-ends");
}

// A k x k grid drawn as separate strokes, each end moved along its stroke by less than gap/2.
std::vector<std::pair<Point, Point>> perturbed_grid(int k, double s, double max_shift, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-max_shift, max_shift);
  std::vector<std::pair<Point, Point>> lines;
  for (int i = 0; i <= k; ++i) {
    lines.push_back({{10 - u(rng), 10 + i * s}, {10 + k * s + u(rng), 10 + i * s}});
    lines.push_back({{10 + i * s, 10 - u(rng)}, {10 + i * s, 10 + k * s + u(rng)}});
  }
  return lines;
}

std::vector<double> piece_areas(const FabResult& f) {
  std::vector<double> a;
  for (const auto& p : f.pieces) a.push_back(p.area);
  std::sort(a.begin(), a.end());
  return a;
}

std::size_t adjacencies(const FabResult& f) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> adj;
  for (std::size_t e = 0; e < f.map.edges.size(); ++e) {
    const auto a = f.map.half_face[2 * e], b = f.map.half_face[2 * e + 1];
    if (a != 0 && b != 0) adj.insert({std::min(a, b), std::max(a, b)});
  }
  return adj.size();
}

TEST(Snap, PerturbingStrokeEndsBelowHalfTheGapKeepsPiecesAndAdjacency) {
  std::mt19937_64 rng(4);
  const double gap = 0.5;
  for (int trial = 0; trial < 40; ++trial) {
    const int k = 2 + trial % 4;
    const auto f = run(line_svg(perturbed_grid(k, 15, 0.999 * gap / 2, rng)), gap);
    expect_clean(f);
    EXPECT_EQ(f.pieces.size(), static_cast<std::size_t>(k * k)) << "trial " << trial;
    EXPECT_EQ(adjacencies(f), static_cast<std::size_t>(2 * k * (k - 1))) << "trial " << trial;
  }
}

// The same grids turned by arbitrary angles: extensions now land inside slanted chords, at points
// computed in doubles that are generally not grid points, and the strokes' own T-junctions are
// exact only up to rounding. Every junction must still close (a connector that misses its
// target by a grid step leaves the region open), so the pieces and adjacencies are those of the
// grid. Also with ends that stop exactly on the crossing stroke (no gap to close: the contact is
// in the drawing, up to double rounding).
Point turned(Point p, double angle, Point centre) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {centre.x + c * (p.x - centre.x) - s * (p.y - centre.y), centre.y + s * (p.x - centre.x) + c * (p.y - centre.y)};
}
std::vector<std::pair<Point, Point>> turned(std::vector<std::pair<Point, Point>> lines, double angle, Point centre) {
  for (auto& [a, b] : lines) a = turned(a, angle, centre), b = turned(b, angle, centre);
  return lines;
}

TEST(Snap, TurnedGridsCloseEveryJunction) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> angle(0, 2 * 3.141592653589793);
  const double gap = 0.5;
  std::size_t junctions = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int k = 2 + trial % 4;
    // Even trials: ends within gap/2 of the crossing strokes (extensions and overshoots); odd
    // trials: every end exactly on the first and last crossing strokes (T-junctions as drawn).
    auto grid = perturbed_grid(k, 15, trial % 2 == 0 ? 0.999 * gap / 2 : 0.0, rng);
    const double a = trial < 4 ? 1e-7 * (trial + 1) : angle(rng);
    const auto f = run(line_svg(turned(grid, a, {40, 40})), gap);
    expect_clean(f);
    EXPECT_EQ(f.pieces.size(), static_cast<std::size_t>(k * k)) << "trial " << trial << ", angle " << a;
    EXPECT_EQ(adjacencies(f), static_cast<std::size_t>(2 * k * (k - 1))) << "trial " << trial << ", angle " << a;
    junctions += f.junctions.size();
    if (trial % 2 == 1) {  // the contacts are drawn: with snapping off they must hold as well
      const auto g = run(line_svg(turned(grid, a, {40, 40})), 0);
      expect_clean(g);
      EXPECT_TRUE(g.junctions.empty());
      EXPECT_EQ(g.pieces.size(), static_cast<std::size_t>(k * k)) << "gap 0, trial " << trial << ", angle " << a;
    }
  }
  EXPECT_GT(junctions, 0u);
}

// The fab job turns borderline ends into one warning in its report, naming the gap and an end.
TEST(Snap, TheFabJobWarnsWhenEndsSitOnTheGap) {
  // A stroke stops exactly 0.5 mm short of another (dyadic: exact in doubles).
  const std::string svg = line_svg({{{5, 20}, {10, 20}}, {{10.5, 10}, {10.5, 30}}});
  const auto on = run(svg, 0.5);
  ASSERT_EQ(on.warnings.size(), 1u);
  EXPECT_EQ(on.warnings[0].code, "snap-borderline");
  EXPECT_NE(on.warnings[0].message.find("(10.000, 20.000)"), std::string::npos) << on.warnings[0].message;
  EXPECT_NE(fab_report_json(on).find("\"snap-borderline\""), std::string::npos);
  EXPECT_NE(fab_report_json(on).find("\"snap_borderline\":[[10.0,20.0]]"), std::string::npos);
  EXPECT_NE(fab_svg(on, false).find("id=\"snap-borderline\""), std::string::npos);
  for (double gap : {0.45, 0.55}) {
    const auto off = run(svg, gap);
    EXPECT_TRUE(off.warnings.empty()) << gap;
    EXPECT_NE(fab_report_json(off).find("\"snap_borderline\":[]"), std::string::npos) << gap;
    EXPECT_EQ(fab_svg(off, false).find("snap-borderline"), std::string::npos) << gap;
  }
}

// Contacts that are exact in the drawing (a dash running on in line with the next, a stroke
// whose end sits on another's last stretch) stay contacts when the drawing is turned, although
// the turn leaves them collinear or touching only up to rounding: the junctions of the turned
// drawing are those of the drawing as drawn, turned. (An extension computed its hit from a
// ray and a chord parallel up to rounding, and an overshoot test read the sign of a rounded
// orientation, so a turn by 1e-7 rad changed kinds and junctions: openmoji E2C3 lost a piece.)
TEST(Snap, ContactsExactAsDrawnDoNotDependOnATurn) {
  const double gap = 0.1;
  // Dashes in line with gaps of 0.0002 and 0.03; a stroke A whose last stretch meets the end of
  // a slanted stroke C standing on it 0.04 before A's end, and a stroke D 0.03 ahead of A's end.
  const std::vector<std::vector<Point>> drawn = {
      {{0, 0}, {5, 0}}, {{5.0002, 0}, {10, 0}}, {{10.03, 0}, {15, 0}},
      {{0, 10}, {5, 10}}, {{3, 12}, {4.96, 10}}, {{5.03, 7}, {5.03, 13}}};
  auto junctions = [&](double angle, Point centre) {
    auto back = [&](Point p) { return turned(p, -angle, centre); };
    std::vector<std::vector<Point>> pls = drawn;
    for (auto& pl : pls)
      for (auto& p : pl) p = turned(p, angle, centre);
    SnapOptions o;
    o.gap_mm = gap;
    const auto r = snap(strokes(pls), o);
    EXPECT_TRUE(r);
    // Kind and the connector's two ends (left first: which end a pair's junction names
    // depends on their order in the turned frame), in the drawn frame.
    std::vector<std::tuple<std::string, Point, Point>> out;
    if (r)
      for (const auto& j : r->junctions) {
        Point p = back(j.at), q = back(j.to);
        if (q.x < p.x) std::swap(p, q);
        out.emplace_back(j.kind, p, q);
      }
    std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return std::get<1>(x).x < std::get<1>(y).x; });
    return out;
  };
  const auto as_drawn = junctions(0, {0, 0});
  ASSERT_EQ(as_drawn.size(), 2u);  // the two dash gaps joined end to end; A overshoots C's end, so no extension to D
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-3.14159, 3.14159), where(-300, 300);
  for (int trial = 0; trial < 200; ++trial) {
    const double a = trial < 8 ? (trial % 2 ? -1 : 1) * std::pow(10.0, -9 + trial / 2) : angle(rng);
    const auto turned_j = junctions(a, {where(rng), where(rng)});
    ASSERT_EQ(turned_j.size(), as_drawn.size()) << "angle " << a;
    for (std::size_t k = 0; k < as_drawn.size(); ++k) {
      EXPECT_EQ(std::get<0>(turned_j[k]), std::get<0>(as_drawn[k])) << "angle " << a;
      EXPECT_LT(distance(std::get<1>(turned_j[k]), std::get<1>(as_drawn[k])), 1e-9) << "angle " << a;
      EXPECT_LT(distance(std::get<2>(turned_j[k]), std::get<2>(as_drawn[k])), 1e-9) << "angle " << a;
    }
  }
}

// Where no end is borderline, a gap changed by less than a grid step gives the same junctions:
// the report is what a caller needs to know that rounding decided nothing. Random separate
// strokes with ends at random distances around the gap, some exactly at it.
TEST(Snap, WithoutBorderlineEndsAGapWithinAGridStepGivesTheSameJunctions) {
  std::mt19937_64 rng(161);
  std::uniform_real_distribution<double> angle(0, 2 * 3.141592653589793), unit(0, 1);
  const double gap = 0.1;
  int quiet = 0, loud = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<std::pair<Point, Point>> grid;
    // A k x k grid whose strokes stop short of (or run past) the outer strokes by random
    // amounts within +-2 gap; a third of the trials put one end at exactly the gap (turned).
    const int k = 2 + trial % 3;
    const double side = 6;
    for (int i = 0; i <= k; ++i)
      for (int dir = 0; dir < 2; ++dir) {
        const double s0 = (unit(rng) * 4 - 2) * gap, s1 = trial % 3 == 0 && i == 1 ? -gap : (unit(rng) * 4 - 2) * gap;
        const double v = i * side, lo = -s0, hi = k * side + s1;
        grid.push_back(dir == 0 ? std::pair<Point, Point>{{lo, v}, {hi, v}} : std::pair<Point, Point>{{v, lo}, {v, hi}});
      }
    const auto lines = turned(grid, angle(rng), {30, 30});
    std::vector<std::vector<Point>> pls;
    for (const auto& [a, b] : lines) pls.push_back({a, b});
    auto ids = [&](double g, std::vector<Point>* borderline) {
      SnapOptions o;
      o.gap_mm = g;
      auto r = snap(strokes(pls), o);
      EXPECT_TRUE(r);
      std::vector<std::string> out;
      if (!r) return out;
      for (const auto& j : r->junctions) out.push_back(j.id + " " + j.kind);
      if (borderline) *borderline = r->borderline;
      return out;
    };
    std::vector<Point> borderline;
    const auto at_gap = ids(gap, &borderline);
    if (!borderline.empty()) {
      ++loud;
      continue;
    }
    ++quiet;
    for (double g : {gap - 0.45 * kGridQuantumMm, gap + 0.45 * kGridQuantumMm})
      EXPECT_EQ(ids(g, nullptr), at_gap) << "trial " << trial << ", gap " << g;
  }
  EXPECT_GT(quiet, 100);
  EXPECT_GT(loud, 50);
}

// An end that stops just short of a stroke, at the end of a chord longer than the gap whose far
// vertex lies on a third stroke (as in tabler's box-off icon): only the last `gap` of the stroke
// may count as an overshoot, so the end is extended every time. (The stretch was measured by
// its cut piece, whose length can round below the gap and let the far vertex's contact in.)
TEST(Snap, OnlyTheLastGapOfAStrokeCanOvershoot) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> angle(0, 2 * 3.141592653589793), len(0.3, 3), miss(0.001, 0.04);
  const double gap = 0.1;
  int extended = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double a = angle(rng);
    const Vec2 d{std::cos(a), std::sin(a)}, nrm{-d.y, d.x};
    const Point p{50, 50};              // far vertex of the end's last chord, on another stroke
    const Point e = p + len(rng) * d;   // the end
    const Point q = p + 2.0 * (nrm - d);  // the stroke comes from here
    const Point hit = e + miss(rng) * d;  // the target stroke crosses the end's line here
    const auto f = run(line_svg({{q + 2.0 * (nrm + d), p}, {hit - 2 * nrm, hit + 2 * nrm}}, {{q, p, e}}), gap);
    const bool ok = f.junctions.size() == 1 && f.junctions[0].kind == "extend";
    extended += ok;
    if (!ok) ADD_FAILURE() << "trial " << trial << ": " << f.junctions.size() << " junctions";
  }
  EXPECT_EQ(extended, 200);
}

TEST(Snap, OutputDoesNotDependOnCurveOrder) {
  std::mt19937_64 rng(9);
  auto lines = perturbed_grid(4, 12, 0.2, rng);
  auto fig = figure3();
  for (auto& l : fig) l.first = l.first + Vec2{0, 0}, l.second = l.second + Vec2{0, 0};
  const auto a = run(line_svg(lines), 0.5);
  std::vector<std::string> ids_a;
  for (const auto& j : a.junctions) ids_a.push_back(j.id);
  for (int perm = 0; perm < 5; ++perm) {
    std::shuffle(lines.begin(), lines.end(), rng);
    // Reverse some strokes too: direction must not matter either.
    for (auto& l : lines)
      if (rng() % 2) std::swap(l.first, l.second);
    const auto b = run(line_svg(lines), 0.5);
    std::vector<std::string> ids_b;
    for (const auto& j : b.junctions) ids_b.push_back(j.id);
    EXPECT_EQ(ids_a, ids_b);
    EXPECT_EQ(piece_areas(a), piece_areas(b));
    ASSERT_EQ(a.pieces.size(), b.pieces.size());
    for (std::size_t i = 0; i < a.pieces.size(); ++i) EXPECT_EQ(a.pieces[i].outer.size(), b.pieces[i].outer.size());
  }
}

TEST(Snap, JigsawsGiveOnePiecePerPiecePath) {
  const std::string dir = test::corpus_dir();
  if (dir.empty()) GTEST_SKIP() << "corpus missing";
  const std::pair<const char*, std::size_t> cases[] = {
      {"mchrisman-irregular-115.svg", 115}, {"mchrisman-deco-190-pattern.svg", 189}, {"mchrisman-deco-620-pattern.svg", 620}};
  for (const auto& [file, count] : cases) {
    auto r = fabricate(test::read_file(dir + "/lineart-jigsaw/" + file));
    ASSERT_TRUE(r) << file;
    EXPECT_EQ(r->pieces.size(), count) << file;
    EXPECT_EQ(r->map.euler_defect(), 0);
  }
}

}  // namespace
}  // namespace kerf
