// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/fabricate.h>
#include <kerf/planar_map.h>
#include <kerf/preview.h>
#include <kerf/report.h>
#include <kerf/svg.h>

#include "fab_check.h"
#include "map_check.h"
#include "test_util.h"
#include "winding.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>

namespace kerf {
namespace {

std::string doc(const std::string& body, double size_mm = 100) {
  const std::string s = std::to_string(size_mm);
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + s + "mm\" height=\"" + s + "mm\" viewBox=\"0 0 " + s +
         " " + s + "\" fill=\"none\" stroke=\"black\">" + body + "</svg>";
}

// The planar map on its own: snapping off (tests/snap_test.cpp covers it).
FabResult fab_ok(const std::string& svg, FabOptions o = {}) {
  o.snap.gap_mm = 0;
  auto r = fabricate(svg, o);
  EXPECT_TRUE(r) << (r ? "" : r.error().describe());
  return r ? std::move(r).value() : FabResult{};
}

// The invariants every map and piece set must satisfy (tests/fab_check.h). Returns the number
// of fill samples.
std::size_t expect_valid(const FabResult& f, const std::string& what = "") {
  const test::FabValidity v = test::check_fab(f, what, false);
  for (const auto& p : v.problems) ADD_FAILURE() << p;
  return v.fill_samples;
}

TEST(PlanarMap, TwoOverlappingSquaresMakeThreePieces) {
  const auto f = fab_ok(doc(R"~(<rect x="10" y="10" width="40" height="40"/><rect x="30" y="30" width="40" height="40"/>)~"));
  expect_valid(f);
  ASSERT_EQ(f.pieces.size(), 3u);
  double total = 0;
  for (const auto& p : f.pieces) total += p.area;
  EXPECT_NEAR(total, 40 * 40 * 2 - 20 * 20, 1e-6);
}

TEST(PlanarMap, CollinearOverlapsCollapseToOneEdge) {
  // Two rectangles sharing part of an edge, and a line drawn along an existing edge.
  const auto f = fab_ok(doc(R"~(<rect x="10" y="10" width="40" height="20"/><rect x="30" y="30" width="40" height="20"/>
                               <line x1="0" y1="10" x2="60" y2="10"/>)~"));
  expect_valid(f);
  EXPECT_EQ(f.pieces.size(), 2u);
  std::size_t shared = 0;
  for (const auto& e : f.map.edges) shared += f.map.sources_of(e).size() > 1;
  EXPECT_GE(shared, 2u);
}

TEST(PlanarMap, TJunctionsAndEndpointTouching) {
  // A T: the stem ends exactly on the bar, closing two pieces inside a box.
  auto f = fab_ok(doc(R"~(<rect x="10" y="10" width="80" height="80"/><line x1="50" y1="10" x2="50" y2="90"/>
                          <line x1="50" y1="50" x2="90" y2="50"/>)~"));
  expect_valid(f);
  EXPECT_EQ(f.pieces.size(), 3u);
  // Two triangles touching at one vertex only.
  f = fab_ok(doc(R"~(<polygon points="10,10 50,50 10,50"/><polygon points="50,50 90,50 90,90"/>)~"));
  expect_valid(f);
  EXPECT_EQ(f.pieces.size(), 2u);
  EXPECT_EQ(f.map.components, 1u);
}

TEST(PlanarMap, DuplicatedCurvesAndZeroLengthSegments) {
  const auto f = fab_ok(doc(R"~(<circle cx="50" cy="50" r="20"/><circle cx="50" cy="50" r="20"/>
                               <path d="M50 30 L50 30 L50 30"/>)~"));
  expect_valid(f);
  ASSERT_EQ(f.pieces.size(), 1u);
  for (const auto& e : f.map.edges) EXPECT_EQ(f.map.sources_of(e).size(), 2u);
  // An inscribed polygon within 1 µm of the circle: the area deficit is below tolerance × perimeter.
  EXPECT_NEAR(f.pieces[0].area, 3.14159265358979 * 400, 0.001 * 2 * 3.1416 * 20);
}

TEST(PlanarMap, SelfIntersectingCubicLoop) {
  const auto f = fab_ok(doc(R"~(<path d="M10 50 C 90 0 90 100 10 50 M 20 20 C 100 60 0 60 80 20"/>)~"));
  expect_valid(f);
  EXPECT_GE(f.pieces.size(), 1u);
}

TEST(PlanarMap, TangentCircles) {
  const auto f = fab_ok(doc(R"~(<circle cx="30" cy="50" r="20"/><circle cx="70" cy="50" r="20"/><circle cx="50" cy="50" r="40"/>)~"));
  expect_valid(f);
  // Two circles touching each other at (50,50) and touching the big one at (10,50) and (90,50).
  EXPECT_EQ(f.pieces.size(), 4u);
}

// n lines through the origin inside `frame`: line i at angle pi (i + phase) / n, half-length r,
// with end points exactly opposite (on a 2^-10 mm grid), so every line passes exactly through
// the origin.
std::string star_svg(const std::string& frame, int n, double r, double phase) {
  std::string body = frame;
  for (int i = 0; i < n; ++i) {
    const double a = 3.14159265358979 * (i + phase) / n;
    const double x = std::ldexp(std::round(std::ldexp(r * std::cos(a), 10)), -10);
    const double y = std::ldexp(std::round(std::ldexp(r * std::sin(a), 10)), -10);
    body += "<line x1=\"" + std::to_string(x) + "\" y1=\"" + std::to_string(y) + "\" x2=\"" + std::to_string(-x) + "\" y2=\"" +
            std::to_string(-y) + "\"/>";
  }
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"200mm\" height=\"200mm\" viewBox=\"-100 -100 200 200\" "
         "fill=\"none\" stroke=\"black\">" + body + "</svg>";
}

TEST(PlanarMap, ThousandLinesThroughOnePoint) {
  auto r = fabricate(star_svg(R"~(<rect x="-100" y="-100" width="200" height="200"/>)~", 1000, 90, 0));
  ASSERT_TRUE(r) << r.error().describe();
  expect_valid(*r, "star");
  // The lines end inside the box, so the star's 2n wedges are open at their outer ends: the star
  // is one dangling group and the box stays one piece.
  EXPECT_EQ(r->pieces.size(), 1u);
  std::size_t dangling = 0;
  for (const auto& rem : r->removed) dangling += rem.kind == "dangling-edges";
  EXPECT_EQ(dangling, 1u);  // one connected star
}

TEST(PlanarMap, StarClosedByACircleHasTwoWedgesPerLine) {
  const int n = 200;
  auto r = fabricate(star_svg(R"~(<circle cx="0" cy="0" r="80"/>)~", n, 95, 0.5));
  ASSERT_TRUE(r) << r.error().describe();
  expect_valid(*r, "closed star");
  EXPECT_EQ(r->pieces.size(), static_cast<std::size_t>(2 * n));
  double total = 0;
  for (const auto& p : r->pieces) total += p.area;
  EXPECT_NEAR(total, 3.14159265358979 * 80 * 80, 1.0);  // flattening at 1 µm
}

// Seeded uniform doubles in [0, 1), 53 bits each, the same on every platform (a 64-bit linear
// congruential generator, Knuth's MMIX constants): the tests below build their inputs from it.
struct Lcg {
  std::uint64_t state;
  double unit() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1p-53;
  }
};

// Lines through one point, each end moved by up to `jitter` mm: they cross pairwise in a crowd
// around the point, hundreds of crossing pixels in one cell of the hot-pixel index, which then
// splits its crowded cells (src/planar_map.cpp, HotIndex). A pixel the finer cells missed would
// leave an edge passing through another vertex's pixel, which the exact check below finds.
TEST(PlanarMap, CrowdedCrossingsNearOnePointAreAllSnapped) {
  for (const double jitter : {1e-3, 1e-5}) {
    Linework lw;
    lw.tolerance_mm = 0.001;
    Lcg rng{12345};
    auto u = [&] { return 2 * rng.unit() - 1; };  // in [-1, 1)
    const int n = 300;
    for (int i = 0; i < n; ++i) {
      const double t = 3.14159265358979 * (i + 0.5) / n;
      Polyline pl;
      pl.curve = static_cast<std::uint32_t>(i);
      pl.points = {{50 + 48 * std::cos(t) + jitter * u(), 50 + 48 * std::sin(t) + jitter * u()},
                   {50 - 48 * std::cos(t) + jitter * u(), 50 - 48 * std::sin(t) + jitter * u()}};
      pl.provenance = {{0, 0.0}, {0, 1.0}};
      lw.polylines.push_back(pl);
    }
    PlanarMapStats st;
    auto m = build_planar_map(lw, {}, &st);
    ASSERT_TRUE(m) << m.error().describe();
    EXPECT_GT(st.crossings, 40000u);  // nearly every pair crosses (n (n - 1) / 2 = 44,850)
    EXPECT_EQ(m->euler_defect(), 0);
    const auto v = test::validate_map_edges(*m);
    EXPECT_TRUE(v.problems.empty()) << "jitter " << jitter << ": " << (v.problems.empty() ? "" : v.problems.front());
  }
}

// Long slanted wavy strokes among small closed blobs: the strokes' monotone chains are far
// longer than the blobs', so the broad phase pairs pieces of them (src/planar_map.cpp, Chains),
// and most rerouted chords take the crossing check's per-pair path. Every proper crossing of
// two chords must be found: the count is compared with a brute-force count over all chord
// pairs (coordinates on a 2^-10 mm grid, so rounding to the map's grid is exact), and the map
// is checked exactly.
TEST(PlanarMap, LongSlantedStrokesAmongBlobsFindEveryCrossing) {
  Linework lw;
  lw.tolerance_mm = 0.001;
  Lcg rng{4242};
  auto u = [&] { return rng.unit(); };
  auto on_grid = [](double v) { return std::round(v * 1024) / 1024; };
  std::uint32_t curve = 0;
  for (int s = 0; s < 40; ++s) {  // strokes ~100-200 mm long, two or three waves
    Polyline pl;
    pl.curve = curve++;
    const double x0 = 150 * u(), y0 = 150 * u(), ang = 6.283185307179586 * u(), len = 100 + 100 * u(), amp = 1 + 3 * u(), waves = 2 + u();
    for (int k = 0; k <= 160; ++k) {
      const double t = len * k / 160, off = amp * std::sin(waves * 6.283185307179586 * k / 160);
      pl.points.push_back({on_grid(x0 + t * std::cos(ang) - off * std::sin(ang)), on_grid(y0 + t * std::sin(ang) + off * std::cos(ang))});
      pl.provenance.push_back({static_cast<std::uint32_t>(k == 0 ? 0 : k - 1), k == 0 ? 0.0 : 1.0});
    }
    lw.polylines.push_back(pl);
  }
  for (int b = 0; b < 240; ++b) {  // blobs of radius 1-4 mm
    Polyline pl;
    pl.curve = curve++;
    pl.closed = true;
    const double cx = 150 * u(), cy = 150 * u(), r = 1 + 3 * u();
    for (int k = 0; k <= 32; ++k) {
      const double a = 6.283185307179586 * (k % 32) / 32;
      pl.points.push_back({on_grid(cx + r * std::cos(a)), on_grid(cy + r * std::sin(a))});
      pl.provenance.push_back({static_cast<std::uint32_t>(k == 0 ? 0 : k - 1), k == 0 ? 0.0 : 1.0});
    }
    lw.polylines.push_back(pl);
  }
  // Brute force: chords in grid units, sorted by their left end, every pair overlapping in x.
  struct C {
    test::GP a, b;
  };
  std::vector<C> cs;
  const auto grid = [](Point p) { return test::GP{std::llround(p.x / kGridQuantumMm), std::llround(p.y / kGridQuantumMm)}; };
  for (const Polyline& pl : lw.polylines)
    for (std::size_t k = 1; k < pl.points.size(); ++k) {
      const test::GP a = grid(pl.points[k - 1]), b = grid(pl.points[k]);
      if (!(a == b)) cs.push_back(b < a ? C{b, a} : C{a, b});
    }
  std::sort(cs.begin(), cs.end(), [](const C& x, const C& y) { return x.a < y.a; });
  std::size_t crossings = 0;
  for (std::size_t i = 0; i < cs.size(); ++i)
    for (std::size_t j = i + 1; j < cs.size() && cs[j].a.x <= cs[i].b.x; ++j) {
      const int o1 = test::sgn(test::orient3(cs[i].a, cs[i].b, cs[j].a)), o2 = test::sgn(test::orient3(cs[i].a, cs[i].b, cs[j].b));
      const int o3 = test::sgn(test::orient3(cs[j].a, cs[j].b, cs[i].a)), o4 = test::sgn(test::orient3(cs[j].a, cs[j].b, cs[i].b));
      crossings += o1 * o2 < 0 && o3 * o4 < 0;
    }
  PlanarMapStats st;
  auto m = build_planar_map(lw, {}, &st);
  ASSERT_TRUE(m) << m.error().describe();
  ASSERT_GT(crossings, 300u);  // the input must exercise the pair search
  EXPECT_EQ(st.crossings, crossings);
  EXPECT_EQ(m->euler_defect(), 0);
  const auto v = test::validate_map_edges(*m);
  EXPECT_TRUE(v.problems.empty()) << (v.problems.empty() ? "" : v.problems.front());
}

// Overlapping chords along three lines, each end moved by up to a grid step: iterated snap
// rounding reroutes them through the same pixels into the same fragments, which the map
// queries once each (FragmentMemo, src/planar_map.cpp). A wrong reused answer would leave
// fragments crossing or passing through other vertices' pixels, which the exact check finds.
TEST(PlanarMap, NearCollinearChordsAGridStepApartMakeAValidMap) {
  Linework lw;
  lw.tolerance_mm = 0.001;
  Lcg rng{777};
  auto u = [&] { return rng.unit(); };
  for (int i = 0; i < 400; ++i) {
    const double y = 10.0 * (1 + i % 3), a = std::floor(40 * u()), b = a + 1 + std::floor((49 - a) * u());
    Polyline pl;
    pl.curve = static_cast<std::uint32_t>(i);
    pl.points = {{a + 2e-6 * (u() - 0.5), y + 2e-6 * (u() - 0.5)}, {b + 2e-6 * (u() - 0.5), y + 2e-6 * (u() - 0.5)}};
    pl.provenance = {{0, 0.0}, {0, 1.0}};
    lw.polylines.push_back(pl);
  }
  PlanarMapStats st;
  auto m = build_planar_map(lw, {}, &st);
  ASSERT_TRUE(m) << m.error().describe();
  // Ends lie within a quarter grid step of other chords here and there (contacts, split before
  // rounding), and the fragments rerouted along the three lines are shared by many chords.
  EXPECT_GT(st.contacts, 0u);
  EXPECT_GT(st.fragments, 2 * m->edges.size());
  EXPECT_EQ(m->euler_defect(), 0);
  const auto v = test::validate_map_edges(*m);
  EXPECT_TRUE(v.problems.empty()) << (v.problems.empty() ? "" : v.problems.front());
  // Every chord is still covered by the edges that name it: its sources span [0, 1].
  std::vector<double> covered(lw.polylines.size(), 0);
  for (const MapEdge& e : m->edges)
    for (const EdgeSource& s : m->sources_of(e)) covered[s.curve] += std::abs(s.t1 - s.t0);
  for (std::size_t i = 0; i < covered.size(); ++i) EXPECT_NEAR(covered[i], 1.0, 1e-9) << "chord " << i;
}

// A brick wall with every brick drawn on its own (a closed rectangle; shared edges drawn twice):
// each brick's corner lies on the edge of a brick in the next row, a T-junction as drawn. Turned
// and moved, its corners land off those edges by rounding noise (~1e-14 mm) and the grid
// rounds corners and edge ends independently. Without splitting chords at their contacts as
// drawn, a rounded edge missed a corner's pixel about one time in three (two edges a grid step
// apart meeting at one end: a hairline channel into the neighbouring face), or crossed the
// corner's other edges beside it (a sliver triangle): 3 of 40 turns passed.
Linework brick_wall(double turn, Point centre, Vec2 move) {
  Linework lw;
  lw.tolerance_mm = 0.001;
  const double c = std::cos(turn), s = std::sin(turn);
  auto place = [&](Point p) { return Point{centre.x + c * (p.x - centre.x) - s * (p.y - centre.y) + move.x, centre.y + s * (p.x - centre.x) + c * (p.y - centre.y) + move.y}; };
  const double w = 10.3, h = 4.1;
  for (int row = 0; row < 6; ++row) {
    const double x0 = row % 2 ? w / 2 : 0;
    for (int k = 0; k < (row % 2 ? 4 : 5); ++k) {
      Polyline pl;
      pl.curve = static_cast<std::uint32_t>(lw.polylines.size());
      pl.closed = true;
      const double x = x0 + k * w, y = row * h;
      for (Point p : {Point{x, y}, Point{x + w, y}, Point{x + w, y + h}, Point{x, y + h}, Point{x, y}}) pl.points.push_back(place(p));
      pl.provenance = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {3, 1}};
      lw.polylines.push_back(pl);
    }
  }
  return lw;
}

TEST(PlanarMap, ContactsAsDrawnSurviveTurnsAndMoves) {
  auto shape = [](const PlanarMap& m) {  // vertex, edge and face counts, and the bounded faces' areas, sorted
    std::vector<double> areas;
    for (std::size_t f = 1; f < m.faces.size(); ++f) {
      double a = 0;
      for (const auto& cyc : m.faces[f].cycles) a += cycle_area(m, cyc);
      areas.push_back(a);
    }
    std::sort(areas.begin(), areas.end());
    return std::tuple{m.vertices.size(), m.edges.size(), areas};
  };
  PlanarMapStats st;
  const auto flat = build_planar_map(brick_wall(0, {0, 0}, {0, 0}), {}, &st);
  ASSERT_TRUE(flat);
  // Every T-junction, found: where the rows meet (5 times) 5 corners of the odd row lie on
  // edges of the even row and 4 of the even row on edges of the odd row.
  EXPECT_EQ(st.contacts, 45u);
  const auto [v0, e0, a0] = shape(*flat);
  ASSERT_EQ(a0.size(), 27u);  // one face per brick
  for (double a : a0) EXPECT_NEAR(a, 10.3 * 4.1, 28.8 * kGridQuantumMm);  // corners rounded to the grid
  Lcg rng{4242};
  for (int k = 0; k < 40; ++k) {
    const double turn = k % 4 == 3 ? 6.283 * rng.unit() : std::pow(10.0, -9 + 9 * rng.unit());
    const Point centre{1000 * rng.unit() - 500, 1000 * rng.unit() - 500};
    const Vec2 move{2000 * rng.unit() - 1000, 2000 * rng.unit() - 1000};
    const auto m = build_planar_map(brick_wall(turn, centre, move), {}, &st);
    ASSERT_TRUE(m) << m.error().describe();
    char what[96];
    std::snprintf(what, sizeof what, "turned by %.6g rad about (%.1f, %.1f)", turn, centre.x, centre.y);
    EXPECT_EQ(st.contacts, 45u) << what;
    EXPECT_EQ(m->euler_defect(), 0) << what;
    for (const auto& p : test::validate_map_edges(*m).problems) ADD_FAILURE() << what << ": " << p;
    const auto [v, e, a] = shape(*m);
    EXPECT_EQ(v, v0) << what;
    EXPECT_EQ(e, e0) << what;
    EXPECT_EQ(a.size(), a0.size()) << what;
    for (std::size_t i = 0; i < std::min(a.size(), a0.size()); ++i) EXPECT_NEAR(a[i], a0[i], 2 * 28.8 * kGridQuantumMm) << what;
  }
}

TEST(PlanarMap, ScaleInvariantPieceCounts) {
  const std::string art = R"~(<circle cx="50" cy="50" r="30"/><rect x="30" y="20" width="40" height="60"/>
                              <path d="M10 90 C 40 10 60 10 90 90 Z"/><line x1="0" y1="50" x2="100" y2="50"/>)~";
  const auto normal = fab_ok(doc(art));
  expect_valid(normal, "100 mm");
  for (const std::string& size : {std::string("0.01mm"), std::string("10000mm")}) {
    const std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + size + "\" height=\"" + size +
                            "\" viewBox=\"0 0 100 100\" fill=\"none\" stroke=\"black\">" + art + "</svg>";
    FabOptions o;
    o.flatten_tolerance_mm = size == "0.01mm" ? 1e-6 : 1e-3;
    const auto f = fab_ok(svg, o);
    expect_valid(f, size);
    EXPECT_EQ(f.pieces.size(), normal.pieces.size()) << size;
  }
}

TEST(PlanarMap, OrientationAndHolesAreExplicit) {
  // A ring with an island in its hole: the island is its own piece.
  const auto f = fab_ok(doc(R"~(<circle cx="50" cy="50" r="40"/><circle cx="50" cy="50" r="25"/><rect x="40" y="40" width="20" height="20"/>)~"));
  expect_valid(f);
  ASSERT_EQ(f.pieces.size(), 3u);
  std::size_t with_hole = 0;
  for (const auto& p : f.pieces) {
    EXPECT_GT(ring_area(p.outer), 0);
    for (const auto& h : p.holes) EXPECT_LT(ring_area(h), 0);
    with_hole += !p.holes.empty();
  }
  EXPECT_EQ(with_hole, 2u);
}

TEST(PlanarMap, RunsNameTheBoundingCurves) {
  const auto f = fab_ok(doc(R"~(<rect id="box" x="10" y="10" width="80" height="80"/><path id="cut" d="M 0 50 C 30 20 70 80 100 50"/>)~"));
  expect_valid(f);
  ASSERT_EQ(f.pieces.size(), 2u);
  for (const auto& p : f.pieces) {
    ASSERT_EQ(p.curves.size(), 2u);
    EXPECT_EQ(f.art.curves[p.curves[0]].id, "box#0");
    EXPECT_EQ(f.art.curves[p.curves[1]].id, "cut#0");
    // Two runs on the box and one on the cut; the cut's run spans the part inside the box.
    std::size_t on_cut = 0;
    for (const auto& r : p.runs)
      if (f.art.curves[r.curve].id == "cut#0") {
        ++on_cut;
        EXPECT_GT(std::abs(r.t1 - r.t0), 0.7);
        EXPECT_LT(std::abs(r.t1 - r.t0), 0.9);
      }
    EXPECT_EQ(on_cut, 1u);
  }
}

// Runs and trimmed Béziers follow the polygon (tests/fab_check.h).
void expect_curves_follow_polygon(const FabResult& f, const std::string& what = "") {
  test::FabValidity v;
  test::check_curves_follow_polygon(f, what, v);
  for (const auto& p : v.problems) ADD_FAILURE() << p;
}

// Where snapping joined a stroke to a curve, the connector is its own straight run: the stroke's
// last Bézier is not stretched to the connector's far end.
TEST(PlanarMap, TrimmedBeziersKeepSnapConnectorsStraight) {
  FabOptions o;
  o.snap.gap_mm = 0.5;
  auto r = fabricate(doc(R"~(<rect x="0" y="0" width="50" height="50"/><path d="M 0.4 25 C 20 5 30 45 49.6 25"/>)~"), o);
  ASSERT_TRUE(r);
  expect_valid(*r);
  ASSERT_EQ(r->junctions.size(), 2u);
  ASSERT_EQ(r->pieces.size(), 2u);
  expect_curves_follow_polygon(*r);
  std::size_t connector_runs = 0;
  for (const auto& p : r->pieces)
    for (const kerf::Run& run : p.runs)
      if (run.connector) {
        ++connector_runs;
        EXPECT_EQ(run.t0, run.t1);
        EXPECT_EQ(run.vertex_count, 2u);
      }
  EXPECT_EQ(connector_runs, 4u);  // two connectors, each bounding both pieces
}

TEST(PlanarMap, TrimmedBeziersMeetAtIdenticalPointsAndFollowThePolygon) {
  const auto f = fab_ok(doc(R"~(<circle cx="50" cy="50" r="35"/><path d="M 0 40 C 30 10 70 90 100 45"/><ellipse cx="50" cy="55" rx="10" ry="20"/>)~"));
  expect_valid(f);
  expect_curves_follow_polygon(f);
}

TEST(PlanarMap, FillFollowsTopmostFilledShape) {
  const auto f = fab_ok(doc(R"~(<rect x="10" y="10" width="60" height="60" fill="red"/><circle cx="60" cy="60" r="25" fill="blue"/>
                               <path d="M 80 5 L 95 5 L 95 20 Z" fill="none"/>
                               <path fill-rule="evenodd" fill="green" d="M 5 80 h 20 v 15 h -20 z M 10 84 h 10 v 7 h -10 z"/>)~"));
  expect_valid(f);
  std::size_t red = 0, blue = 0, none = 0, green = 0;
  for (const auto& p : f.pieces) {
    if (!p.fill) ++none;
    else if (p.fill->r == 255) ++red;
    else if (p.fill->b == 255) ++blue;
    else ++green;
  }
  EXPECT_EQ(red, 1u);    // the square minus the disc
  EXPECT_EQ(blue, 2u);   // the disc inside and outside the square, on top
  EXPECT_EQ(none, 2u);   // the unfilled triangle, and the even-odd hole
  EXPECT_EQ(green, 1u);
  FabOptions o;
  o.pieces.filled_only = true;
  EXPECT_EQ(fab_ok(doc(R"~(<rect x="10" y="10" width="60" height="60" fill="red"/><path d="M 80 5 L 95 5 L 95 20 Z" fill="none"/>)~"), o).pieces.size(), 1u);
}

// The seed system's icons lost their pieces where a filled subpath was left open: the region SVG
// fills is bounded by the closing line, so that line is a cut.
TEST(PlanarMap, FilledOpenSubpathIsBoundedByItsClosingLine) {
  const auto f = fab_ok(doc(R"~(<rect x="0" y="0" width="50" height="50"/>
                               <path fill="red" stroke="none" d="M 10 10 L 40 10 L 40 40 L 10 40"/>)~"));
  expect_valid(f);
  ASSERT_EQ(f.pieces.size(), 2u);
  const Piece& red = f.pieces[0].fill ? f.pieces[0] : f.pieces[1];
  const Piece& rest = f.pieces[0].fill ? f.pieces[1] : f.pieces[0];
  ASSERT_TRUE(red.fill.has_value());
  EXPECT_EQ(red.fill->hex(), "#ff0000");
  EXPECT_NEAR(red.area, 900, 1e-6);
  EXPECT_FALSE(rest.fill.has_value());
  EXPECT_NEAR(rest.area, 2500 - 900, 1e-6);
  ASSERT_EQ(rest.holes.size(), 1u);
  EXPECT_TRUE(std::any_of(f.art.warnings.begin(), f.art.warnings.end(), [](const Warning& w) { return w.code == "implied-close"; }));
}

TEST(PlanarMap, SanitizeRemovesTailsAndTinyFacesAndReportsThem) {
  // A box with an overshooting cut (tails), and a tiny triangle where three lines nearly meet.
  const std::string art = R"~(<rect x="10" y="10" width="80" height="80"/>
      <line x1="5" y1="50" x2="95" y2="50.2"/>
      <line x1="50" y1="10" x2="50.1" y2="90"/><line x1="49" y1="49" x2="52" y2="52.4"/>)~";
  const auto raw = fab_ok(doc(art));
  expect_valid(raw, "raw");
  FabOptions o;
  o.sanitize.min_area_mm2 = 0.5;
  const auto clean = fab_ok(doc(art), o);
  expect_valid(clean, "sanitized");
  EXPECT_EQ(clean.pieces.size(), 4u);
  EXPECT_GT(raw.pieces.size(), clean.pieces.size());
  bool tail = false, small = false;
  for (const auto& r : clean.removed) {
    tail |= r.kind == "dangling-edges" && r.size > 0;
    small |= r.kind == "small-piece" && r.size < 0.5 && r.merged;
    EXPECT_FALSE(r.curves.empty());
  }
  EXPECT_TRUE(tail);
  EXPECT_TRUE(small);
  for (const auto& p : clean.pieces) EXPECT_GE(p.area, 0.5);
  // Thin pieces: a 0.05 mm sliver between two nearly coincident lines.
  o = FabOptions{};
  o.sanitize.min_width_mm = 0.2;
  const auto thin = fab_ok(doc(R"~(<rect x="10" y="10" width="80" height="80"/><line x1="10" y1="50" x2="90" y2="50"/><line x1="10" y1="50.05" x2="90" y2="50.05"/>)~"), o);
  expect_valid(thin, "thin");
  EXPECT_EQ(thin.pieces.size(), 2u);
}

// A thin shape drawn as one closed curve is no sliver, even where stretches of the curve shorter
// than the sliver width in all are not on its boundary: a closing segment of 10⁻¹³ mm that
// collapses on the grid, as relative coordinates that add back to the start with rounding error
// leave (a world map lost 653 islands to it); such a step inside the curve; a loop 0.02 mm round
// where the curve crosses itself at one end (simple-icons' elsevier has dozens). An open stroke
// that crosses itself and encloses a loop as thin, its tails 2 mm, is bounded by part of its
// curve: that loop is a sliver, as is the crossing's tiny loop.
TEST(PlanarMap, SanitizeKeepsAThinShapeDrawnAsOneClosedCurve) {
  FabOptions o;
  o.sanitize.sliver_width_mm = 0.1;
  const auto f = fab_ok(doc(R"~(<path d="M 10 10 L 15 10 L 15 10.05 L 10 10.05 Z"/>
      <path d="M 10 20 L 15 20 L 15 20.05 L 10 20.05 L 10 20.0000000000001 Z"/>
      <path d="M 10 30 L 12 30 L 12.0000000000001 30 L 15 30 L 15 30.05 L 10 30.05 Z"/>
      <path d="M 9 40 L 15 40 L 15 40.05 L 10 40.05 L 10 39"/>
      <path d="M 10 50 L 15 50 L 15 50.04 L 15.0004 50.05 L 15.0004 50.04 L 15 50.05 L 10 50.05 Z"/>)~"), o);
  expect_valid(f);
  ASSERT_EQ(f.pieces.size(), 4u);
  for (const Piece& p : f.pieces) EXPECT_NEAR(p.area, 0.25, 1e-5);
  std::vector<std::string> slivers;
  for (const auto& r : f.removed)
    if (r.kind == "sliver") {
      ASSERT_EQ(r.curves.size(), 1u);
      slivers.push_back(f.art.curves[r.curves[0]].id);
    }
  std::sort(slivers.begin(), slivers.end());
  EXPECT_EQ(slivers, (std::vector<std::string>{"svg/path[4]#0", "svg/path[5]#0"}));
}

// An island of two small faces inside a big one, the inner face the larger, with the longer
// boundary: the outer ring merges into it first, and then no neighbour is left to the inner face
// but its own group. It must not be reported dropped into the outside (it is not: the edges
// around the island stay); the island, one face in the next round, merges into the big one.
TEST(PlanarMap, SanitizeReportsAnIslandOfMergedFacesAsMerged) {
  FabOptions o;
  o.sanitize.min_area_mm2 = 450;
  const auto f = fab_ok(doc(R"~(<rect x="0" y="0" width="100" height="100"/><rect x="40" y="40" width="20" height="20"/>
      <path d="M41 41 H59 V59 H57 V45 H55 V59 H53 V45 H51 V59 H49 V45 H47 V59 H45 V45 H43 V59 H41 Z"/>)~"), o);
  expect_valid(f);
  ASSERT_EQ(f.pieces.size(), 1u);
  EXPECT_NEAR(f.pieces[0].area, 10000, 1e-6);
  std::size_t pieces = 0;
  for (const auto& r : f.removed)
    if (r.kind == "small-piece") {
      ++pieces;
      EXPECT_TRUE(r.merged) << "at " << r.at.x << "," << r.at.y << ", area " << r.size;
    }
  EXPECT_EQ(pieces, 2u);  // the ring (188 mm²), then the island (400 mm²)
}

TEST(PlanarMap, OutputIsDeterministic) {
  const std::string svg = doc(R"~(<circle cx="50" cy="50" r="30"/><path d="M0 0 C 100 30 0 70 100 100"/><rect x="20" y="45" width="60" height="10"/>)~");
  // Byte-identical apart from the measured stage timings.
  auto without_timings = [](const FabResult& f) {
    auto j = nlohmann::json::parse(fab_report_json(f));
    j["stats"].erase("timings_ms");
    return j.dump();
  };
  const std::string a = without_timings(fab_ok(svg)), b = without_timings(fab_ok(svg));
  EXPECT_TRUE(a == b);
  EXPECT_GT(a.size(), 1000u);
}

TEST(PlanarMap, RandomCurveSetsSatisfyTheInvariants) {
  test::CurveGen gen(77);
  for (int round = 0; round < 30; ++round) {
    std::string body;
    const int n = 3 + gen.pick(12);
    for (int i = 0; i < n; ++i) {
      const auto s = gen.next();
      auto P = [&](Point p) { return std::to_string(50 + p.x * 0.4) + " " + std::to_string(50 + p.y * 0.4); };
      body += "<path d=\"M" + P(s.p[0]) + (s.degree() == 1 ? " L" + P(s.p[1]) : s.degree() == 2 ? " Q" + P(s.p[1]) + " " + P(s.p[2]) : " C" + P(s.p[1]) + " " + P(s.p[2]) + " " + P(s.p[3])) + (gen.pick(2) ? "Z" : "") + "\"/>";
    }
    auto f = fab_ok(doc(body));
    expect_valid(f, "round " + std::to_string(round));
  }
}

TEST(PlanarMap, HexagonalJigsawHasItsPieces) {
  const std::string dir = test::corpus_dir();
  if (dir.empty()) GTEST_SKIP() << "corpus missing";
  const std::string text = test::read_file(dir + "/lineart-jigsaw/jigsawR-hexagonal_puzzle.svg");
  const auto f = fab_ok(text);
  expect_valid(f, "hexagonal");
  // A hexagonal puzzle of 6 rings: 1 + 6 + 12 + 18 + 24 + 30 = 91 pieces.
  EXPECT_EQ(f.pieces.size(), 91u);
}

TEST(PlanarMap, JigsawWithEveryEdgeDrawnTwiceCollapsesDuplicates) {
  const std::string dir = test::corpus_dir();
  if (dir.empty()) GTEST_SKIP() << "corpus missing";
  const std::string text = test::read_file(dir + "/lineart-jigsaw/mchrisman-irregular-115.svg");
  const auto f = fab_ok(text);
  expect_valid(f, "irregular-115");
  // One piece per piece path: the shared boundaries, drawn once by each neighbour, coincide on
  // the grid and collapse to single edges carrying both curves.
  EXPECT_EQ(f.pieces.size(), 115u);
  std::size_t shared = 0;
  for (const auto& e : f.map.edges) shared += f.map.sources_of(e).size() >= 2;
  EXPECT_GT(shared, f.map.edges.size() / 2);
  // Each piece's outer ring is one run along its own closed path.
  std::size_t single_run = 0;
  for (const auto& p : f.pieces) {
    EXPECT_GE(p.curves.size(), 2u);
    single_run += p.runs.size() == 1;
  }
  EXPECT_EQ(single_run, f.pieces.size());
}

Polyline chord(std::uint32_t curve, Point a, Point b) {
  Polyline p;
  p.curve = curve;
  p.points = {a, b};
  p.provenance = {{0, 0}, {0, 1}};
  return p;
}

// n horizontal and n vertical lines: exactly n^2 proper crossings.
Linework line_grid(int n) {
  Linework lw;
  lw.tolerance_mm = 0.001;
  for (int i = 0; i < n; ++i) {
    const double c = 0.1 * i + 0.05, len = 0.1 * n;
    lw.polylines.push_back(chord(static_cast<std::uint32_t>(2 * i), {0, c}, {len, c}));
    lw.polylines.push_back(chord(static_cast<std::uint32_t>(2 * i + 1), {c, 0}, {c, len}));
  }
  return lw;
}

// The same corner computed twice may differ by rounding noise and still fall on either side of a
// pixel side: within 1/256 of a grid step of each other there, the two share the lesser grid
// point (step 1). Farther apart they stay two vertices, which a contact (each within a quarter
// step of the other's chord, step 3) joins by an edge of one grid step; farther still, nothing
// joins them. In either input order.
TEST(PlanarMap, CoincidentVerticesOnAPixelSideShareAGridPoint) {
  const double q = kGridQuantumMm;
  for (const double apart : {1e-9, 1e-6, 1.0 / 300, 1.0 / 200, 0.01, 0.2, 0.3, 0.45}) {  // grid steps, across the side
    for (const bool reversed : {false, true}) {
      // Two chords from different far ends to "one" corner at x = (k + 1/2) q, straddling the side.
      const double side = (123456 + 0.5) * q, y = 7.25;
      Linework lw;
      lw.tolerance_mm = 0.001;
      lw.polylines.push_back(chord(0, {side - 3, y + 1}, {side - apart * q / 2, y}));
      lw.polylines.push_back(chord(1, {side + apart * q / 2, y}, {side + 2, y - 3}));
      if (reversed) std::swap(lw.polylines[0], lw.polylines[1]);
      PlanarMapStats st;
      const auto m = build_planar_map(lw, {}, &st);
      ASSERT_TRUE(m);
      const bool shared = apart <= 1.0 / 256, joined = apart <= 0.25;
      EXPECT_EQ(m->vertices.size(), shared ? 3u : 4u) << apart << " steps apart";
      EXPECT_EQ(m->components, joined ? 1u : 2u) << apart << " steps apart";
      EXPECT_EQ(st.contacts, shared || !joined ? 0u : 2u) << apart << " steps apart";
      EXPECT_EQ(m->euler_defect(), 0);
    }
  }
}

TEST(PlanarMap, WorkLimitsAreExactAndRefusedWithLimitExceeded) {
  // Each limit accepts a drawing that reaches it exactly and refuses one step more, with
  // LimitExceeded naming what overflowed; measured on inputs that reach each: crossings on a
  // grid of lines, box pairs on parallel diagonals, fragments on near-collinear chords.
  Linework parallel;
  for (int i = 0; i < 60; ++i)
    parallel.polylines.push_back(chord(static_cast<std::uint32_t>(i), {0, 1e-3 * i}, {10, 10 + 1e-3 * i}));
  Linework collinear;  // chords along one line, each a few nanometres off it: snap rounding reroutes them
  for (int i = 0; i < 40; ++i) {
    const double off = 3e-6 * ((i * 7) % 5), x0 = 0.1 * (i % 7);
    collinear.polylines.push_back(chord(static_cast<std::uint32_t>(i), {x0, off}, {x0 + 5, 1e-5 * (i % 3) - off}));
  }
  struct Case {
    const char* name;
    Linework lw;
    std::size_t PlanarMapOptions::*limit;
    std::size_t PlanarMapStats::*measure;
    const char* says;
  };
  for (Case& c : std::vector<Case>{{"grid", line_grid(30), &PlanarMapOptions::max_crossings, &PlanarMapStats::crossings, "crossings"},
                                   {"parallel", parallel, &PlanarMapOptions::max_candidate_pairs, &PlanarMapStats::candidate_pairs, "pairs"},
                                   {"collinear", collinear, &PlanarMapOptions::max_fragments, &PlanarMapStats::fragments, "fragments"}}) {
    PlanarMapStats st;
    ASSERT_TRUE(build_planar_map(c.lw, {}, &st)) << c.name;
    const std::size_t reached = st.*c.measure;
    ASSERT_GT(reached, 10u) << c.name << ": the input must exercise the limit";
    PlanarMapOptions o;
    o.*c.limit = reached;
    EXPECT_TRUE(build_planar_map(c.lw, o)) << c.name << ": at the limit";
    o.*c.limit = reached - 1;
    auto r = build_planar_map(c.lw, o);
    ASSERT_FALSE(r) << c.name << ": beyond the limit";
    EXPECT_EQ(r.error().kind, ErrorKind::LimitExceeded);
    EXPECT_NE(r.error().message.find(c.says), std::string::npos) << r.error().message;
  }
  PlanarMapStats st;
  ASSERT_TRUE(build_planar_map(line_grid(30), {}, &st));
  EXPECT_EQ(st.crossings, 900u);
}

TEST(PlanarMap, RejectsBadQuantum) {
  Linework lw;
  PlanarMapOptions o;
  o.quantum_mm = 0.3;
  EXPECT_FALSE(build_planar_map(lw, o));
  o.quantum_mm = 1.0;
  EXPECT_FALSE(build_planar_map(lw, o));
}

// The fab job refuses sanitize thresholds it cannot compare with, which sanitize would take for
// none (until 2026-12-25 `kerf fab --min-area nan` ran without one).
TEST(PlanarMap, FabRefusesThresholdsThatAreNotNumbers) {
  const std::string svg = R"~(<svg xmlns="http://www.w3.org/2000/svg" width="10mm" height="10mm" viewBox="0 0 10 10"><rect width="5" height="5"/></svg>)~";
  for (double SanitizeOptions::*field : {&SanitizeOptions::min_area_mm2, &SanitizeOptions::min_width_mm, &SanitizeOptions::sliver_width_mm})
    for (const double v : {double(NAN), double(INFINITY), -1.0}) {
      FabOptions o;
      o.sanitize.*field = v;
      auto r = fabricate(svg, o);
      ASSERT_FALSE(r) << v;
      EXPECT_EQ(r.error().kind, ErrorKind::InvalidArgument);
    }
  EXPECT_TRUE(fabricate(svg, FabOptions{}));
}

}  // namespace
}  // namespace kerf

namespace kerf {
namespace {

// Every SVG in the shared corpus: the planar map and its pieces satisfy the invariants.
TEST(PlanarMapCorpus, EveryCorpusDrawingGivesValidPieces) {
  const std::string dir = test::corpus_dir();
  if (dir.empty()) {
    if (test::in_ci()) FAIL() << "corpus missing";
    GTEST_SKIP() << "corpus missing";
  }
  std::size_t files = 0, pieces = 0, crossings = 0, removed = 0, junctions = 0, fill_samples = 0;
  FabOptions o;
  o.flatten_tolerance_mm = 0.005;
  for (const auto& f : test::files_under(dir, ".svg")) {
    const std::string text = test::read_file(f);
    auto r = fabricate(text, o);
    if (!r) continue;  // reading errors are counted by the corpus reading test
    fill_samples += expect_valid(*r, f);
    expect_curves_follow_polygon(*r, f);
    for (const auto& p : test::check_fab_svg_reads_back(*r, fab_svg(*r, false), f).problems) ADD_FAILURE() << p;
    ++files;
    pieces += r->pieces.size();
    crossings += r->map_stats.crossings;
    removed += r->removed.size();
    junctions += r->junctions.size();
  }
  std::cout << "  corpus planar maps (gap " << o.snap.gap_mm << " mm): " << files << " files, " << pieces << " pieces, "
            << crossings << " crossings, " << junctions << " junctions, " << removed << " removals, " << fill_samples
            << " fill samples\n";
  EXPECT_GT(files, 1000u);
  EXPECT_GT(fill_samples, pieces);  // the fill check saw most pieces (up to three samples each)
  EXPECT_GT(pieces, 10000u);
}

// The same drawings turned by an arbitrary angle and moved far from the origin (every eighth
// file), then scaled to a hundredth: their coordinates are no longer the round numbers most
// drawings use, so every junction, touch and crossing is decided on slanted, inexact input.
// The invariants must hold all the same.
TEST(PlanarMapCorpus, TurnedMovedAndShrunkDrawingsGiveValidPieces) {
  const std::string dir = test::corpus_dir();
  if (dir.empty()) {
    if (test::in_ci()) FAIL() << "corpus missing";
    GTEST_SKIP() << "corpus missing";
  }
  const double a = 23.7 * 3.141592653589793 / 180, c = std::cos(a), s = std::sin(a);
  struct Motion {
    double xx, xy, yx, yy, tx, ty;
  };
  const Motion motions[] = {{c, -s, s, c, 1234.567, -987.654}, {0.01, 0, 0, 0.01, 0, 0}};
  std::size_t files = 0, pieces = 0;
  const auto all = test::files_under(dir, ".svg");
  for (std::size_t k = 0; k < all.size(); k += 8) {
    auto art = read_svg(test::read_file(all[k]));
    if (!art) continue;
    ++files;
    for (const Motion& m : motions) {
      Art moved = *art;
      for (auto& curve : moved.curves)
        for (auto& seg : curve.segments)
          for (Point& p : seg.p) p = {m.xx * p.x + m.xy * p.y + m.tx, m.yx * p.x + m.yy * p.y + m.ty};
      auto r = fabricate(std::move(moved));
      ASSERT_TRUE(r) << all[k] << ": " << r.error().describe();
      expect_valid(*r, all[k]);
      // Read back, the sheet is the very pieces (its origin below the drawing, on the grid).
      for (const auto& p : test::check_fab_svg_reads_back(*r, fab_svg(*r, false), all[k]).problems) ADD_FAILURE() << p;
      pieces += r->pieces.size();
    }
  }
  std::cout << "  turned/moved and shrunk: " << files << " files, " << pieces << " pieces\n";
  EXPECT_GT(files, 100u);
  EXPECT_GT(pieces, 1000u);
}

}  // namespace
}  // namespace kerf
