// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/fabricate.h>
#include <kerf/preview.h>
#include <kerf/report.h>
#include <kerf/svg.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>

#include "fab_check.h"
#include "report_check.h"
#include "test_util.h"
#include "utf8.h"

namespace kerf {
namespace {

const char* kDoc = R"~(<svg xmlns="http://www.w3.org/2000/svg" width="30mm" height="20mm" viewBox="0 0 30 20">
  <path id="wave" d="M1 1 C 10 0 20 19 29 10" stroke="#123456" fill="none"/>
  <rect x="2" y="2" width="5" height="5" fill="orange" fill-opacity="0.5"/>
  <text>label</text></svg>)~";

TEST(Report, FlattenJsonHasTheDocumentedShapeAndExactNumbers) {
  auto art = read_svg(kDoc);
  ASSERT_TRUE(art);
  auto lw = flatten(*art, 1e-3);
  ASSERT_TRUE(lw);
  const auto j = nlohmann::json::parse(flatten_report_json(*art, *lw));
  EXPECT_EQ(j["units"], "mm");
  EXPECT_EQ(j["tolerance"], 1e-3);
  ASSERT_EQ(j["curves"].size(), 2u);
  const auto& c0 = j["curves"][0];
  EXPECT_EQ(c0["id"], "wave#0");
  EXPECT_EQ(c0["closed"], false);
  EXPECT_EQ(c0["stroke"], "#123456");
  EXPECT_TRUE(c0["fill"].is_null());
  EXPECT_EQ(j["curves"][1]["fill"], "#ffa50080");
  ASSERT_EQ(c0["segments"].size(), 1u);
  EXPECT_EQ(c0["segments"][0]["kind"], "cubic");
  // Numbers read back are the very doubles kerf holds.
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(c0["segments"][0]["points"][i][0].get<double>(), art->curves[0].segments[0].p[i].x);
    EXPECT_EQ(c0["segments"][0]["points"][i][1].get<double>(), art->curves[0].segments[0].p[i].y);
  }
  const auto& poly = c0["polyline"];
  ASSERT_EQ(poly.size(), lw->polylines[0].points.size());
  ASSERT_EQ(c0["provenance"].size(), poly.size());
  for (std::size_t i = 0; i < poly.size(); ++i) {
    EXPECT_EQ(poly[i][0].get<double>(), lw->polylines[0].points[i].x);
    EXPECT_EQ(c0["provenance"][i][1].get<double>(), lw->polylines[0].provenance[i].t);
  }
  ASSERT_GE(j["warnings"].size(), 1u);
  EXPECT_EQ(j["warnings"][0]["code"], "skipped-element");
  EXPECT_EQ(j["stats"]["vertices"], lw->vertex_count());
  // Deterministic.
  EXPECT_EQ(flatten_report_json(*art, *lw), flatten_report_json(*read_svg(kDoc), *flatten(*read_svg(kDoc), 1e-3)));
}

TEST(Report, PreviewIsAnSvgThatKerfCanReadBack) {
  auto art = read_svg(kDoc);
  ASSERT_TRUE(art);
  auto lw = flatten(*art, 1e-3);
  const std::string svg = flatten_preview_svg(*art, *lw);
  auto back = read_svg(svg);
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_FALSE(back->curves.empty());
  EXPECT_NE(svg.find("id=\"polylines\""), std::string::npos);
  EXPECT_NE(svg.find("data-curve=\"wave#0\""), std::string::npos);
}

// Every byte sequence well-formed UTF-8, and no control character but tab, newline and
// carriage return (what XML 1.0 and JSON text allow unescaped); for XML, no U+FFFE or U+FFFF.
bool valid_text(const std::string& s, bool xml) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = detail::utf8_sequence_length(s, i);
    if (n == 0) return false;
    if (n == 1 && static_cast<unsigned char>(s[i]) < 0x20 && s[i] != '\t' && s[i] != '\n' && s[i] != '\r') return false;
    if (xml && n == 3 && s.compare(i, 2, "\xEF\xBF") == 0 && (s[i + 2] == '\xBE' || s[i + 2] == '\xBF')) return false;
    i += n;
  }
  return true;
}

TEST(Report, IdsThatAreNotUtf8StillGiveValidJsonAndSvg) {
  // Ids are the document's bytes: here one that is not UTF-8 (a Latin-1 byte, an overlong
  // form, a lone continuation byte), one with a control character from a character
  // reference, and one with U+FFFF. The JSON reader of the old writer threw on the first.
  const std::string doc = std::string(R"~(<svg xmlns="http://www.w3.org/2000/svg" width="20mm" height="10mm" viewBox="0 0 20 10">)~") +
                          "<rect id=\"caf\xE9 \xC0\xAF \x80\" x=\"1\" y=\"1\" width=\"5\" height=\"5\" fill=\"red\"/>" +
                          "<rect id=\"bell&#7;&#9;\" x=\"8\" y=\"1\" width=\"5\" height=\"5\" fill=\"blue\"/>" +
                          "<rect id=\"\xEF\xBF\xBF\" x=\"14\" y=\"1\" width=\"5\" height=\"5\" fill=\"green\"/></svg>";
  auto fab = fabricate(doc);
  ASSERT_TRUE(fab) << fab.error().describe();
  ASSERT_EQ(fab->pieces.size(), 3u);
  const std::string json = fab_report_json(*fab);
  EXPECT_TRUE(valid_text(json, false));
  const auto j = nlohmann::json::parse(json);  // strict: throws on invalid UTF-8
  ASSERT_EQ(j["pieces"].size(), 3u);
  for (const std::string& svg : {fab_svg(*fab, false), fab_svg(*fab, true), art_issues_svg(*fab)}) {
    EXPECT_TRUE(valid_text(svg, true));
    auto back = read_svg(svg);
    ASSERT_TRUE(back) << back.error().describe();
  }
  // The valid parts of the ids survive.
  EXPECT_NE(json.find("caf\xEF\xBF\xBD"), std::string::npos);
  EXPECT_NE(json.find("bell"), std::string::npos);
}

// Path data comes in short lines: libxml2 (rsvg-convert, many other tools) refuses a document
// whose attributes run to megabytes without a line break ("Huge input lookup": an openclipart
// drawing's 13 MB fab SVG). A piece with 20,000 vertices, its cut, and the curves form of it;
// read back, the pieces are the same.
TEST(Report, SvgPathDataComesInShortLines) {
  std::string d = "M0 0";
  for (int i = 1; i <= 20000; ++i) d += " L" + std::to_string(i * 0.01) + " " + std::to_string(5 + 3 * std::sin(i * 0.02));
  d += " L200 -5 L0 -5Z";
  const std::string doc = R"~(<svg xmlns="http://www.w3.org/2000/svg" width="220mm" height="20mm" viewBox="0 -10 220 20"><path id="long" fill="red" d=")~" +
                          d + R"~("/></svg>)~";
  FabOptions o;
  o.fit = true;
  o.offset.fit_mm = 0.05;
  o.check = true;
  o.tool.diameter_mm = 1;
  auto fab = fabricate(doc, o);
  ASSERT_TRUE(fab) << fab.error().describe();
  ASSERT_EQ(fab->pieces.size(), 1u);
  ASSERT_GT(fab->pieces[0].outer.size(), 20000u);
  for (const std::string& svg : {fab_svg(*fab, false), fab_svg(*fab, true), art_issues_svg(*fab)}) {
    std::size_t longest = 0;
    for (std::size_t i = 0, j; i < svg.size(); i = j + 1) {
      j = svg.find('\n', i);
      if (j == std::string::npos) j = svg.size();
      longest = std::max(longest, j - i);
    }
    EXPECT_LT(longest, 8000u);
    auto back = read_svg(svg);
    ASSERT_TRUE(back) << back.error().describe();
  }
  auto again = fabricate(fab_svg(*fab, false));
  ASSERT_TRUE(again) << again.error().describe();
  ASSERT_GE(again->pieces.size(), 1u);
}

// The fab SVG and the report read back are the very pieces and cuts: a consumer that maps the
// document to mm (as kerf's reader does, moving the viewBox origin to the viewport's) must get
// the exact doubles kerf validated, or a valid planar partition could come back with rounded,
// crossing edges. The drawing sits at awkward coordinates (its page origin is no round number),
// with a hole, curves, fit offsets, checks and compensation.
TEST(Report, FabSvgAndReportReadBackAsTheVeryPiecesAndCuts) {
  const std::string body = R"~(<rect x="1.1" y="1.3" width="13.7" height="9.1" fill="red"/><circle cx="7.9" cy="5.7" r="2.3" fill="blue"/>
    <path d="M 15.3 2.1 C 21 0.9 27.7 9.9 29.1 17.3 L 16.7 13.1 Z" fill="green"/><path d="M 0.9 12.2 L 29.6 11.3" stroke="black"/>
    <rect x="20" y="18" width="8" height="0.15" fill="black"/>
    <path d="M 2 14 H 8 V 16 H 4 V 19.5 H 2 Z" fill="yellow"/><rect x="4" y="16" width="4" height="3.5" fill="purple"/>)~";
  // The thin rect vanishes in the fit (an offset issue); the L's inner corner, which the bit
  // rounds, is compensated on the square's corner (until 2026-12-25 the drawing relied on
  // compensations that the closing's spikes made, which no longer exist).
  const std::string open = R"~(<svg xmlns="http://www.w3.org/2000/svg" width="30mm" height="20mm" viewBox="0.3 0.7 30 20">)~";
  FabOptions o;
  o.fit = true;
  o.offset.fit_mm = 0.1;
  o.check = true;  // issues and compensated cuts in the report too
  o.tool.diameter_mm = 2;
  o.checks.compensate = true;
  o.checks.min_feature_mm = 1;
  // On the page, and reaching below its origin (the sheet's origin moves there, on the grid).
  for (const std::string& d : {open + body + "</svg>", open + "<g transform=\"translate(-3.3 -5.1)\">" + body + "</g></svg>"}) {
    auto fab = fabricate(d, o);
    ASSERT_TRUE(fab) << fab.error().describe();
    ASSERT_GE(fab->pieces.size(), 4u);
    ASSERT_GE(fab->cuts.size(), 4u);
    ASSERT_GE(fab->machining.issues.size(), 3u);
    ASSERT_FALSE(fab->issues.empty());
    ASSERT_FALSE(fab->machining.compensated.empty());
    ASSERT_FALSE(fab->machining.issues.back().curves.empty());
    const std::string svg = fab_svg(*fab, false);
    const auto v = test::check_fab_svg_reads_back(*fab, svg, "hand");
    for (const auto& p : v.problems) ADD_FAILURE() << p;
    for (const auto& p : test::check_report_reads_back(*fab, fab_report_json(*fab), "hand")) ADD_FAILURE() << p;
    EXPECT_EQ(svg.find("viewBox=\"0 0 ") != std::string::npos, d.find("translate") == std::string::npos);
    // Every issue's marks in the SVGs name its index in the report's "issues" (offset issues,
    // then the checks'): the fab sheet marks each, the art-issues SVG each of the checks'.
    const std::string art = art_issues_svg(*fab);
    const std::size_t offset_issues = fab->issues.size();
    for (std::size_t k = 0; k < offset_issues + fab->machining.issues.size(); ++k) {
      const std::string& kind = k < offset_issues ? fab->issues[k].kind : fab->machining.issues[k - offset_issues].kind;
      const std::string mark = "data-issue=\"" + std::to_string(k) + "\" data-kind=\"" + kind + "\"";
      EXPECT_NE(svg.find(mark), std::string::npos) << mark;
      EXPECT_EQ(art.find(mark) != std::string::npos, k >= offset_issues) << mark;
    }
    // The checks see one vertex of one ring moved by an ulp, in the sheet and in the report, and
    // an issue's measure or curve stretch moved by an ulp in the report.
    FabResult nudged = *fab;
    nudged.cuts.back().outer[1].x = std::nextafter(nudged.cuts.back().outer[1].x, 1e9);
    nudged.machining.issues.front().measured = std::nextafter(nudged.machining.issues.front().measured, 1e9);
    nudged.machining.issues.back().curves.back().t1 = std::nextafter(nudged.machining.issues.back().curves.back().t1, -1.0);
    EXPECT_EQ(test::check_fab_svg_reads_back(*fab, fab_svg(nudged, false)).problems.size(), 1u);
    EXPECT_EQ(test::check_report_reads_back(*fab, fab_report_json(nudged)).size(), 3u);
  }
  // And a jigsaw's 115 pieces.
  auto job = test::fab_jigsaw("mchrisman-irregular-115.svg");
  if (!job) return;
  ASSERT_TRUE(job->has_value());
  const auto jv = test::check_fab_svg_reads_back(**job, fab_svg(**job, false), "jigsaw");
  for (std::size_t k = 0; k < jv.problems.size() && k < 10; ++k) ADD_FAILURE() << jv.problems[k];
  for (const auto& p : test::check_report_reads_back(**job, fab_report_json(**job), "jigsaw")) ADD_FAILURE() << p;
}

// The writers given a sink send the very text of their string versions, in pieces: a large
// output goes out in several (so it is never whole in memory), each ending at an element
// boundary (a line of the SVG, between report items), none much over the flush size.
TEST(Report, SinkWritersSendTheirStringsInPieces) {
  auto job = test::fab_jigsaw("mchrisman-irregular-115.svg");
  if (!job) GTEST_SKIP() << "corpus missing";
  auto& fab = *job;
  ASSERT_TRUE(fab.has_value()) << fab.error().message;
  fab->timings_ms.clear();  // the only part that differs from one run to the next
  auto pieces_of = [](const std::function<void(const TextSink&)>& write) {
    std::vector<std::string> pieces;
    write([&](std::string_view s) { pieces.emplace_back(s); });
    return pieces;
  };
  struct Case {
    const char* name;
    std::string whole;
    std::vector<std::string> pieces;
    char boundary;  // the last character of every piece
  };
  const Case cases[] = {
      {"report", fab_report_json(*fab), pieces_of([&](const TextSink& s) { fab_report_json(*fab, s); }), '}'},
      {"fab svg", fab_svg(*fab, false), pieces_of([&](const TextSink& s) { fab_svg(*fab, false, s); }), '\n'},
      {"fab svg (curves)", fab_svg(*fab, true), pieces_of([&](const TextSink& s) { fab_svg(*fab, true, s); }), '\n'},
      {"art issues", art_issues_svg(*fab), pieces_of([&](const TextSink& s) { art_issues_svg(*fab, s); }), '\n'},
  };
  for (const Case& c : cases) {
    std::string joined;
    for (const auto& p : c.pieces) joined += p;
    EXPECT_EQ(joined, c.whole) << c.name;
    const std::size_t flush = std::size_t{1} << 20;
    EXPECT_GE(c.pieces.size(), c.whole.size() / (2 * flush)) << c.name;
    for (std::size_t k = 0; k + 1 < c.pieces.size(); ++k) {
      EXPECT_GE(c.pieces[k].size(), flush) << c.name << " piece " << k;
      EXPECT_LE(c.pieces[k].size(), 2 * flush) << c.name << " piece " << k;
      EXPECT_EQ(c.pieces[k].back(), c.boundary) << c.name << " piece " << k;
    }
  }
  EXPECT_GT(cases[0].pieces.size(), 2u);  // a report of several megabytes goes out in pieces
}

}  // namespace
}  // namespace kerf
