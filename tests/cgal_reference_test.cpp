// SPDX-License-Identifier: GPL-3.0-or-later
// Cross-check against the reference: CGAL Arrangement_2 with Arr_segment_traits_2 over an exact
// kernel, built from the same grid-rounded chords kerf starts from. Snap rounding can only
// change topology by collapsing features narrower than a grid step (~1 nm), so on inputs without
// such features kerf's face count must equal CGAL's exactly. The only translation unit of the
// tests that includes CGAL.

#include <kerf/fabricate.h>
#include <kerf/planar_map.h>

#include "test_util.h"

#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>

namespace kerf {
namespace {

using K = CGAL::Exact_predicates_exact_constructions_kernel;
using Traits = CGAL::Arr_segment_traits_2<K>;
using Arr = CGAL::Arrangement_2<Traits>;

struct Counts {
  std::size_t kerf_faces, cgal_faces, kerf_vertices, cgal_vertices;
  std::size_t cgal_wide_faces;  ///< CGAL faces whose mean width 2A/P is at least 4 grid steps
};

Counts compare(const Linework& lw) {
  auto map = build_planar_map(lw);
  EXPECT_TRUE(map);
  std::vector<Traits::Curve_2> segs;
  const double q = kGridQuantumMm;
  for (const auto& p : lw.polylines)
    for (std::size_t i = 1; i < p.points.size(); ++i) {
      const K::Point_2 a(std::round(p.points[i - 1].x / q) * q, std::round(p.points[i - 1].y / q) * q);
      const K::Point_2 b(std::round(p.points[i].x / q) * q, std::round(p.points[i].y / q) * q);
      if (a != b) segs.emplace_back(a, b);
    }
  Arr arr;
  CGAL::insert(arr, segs.begin(), segs.end());
  std::size_t wide = 0;
  for (auto f = arr.faces_begin(); f != arr.faces_end(); ++f) {
    if (f->is_unbounded()) continue;
    double area2 = 0, perimeter = 0;
    auto add_ccb = [&](Arr::Ccb_halfedge_const_circulator c) {
      auto h = c;
      do {
        const double sx = CGAL::to_double(h->source()->point().x()), sy = CGAL::to_double(h->source()->point().y());
        const double tx = CGAL::to_double(h->target()->point().x()), ty = CGAL::to_double(h->target()->point().y());
        area2 += sx * ty - sy * tx;
        perimeter += std::hypot(tx - sx, ty - sy);
      } while (++h != c);
    };
    add_ccb(f->outer_ccb());
    for (auto hole = f->inner_ccbs_begin(); hole != f->inner_ccbs_end(); ++hole) add_ccb(*hole);
    if (perimeter > 0 && area2 / perimeter >= 4 * q) ++wide;  // 2A/P with area2 = 2A
  }
  return {map->faces.size() - 1, arr.number_of_faces() - 1, map->vertices.size(), arr.number_of_vertices(), wide};
}

Linework lines_of(const std::string& svg) {
  auto art = read_svg(svg);
  EXPECT_TRUE(art);
  return std::move(flatten(*art, 0.001)).value();
}

TEST(CgalReference, HandCasesHaveTheSameFacesAndVertices) {
  const char* bodies[] = {
      R"~(<rect x="10" y="10" width="40" height="40"/><rect x="30" y="30" width="40" height="40"/>)~",
      R"~(<rect x="10" y="10" width="40" height="20"/><rect x="30" y="30" width="40" height="20"/><line x1="0" y1="10" x2="60" y2="10"/>)~",
      R"~(<circle cx="30" cy="50" r="20"/><circle cx="70" cy="50" r="20"/><circle cx="50" cy="50" r="40"/>)~",
      R"~(<path d="M10 50 C 90 0 90 100 10 50 M 20 20 C 100 60 0 60 80 20"/>)~",
      R"~(<circle cx="50" cy="50" r="40"/><circle cx="50" cy="50" r="25"/><rect x="40" y="40" width="20" height="20"/>)~",
  };
  for (const char* body : bodies) {
    const std::string svg = std::string("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"100mm\" height=\"100mm\" viewBox=\"0 0 100 100\">") + body + "</svg>";
    const Counts c = compare(lines_of(svg));
    EXPECT_EQ(c.kerf_faces, c.cgal_faces) << body;
    EXPECT_EQ(c.kerf_vertices, c.cgal_vertices) << body;  // no crossing closer than a pixel here
  }
}

// Random curves in general position. (The degenerate families of test::CurveGen, e.g. a cubic
// running back and forth along one line, flatten into chords a fraction of a nanometre apart;
// snap rounding collapses such sub-grid faces by design, so they have no place in a count
// comparison. tests/planar_map_test.cpp covers them with the validity oracle instead.)
TEST(CgalReference, RandomCurveSetsHaveTheSameFaces) {
  test::CurveGen gen(2026);
  for (int round = 0; round < 40; ++round) {
    Art art;
    art.shapes.push_back({});
    const int n = 4 + gen.pick(20);
    for (int i = 0; i < n; ++i) {
      ArtCurve c;
      const Point a = gen.pt(100), b = gen.pt(100), d = gen.pt(100), e = gen.pt(100);
      Segment s = gen.pick(3) == 0 ? Segment::quad(a, b, d) : Segment::cubic(a, b, d, e);
      for (auto& p : s.p) p = {50 + 0.4 * p.x, 50 + 0.4 * p.y};
      c.segments.push_back(s);
      if (gen.pick(2)) {
        c.segments.push_back(Segment::line(s.end(), s.start()));
        c.closed = true;
      }
      if (s.is_point()) continue;
      art.curves.push_back(std::move(c));
    }
    auto lw = flatten(art, 0.01);
    ASSERT_TRUE(lw);
    const Counts c = compare(*lw);
    EXPECT_EQ(c.kerf_faces, c.cgal_faces) << "round " << round;
  }
}

TEST(CgalReference, CorpusLineArtAgrees) {
  const std::string dir = test::corpus_dir();
  if (dir.empty()) GTEST_SKIP() << "corpus missing";
  std::size_t files = 0, same = 0;
  for (const std::string set : {"/lineart-stroke-icons", "/lineart-kanjivg", "/lineart-openmoji-black"}) {
    for (const auto& f : test::files_under(dir + set, ".svg")) {
      auto art = read_svg_file(f);
      if (!art || art->curves.empty()) continue;
      auto lw = flatten(*art, 0.005);
      ASSERT_TRUE(lw);
      const Counts c = compare(*lw);
      ++files;
      same += c.kerf_faces == c.cgal_faces;
      // Where the counts differ, the difference is made of faces narrower than a few grid steps:
      // kerf keeps every face CGAL has that is at least 4 steps wide, and invents none.
      EXPECT_LE(c.cgal_wide_faces, c.kerf_faces) << f;
      EXPECT_LE(c.kerf_faces, c.cgal_faces) << f;
      if (c.kerf_faces != c.cgal_faces)
        std::cout << "  differs: " << f << ": kerf " << c.kerf_faces << ", CGAL " << c.cgal_faces << " ("
                  << c.cgal_wide_faces << " at least 4 grid steps wide)\n";
    }
  }
  std::cout << "  CGAL reference: " << same << " of " << files << " corpus drawings have identical face counts\n";
  EXPECT_GT(files, 300u);
}

TEST(CgalReference, HexagonalJigsaw) {
  const std::string dir = test::corpus_dir();
  if (dir.empty()) GTEST_SKIP() << "corpus missing";
  const std::string text = test::read_file(dir + "/lineart-jigsaw/jigsawR-hexagonal_puzzle.svg");
  const Counts c = compare(lines_of(text));
  EXPECT_EQ(c.kerf_faces, 91u);
  EXPECT_EQ(c.cgal_faces, 91u);
}

}  // namespace
}  // namespace kerf
