// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/path_data.h>

#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace kerf {
namespace {

std::vector<Segment> all_segments(const PathData& pd) {
  std::vector<Segment> out;
  for (const auto& sp : pd.subpaths) out.insert(out.end(), sp.segments.begin(), sp.segments.end());
  return out;
}

PathData parse_ok(std::string_view d) {
  PathData pd = parse_path_data(d);
  EXPECT_FALSE(pd.error) << d << ": " << (pd.error ? pd.error->message : "");
  return pd;
}

TEST(PathData, PackedNumbersSignsAndExponents) {
  const auto s = all_segments(parse_ok("M1.5.5-1-2L1e1,2E-1 .5e+1-.5"));
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0], Segment::line({1.5, 0.5}, {-1, -2}));
  EXPECT_EQ(s[1], Segment::line({-1, -2}, {10, 0.2}));
  EXPECT_EQ(s[2], Segment::line({10, 0.2}, {5, -0.5}));
  const auto t = all_segments(parse_ok("M0,0L5-.5"));
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].end(), (Point{5, -0.5}));
}

TEST(PathData, CommasMaySeparateRepeatedCoordinateSets) {
  const auto s = all_segments(parse_ok("m0,0c1,1,2,1,3,0,1,-1,2,-1,3,0l1,1,1,1"));
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[1], Segment::cubic({3, 0}, {4, -1}, {5, -1}, {6, 0}));
  EXPECT_EQ(s[3].end(), (Point{8, 2}));
  EXPECT_TRUE(parse_path_data("M0 0 L1 1,").error);
  EXPECT_TRUE(parse_path_data("M0 0 L1 1,,2 2").error);
  EXPECT_TRUE(parse_path_data("M0 0 Z,").error);
}

TEST(PathData, ImplicitRepeatsAfterMovetoAreLinetos) {
  const auto pd = parse_ok("M0 0 10 0 10 10m5 5 1 1 1 1");
  ASSERT_EQ(pd.subpaths.size(), 2u);
  ASSERT_EQ(pd.subpaths[0].segments.size(), 2u);
  EXPECT_EQ(pd.subpaths[1].start, (Point{15, 15}));
  ASSERT_EQ(pd.subpaths[1].segments.size(), 2u);
  EXPECT_EQ(pd.subpaths[1].segments[1].end(), (Point{17, 17}));
}

TEST(PathData, RelativeCommandsAndHV) {
  const auto s = all_segments(parse_ok("m10 10 h5 v5 H0 V0 l1 1 c1 0 1 1 0 1 q 1 0 1 1"));
  ASSERT_EQ(s.size(), 7u);
  EXPECT_EQ(s[0].end(), (Point{15, 10}));
  EXPECT_EQ(s[1].end(), (Point{15, 15}));
  EXPECT_EQ(s[2].end(), (Point{0, 15}));
  EXPECT_EQ(s[3].end(), (Point{0, 0}));
  EXPECT_EQ(s[5], Segment::cubic({1, 1}, {2, 1}, {2, 2}, {1, 2}));
  EXPECT_EQ(s[6], Segment::quad({1, 2}, {2, 2}, {2, 3}));
}

TEST(PathData, SmoothCommandsReflectOnlyAfterTheirKind) {
  auto s = all_segments(parse_ok("M0 0 C1 1 2 1 3 0 S5 -1 6 0"));
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].p[1], (Point{4, -1}));  // reflection of (2,1) about (3,0)
  s = all_segments(parse_ok("M0 0 Q1 1 2 0 S3 1 4 0"));  // S after Q: no reflection
  EXPECT_EQ(s[1].p[1], (Point{2, 0}));
  s = all_segments(parse_ok("M0 0 Q1 1 2 0 T4 0"));
  EXPECT_EQ(s[1].p[1], (Point{3, -1}));
  s = all_segments(parse_ok("M0 0 C1 1 2 1 3 0 T4 0"));  // T after C: no reflection
  EXPECT_EQ(s[1].p[1], (Point{3, 0}));
  s = all_segments(parse_ok("M0 0 Q1 1 2 0 t2 0 t2 0"));
  EXPECT_EQ(s[2].p[1], (Point{5, 1}));
}

TEST(PathData, ArcFlagsWithoutSeparators) {
  const auto s = all_segments(parse_ok("M0 0a5 5 0 1010 0"));
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s.back().end(), (Point{10, 0}));
  // large arc, sweep 0: half circle of radius 5 below or above; all points at distance 5 from (5,0).
  for (const auto& seg : s)
    for (double t : {0.0, 0.3, 0.7}) EXPECT_NEAR(distance(eval(seg, t), {5, 0}), 5, 1e-3);
}

TEST(PathData, ClosepathReturnsToStartAndNextSubpathStartsThere) {
  const auto pd = parse_ok("M1 1 L5 1 L5 5 Z L0 9");
  ASSERT_EQ(pd.subpaths.size(), 2u);
  EXPECT_TRUE(pd.subpaths[0].closed);
  EXPECT_EQ(pd.subpaths[0].segments.back().end(), (Point{1, 1}));
  EXPECT_EQ(pd.subpaths[1].segments[0], Segment::line({1, 1}, {0, 9}));
  // Closing onto the start adds no zero-length line.
  const auto q = parse_ok("M0 0 L1 0 L0 0 Z");
  EXPECT_EQ(q.subpaths[0].segments.size(), 2u);
}

TEST(PathData, ErrorsKeepWhatParsedAndGiveThePosition) {
  PathData pd = parse_path_data("M 10 10 L 20 20 L 30 x 40");
  ASSERT_TRUE(pd.error);
  EXPECT_EQ(pd.error->offset, 21u);
  ASSERT_EQ(all_segments(pd).size(), 1u);
  pd = parse_path_data("L 10 10");
  ASSERT_TRUE(pd.error);
  EXPECT_EQ(pd.error->offset, 0u);
  EXPECT_TRUE(pd.subpaths.empty());
  pd = parse_path_data("M0 0 A 1 1 0 2 0 5 5");
  ASSERT_TRUE(pd.error);
  EXPECT_NE(pd.error->message.find("flag"), std::string::npos);
  pd = parse_path_data("M0 0 L 1e400 0");  // overflows: not a finite coordinate
  ASSERT_TRUE(pd.error);
  pd = parse_path_data("M0 0 L nan 0");
  ASSERT_TRUE(pd.error);
  EXPECT_FALSE(parse_path_data("").error);
  EXPECT_FALSE(parse_path_data("  \n ").error);
}

TEST(PathData, SegmentLimitStopsParsing) {
  PathDataOptions o;
  o.max_segments = 3;
  const PathData pd = parse_path_data("M0 0 1 0 2 0 3 0 4 0 5 0", o);
  ASSERT_TRUE(pd.error);
  EXPECT_EQ(all_segments(pd).size(), 3u);
}

// The radial error of each arc cubic is within the tolerance, and the bound is not wildly
// conservative (the worst piece uses a good part of it).
TEST(PathData, ArcsStayWithinTheirTolerance) {
  test::CurveGen gen(11);
  for (double tol : {1e-2, 1e-4, 1e-6}) {
    double worst_ratio = 0;
    for (int i = 0; i < 300; ++i) {
      const double r = std::pow(10.0, gen.uni(-1, 3));
      const Point c{gen.uni(-100, 100), gen.uni(-100, 100)};
      const double a0 = gen.uni(0, 6.283), a1 = gen.uni(0, 6.283);
      const Point from{c.x + r * std::cos(a0), c.y + r * std::sin(a0)};
      const Point to{c.x + r * std::cos(a1), c.y + r * std::sin(a1)};
      std::vector<Segment> out;
      // Flags that select the circle centred on c.
      const bool sweep = gen.pick(2) == 1;
      const double two_pi = 6.283185307179586;
      const double delta = std::fmod((sweep ? a1 - a0 : a0 - a1) + 2 * two_pi, two_pi);
      append_arc(from, r, r, gen.uni(0, 90), delta > two_pi / 2, sweep, to, tol, out);
      ASSERT_FALSE(out.empty());
      EXPECT_EQ(out.front().start(), from);
      EXPECT_EQ(out.back().end(), to);
      double worst = 0;
      for (const auto& s : out)
        for (int k = 0; k <= 64; ++k) worst = std::max(worst, std::abs(distance(eval(s, k / 64.0), c) - r));
      EXPECT_LE(worst, tol + 1e-12 * (r + 200)) << "r=" << r;
      worst_ratio = std::max(worst_ratio, worst / tol);
    }
    EXPECT_GT(worst_ratio, 0.05) << "arc bound far too conservative at tol " << tol;
  }
}

TEST(PathData, ArcsNearTheDoubleRangeStayFinite) {  // fuzzer finding: overflow to NaN
  const PathData pd = parse_path_data("M0 0a5 5 0 10308 1e308");
  for (const auto& sp : pd.subpaths)
    for (const auto& s : sp.segments)
      for (int i = 0; i <= s.degree(); ++i) EXPECT_TRUE(is_finite(s.p[i]));
}

TEST(PathData, OutOfRangeRadiiAreScaledUp) {
  std::vector<Segment> out;
  append_arc({0, 0}, 1, 1, 0, false, true, {10, 0}, 1e-6, out);  // radius too small: becomes 5
  for (const auto& s : out) EXPECT_NEAR(distance(eval(s, 0.5), {5, 0}), 5, 1e-5);
  out.clear();
  append_arc({0, 0}, 0, 3, 0, false, true, {10, 0}, 1e-6, out);  // zero radius: a line
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].kind, SegmentKind::Line);
  out.clear();
  append_arc({1, 1}, 3, 3, 0, false, true, {1, 1}, 1e-6, out);  // same end points: omitted
  EXPECT_TRUE(out.empty());
}

// Cases from svgpathtools' parser tests (shared corpus, MIT).
TEST(PathData, SvgpathtoolsCases) {
  const std::string dir = test::corpus_dir();
  if (dir.empty()) {
    if (test::in_ci()) FAIL() << "corpus missing";
    GTEST_SKIP() << "shared corpus not found";
  }
  std::ifstream in(dir + "/parser-svgpathtools/svgpathtools_parse_cases.json");
  const auto j = nlohmann::json::parse(in);
  int checked = 0;
  auto pt = [](const nlohmann::json& a) { return Point{a[0].get<double>(), a[1].get<double>()}; };
  for (const auto& c : j["cases"]) {
    if (c.contains("expect_error")) {
      EXPECT_TRUE(parse_path_data(c["d"].get<std::string>()).error) << c["d"];
      ++checked;
    } else if (c.contains("expected_segments")) {
      const auto pd = parse_path_data(c["d"].get<std::string>());
      ASSERT_FALSE(pd.error) << c["d"];
      const auto segs = all_segments(pd);
      std::size_t k = 0;
      for (const auto& e : c["expected_segments"]) {
        ASSERT_LT(k, segs.size()) << c["d"];
        const std::string type = e["type"];
        const Point start = pt(e["start"]), end = pt(e["end"]);
        if (type == "Arc") {
          // One SVG arc becomes one or more cubics from start to end.
          EXPECT_EQ(segs[k].start(), start);
          while (k < segs.size() && !(segs[k].end() == end)) ++k;
          ASSERT_LT(k, segs.size()) << "arc end not reached in " << c["d"];
        } else {
          const Segment& s = segs[k];
          EXPECT_NEAR(distance(s.start(), start), 0, 1e-9 * (1 + std::abs(start.x)));
          EXPECT_NEAR(distance(s.end(), end), 0, 1e-9 * (1 + std::abs(end.x)));
          if (type == "CubicBezier") {
            ASSERT_EQ(s.kind, SegmentKind::Cubic);
            EXPECT_EQ(s.p[1], pt(e["control1"]));
            EXPECT_EQ(s.p[2], pt(e["control2"]));
          } else if (type == "QuadraticBezier") {
            ASSERT_EQ(s.kind, SegmentKind::Quad);
            EXPECT_EQ(s.p[1], pt(e["control"]));
          } else {
            EXPECT_EQ(s.kind, SegmentKind::Line);
          }
        }
        ++k;
      }
      EXPECT_EQ(k, segs.size()) << c["d"];
      ++checked;
    } else if (c.value("relation", "") == "equivalent" && c["a"]["current_pos"].is_null() &&
               c["b"]["current_pos"].is_null()) {
      EXPECT_EQ(all_segments(parse_ok(c["a"]["d"].get<std::string>())),
                all_segments(parse_ok(c["b"]["d"].get<std::string>())));
      ++checked;
    } else if (c.contains("isclosed")) {
      const auto pd = parse_ok(c["d"].get<std::string>());
      EXPECT_EQ(pd.subpaths.back().closed, c["isclosed"].get<bool>());
      ++checked;
    }
  }
  EXPECT_GE(checked, 20);
}

}  // namespace
}  // namespace kerf
