// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/preview.h>
#include <kerf/report.h>
#include <kerf/svg.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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

}  // namespace
}  // namespace kerf
