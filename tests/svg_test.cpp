// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/svg.h>

#include <gtest/gtest.h>

#include <chrono>

namespace kerf {
namespace {

Art read_ok(const std::string& body, const std::string& root_attrs = R"~(width="100mm" height="100mm" viewBox="0 0 100 100")~") {
  const std::string doc = "<svg xmlns=\"http://www.w3.org/2000/svg\" " + root_attrs + ">" + body + "</svg>";
  auto art = read_svg(doc);
  EXPECT_TRUE(art.has_value()) << (art ? "" : art.error().describe());
  return art ? std::move(art).value() : Art{};
}

bool has_warning(const Art& a, const std::string& code, const std::string& text = "") {
  for (const auto& w : a.warnings)
    if (w.code == code && w.message.find(text) != std::string::npos) return true;
  return false;
}

void expect_near(Point a, Point b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
}

TEST(Svg, ViewBoxAndPhysicalUnitsGiveMillimetres) {
  Art a = read_ok(R"~(<line x1="0" y1="0" x2="200" y2="100" stroke="black"/>)~",
                  R"~(width="100mm" height="50mm" viewBox="0 0 200 100")~");
  ASSERT_EQ(a.curves.size(), 1u);
  EXPECT_EQ(a.curves[0].segments[0].end(), (Point{100, 50}));
  EXPECT_EQ(a.width_mm, 100);
  EXPECT_EQ(a.height_mm, 50);
  EXPECT_FALSE(has_warning(a, "no-physical-size"));
  // Inches, points, centimetres.
  a = read_ok(R"~(<line x1="0" y1="0" x2="1" y2="1"/>)~", R"~(width="2in" height="72pt" viewBox="0 0 2 1")~");
  expect_near(a.curves[0].segments[0].end(), {25.4, 25.4});
  a = read_ok(R"~(<line x1="0" y1="0" x2="10" y2="10"/>)~", R"~(width="1cm" height="1cm" viewBox="0 0 10 10")~");
  expect_near(a.curves[0].segments[0].end(), {10, 10});
}

TEST(Svg, NoPhysicalSizeMeansPxAt96PerInchWithAWarning) {
  Art a = read_ok(R"~(<line x1="0" y1="0" x2="96" y2="48"/>)~", R"~(viewBox="0 0 96 96")~");
  expect_near(a.curves[0].segments[0].end(), {25.4, 12.7});
  EXPECT_TRUE(has_warning(a, "no-physical-size", "96 px/in"));
  a = read_ok(R"~(<line x1="0" y1="0" x2="96" y2="0"/>)~", "");
  expect_near(a.curves[0].segments[0].end(), {25.4, 0});
  EXPECT_TRUE(has_warning(a, "no-physical-size"));
}

TEST(Svg, PreserveAspectRatioCentresByDefault) {
  // viewBox 0 0 10 10 in a 200 x 100 mm viewport: scale 10, centred horizontally (offset 50).
  Art a = read_ok(R"~(<line x1="0" y1="0" x2="10" y2="10"/>)~", R"~(width="200mm" height="100mm" viewBox="0 0 10 10")~");
  expect_near(a.curves[0].segments[0].start(), {50, 0});
  expect_near(a.curves[0].segments[0].end(), {150, 100});
  a = read_ok(R"~(<line x1="0" y1="0" x2="10" y2="10"/>)~",
              R"~(width="200mm" height="100mm" viewBox="0 0 10 10" preserveAspectRatio="none")~");
  expect_near(a.curves[0].segments[0].end(), {200, 100});
  a = read_ok(R"~(<line x1="0" y1="0" x2="10" y2="10"/>)~",
              R"~(width="200mm" height="100mm" viewBox="0 0 10 10" preserveAspectRatio="xMaxYMin")~");
  expect_near(a.curves[0].segments[0].start(), {100, 0});
}

TEST(Svg, NestedTransformsCompose) {
  Art a = read_ok(R"~(<g transform="translate(10 20)"><g transform="scale(2)"><line x1="1" y1="1" x2="2" y2="1"/></g></g>)~");
  expect_near(a.curves[0].segments[0].start(), {12, 22});
  expect_near(a.curves[0].segments[0].end(), {14, 22});
  a = read_ok(R"~(<line transform="rotate(90 10 10)" x1="20" y1="10" x2="10" y2="10"/>)~");
  expect_near(a.curves[0].segments[0].start(), {10, 20}, 1e-12);
  a = read_ok(R"~(<line transform="matrix(1,0,0,1,5,6) skewX(45)" x1="0" y1="10" x2="0" y2="0"/>)~");
  expect_near(a.curves[0].segments[0].start(), {15, 16}, 1e-12);
  a = read_ok(R"~(<line transform="skewY(45)" x1="10" y1="0" x2="0" y2="0"/>)~");
  expect_near(a.curves[0].segments[0].start(), {10, 10}, 1e-12);
  a = read_ok(R"~(<line transform="translate(5) scale(2,3)" x1="1" y1="1" x2="0" y2="0"/>)~");
  expect_near(a.curves[0].segments[0].start(), {7, 3});
  a = read_ok(R"~(<line transform="rotate(1 2)" x1="1" y1="1" x2="0" y2="0"/>)~");
  EXPECT_TRUE(has_warning(a, "invalid-attribute", "transform"));
}

TEST(Svg, PaintFromAttributesStyleAndInheritance) {
  Art a = read_ok(R"~(<g fill="red" stroke="#00f" style="color:green">
      <path d="M0 0 L1 0 L1 1 Z"/>
      <path style="fill: none; stroke: currentColor" fill="blue" d="M0 0 L2 0"/>
      <path fill="rgb(255, 128, 0)" stroke="none" d="M0 0 L3 0 L3 3 Z"/>
      <path fill="#abc" fill-rule="evenodd" d="M0 0 L4 0 L4 4 Z"/>
      <path fill="transparent" stroke="mediumseagreen" d="M0 0 L5 0"/>
    </g>)~");
  ASSERT_EQ(a.shapes.size(), 5u);
  EXPECT_EQ(a.shapes[0].style.fill, (Color{255, 0, 0, 255}));
  EXPECT_EQ(a.shapes[0].style.stroke, (Color{0, 0, 255, 255}));
  EXPECT_FALSE(a.shapes[1].style.fill);
  EXPECT_EQ(a.shapes[1].style.stroke, (Color{0, 128, 0, 255}));
  EXPECT_EQ(a.shapes[2].style.fill, (Color{255, 128, 0, 255}));
  EXPECT_FALSE(a.shapes[2].style.stroke);
  EXPECT_EQ(a.shapes[3].style.fill, (Color{0xaa, 0xbb, 0xcc, 255}));
  EXPECT_EQ(a.shapes[3].style.fill_rule, FillRule::EvenOdd);
  EXPECT_EQ(a.shapes[4].style.fill->a, 0);
  EXPECT_EQ(a.shapes[4].style.stroke, (Color{0x3c, 0xb3, 0x71, 255}));
  // SVG defaults: black fill, no stroke.
  a = read_ok(R"~(<rect width="1" height="1"/>)~");
  EXPECT_EQ(a.shapes[0].style.fill, (Color{0, 0, 0, 255}));
  EXPECT_FALSE(a.shapes[0].style.stroke);
}

TEST(Svg, BasicShapes) {
  Art a = read_ok(R"~(<rect x="10" y="10" width="30" height="20"/>
      <rect x="10" y="10" width="30" height="20" rx="5"/>
      <circle cx="50" cy="50" r="10"/>
      <ellipse cx="50" cy="50" rx="20" ry="10"/>
      <polygon points="0,0 10,0 10,10"/>
      <polyline points="0 0 10 0 10 10 5"/>
      <circle r="-1"/><rect width="0" height="5"/>)~");
  ASSERT_EQ(a.curves.size(), 6u);
  EXPECT_EQ(a.curves[0].segments.size(), 4u);
  EXPECT_TRUE(a.curves[0].closed);
  // Rounded rect: 4 lines + 4 corner arcs; all points within the box.
  EXPECT_EQ(a.curves[1].segments.front().start(), (Point{15, 10}));
  EXPECT_GE(a.curves[1].segments.size(), 8u);
  for (const auto& s : a.curves[1].segments)
    for (double t : {0.0, 0.5}) {
      const Point p = eval(s, t);
      EXPECT_TRUE(p.x >= 10 - 1e-9 && p.x <= 40 + 1e-9 && p.y >= 10 - 1e-9 && p.y <= 30 + 1e-9);
    }
  for (const auto& s : a.curves[2].segments)
    for (double t : {0.0, 0.25, 0.5}) EXPECT_NEAR(distance(eval(s, t), {50, 50}), 10, 1e-4);
  EXPECT_EQ(a.curves[2].segments.front().start(), (Point{60, 50}));
  for (const auto& s : a.curves[3].segments) {
    const Point p = eval(s, 0.5);
    EXPECT_NEAR(std::pow((p.x - 50) / 20, 2) + std::pow((p.y - 50) / 10, 2), 1, 1e-4);
  }
  EXPECT_TRUE(a.curves[4].closed);
  EXPECT_EQ(a.curves[4].segments.size(), 3u);
  // An open polyline is filled (black by default) as if closed: its closing line is added.
  EXPECT_TRUE(a.curves[5].closed);
  EXPECT_TRUE(a.curves[5].implied_close);
  EXPECT_EQ(a.curves[5].segments.size(), 3u);
  EXPECT_TRUE(has_warning(a, "path-data", "odd number"));
  EXPECT_TRUE(has_warning(a, "invalid-attribute", "negative"));
}

TEST(Svg, CurveIdsAreStable) {
  Art a = read_ok(R"~(<path id="leaf" d="M0 0 L1 0 M5 5 L6 6"/><g><path d="M0 0 L1 1"/><path d="M0 0 L2 2"/></g>
                    <path id="dup" d="M0 0 L1 0"/><path id="dup" d="M0 0 L3 0"/>)~");
  ASSERT_EQ(a.curves.size(), 6u);
  EXPECT_EQ(a.curves[0].id, "leaf#0");
  EXPECT_EQ(a.curves[1].id, "leaf#1");
  EXPECT_EQ(a.curves[2].id, "svg/g[1]/path[1]#0");
  EXPECT_EQ(a.curves[3].id, "svg/g[1]/path[2]#0");
  EXPECT_EQ(a.curves[4].id, "svg/path[2]#0");
  EXPECT_EQ(a.curves[5].id, "svg/path[3]#0");
  EXPECT_TRUE(has_warning(a, "duplicate-id"));
  // Re-reading gives the same ids.
  Art b = read_ok(R"~(<path id="leaf" d="M0 0 L1 0 M5 5 L6 6"/><g><path d="M0 0 L1 1"/><path d="M0 0 L2 2"/></g>
                    <path id="dup" d="M0 0 L1 0"/><path id="dup" d="M0 0 L3 0"/>)~");
  for (std::size_t i = 0; i < a.curves.size(); ++i) EXPECT_EQ(a.curves[i].id, b.curves[i].id);
}

TEST(Svg, UseInstancesDefsWithOffsetAndRefusesCycles) {
  Art a = read_ok(R"~(<defs><path id="tri" d="M0 0 L10 0 L0 10 Z"/></defs>
      <use id="u1" href="#tri" x="20" y="5" fill="red"/>
      <use xlink:href="#tri" xmlns:xlink="http://www.w3.org/1999/xlink" transform="translate(50 0)"/>
      <g id="loop"><use href="#loop"/></g>
      <use id="self" href="#self"/>)~");
  ASSERT_EQ(a.curves.size(), 2u);
  EXPECT_EQ(a.curves[0].segments[0].start(), (Point{20, 5}));
  EXPECT_EQ(a.curves[0].id, "u1>tri#0");
  EXPECT_EQ(a.shapes[0].style.fill, (Color{255, 0, 0, 255}));
  EXPECT_EQ(a.curves[1].segments[0].start(), (Point{50, 0}));
  EXPECT_TRUE(has_warning(a, "use-cycle"));
}

TEST(Svg, SymbolWithViewBoxThroughUse) {
  Art a = read_ok(R"~(<symbol id="s" viewBox="0 0 10 10"><line x1="0" y1="0" x2="10" y2="10"/></symbol>
                    <use href="#s" x="10" y="10" width="20" height="20"/>)~");
  ASSERT_EQ(a.curves.size(), 1u);
  expect_near(a.curves[0].segments[0].start(), {10, 10});
  expect_near(a.curves[0].segments[0].end(), {30, 30});
}

TEST(Svg, SkippedContentIsNamedInWarnings) {
  Art a = read_ok(R"~(<text>hello</text><text>again</text><image href="x.png"/>
      <path d="M0 0 L1 1" clip-path="url(#c)"/><g display="none"><path d="M0 0 L5 5"/></g>
      <foo:bar xmlns:foo="urn:x"/><marker id="m"/><style type="text/x-less">path{fill:red}</style>)~");
  EXPECT_EQ(a.curves.size(), 1u);
  EXPECT_TRUE(has_warning(a, "skipped-element", "<text>"));
  EXPECT_TRUE(has_warning(a, "skipped-element", "(2 times)"));
  EXPECT_TRUE(has_warning(a, "skipped-element", "<image>"));
  EXPECT_TRUE(has_warning(a, "skipped-element", "text/x-less"));  // not CSS: not applied
  EXPECT_EQ(a.shapes[0].style.fill, (Color{0, 0, 0, 255}));
  EXPECT_TRUE(has_warning(a, "ignored-attribute", "clip-path"));
}

// <style> sheets as CorelDRAW and Illustrator write them (classes), with the cascade's order:
// presentation attributes < rules by specificity, then document order < style= < !important.
TEST(Svg, StyleSheetsApplyWithTheCascade) {
  Art a = read_ok(R"~(<style>
      /* a comment { with a brace */ rect { fill: red; stroke: blue }
      .a { fill: #00ff00 }
      #x { fill: #0000ff }
      g > .b { fill: #111111 }
      g.c path { fill: #222222 }
      [data-k="v"] { fill: #333333 }
      .imp { fill: #444444 !important }
      @media print { rect { fill: yellow } }
      a:hover, .d { fill: #555555 }
      .e { fill: #666666 } .e { fill: #777777 }
      rect.a.f { fill-rule: evenodd; stroke-width: 3 }
    </style>
    <rect class="a" width="1" height="1"/>
    <rect class="a" id="x" width="1" height="1"/>
    <rect class="a" fill="black" width="1" height="1"/>
    <rect class="a" style="fill:#abcdef" width="1" height="1"/>
    <rect class="imp" style="fill:#abcdef" width="1" height="1"/>
    <g><rect class="b" width="1" height="1"/></g>
    <g class="c"><g><path d="M0 0 L1 1"/></g></g>
    <path data-k="v" d="M0 0 L1 1"/>
    <path class="d" d="M0 0 L1 1"/>
    <rect class="b" width="1" height="1"/>
    <path class="e" d="M0 0 L1 1"/>
    <rect class=" f  a " width="1" height="1"/>)~");
  ASSERT_EQ(a.shapes.size(), 12u);
  auto fill = [&](int i) { return a.shapes[static_cast<std::size_t>(i)].style.fill; };
  EXPECT_EQ(fill(0), (Color{0, 255, 0, 255}));  // .a beats rect
  EXPECT_EQ(a.shapes[0].style.stroke, (Color{0, 0, 255, 255}));  // and rect's stroke still applies
  EXPECT_EQ(fill(1), (Color{0, 0, 255, 255}));  // #x beats .a
  EXPECT_EQ(fill(2), (Color{0, 255, 0, 255}));  // a rule beats a presentation attribute
  EXPECT_EQ(fill(3), (Color{0xab, 0xcd, 0xef, 255}));  // style= beats a rule
  EXPECT_EQ(fill(4), (Color{0x44, 0x44, 0x44, 255}));  // !important beats style=
  EXPECT_EQ(fill(5), (Color{0x11, 0x11, 0x11, 255}));  // child combinator
  EXPECT_EQ(fill(6), (Color{0x22, 0x22, 0x22, 255}));  // descendant combinator
  EXPECT_EQ(fill(7), (Color{0x33, 0x33, 0x33, 255}));  // attribute selector
  EXPECT_EQ(fill(8), (Color{0x55, 0x55, 0x55, 255}));  // the list's other selector still applies
  EXPECT_EQ(fill(9), (Color{255, 0, 0, 255}));        // .b outside a <g>: only rect's rule
  EXPECT_EQ(fill(10), (Color{0x77, 0x77, 0x77, 255}));  // equal specificity: the later rule
  EXPECT_EQ(a.shapes[11].style.fill_rule, FillRule::EvenOdd);
  EXPECT_DOUBLE_EQ(a.shapes[11].style.stroke_width_mm, 3);
  // What is not applied is said, at its place in the sheet.
  bool media = false, hover = false;
  for (const Warning& w : a.warnings) {
    media = media || (w.code == "css-skipped" && w.message.find("@media") != std::string::npos && w.where.line == 9);
    hover = hover || (w.code == "css-skipped" && w.message.find("a:hover") != std::string::npos && w.where.line == 10);
  }
  EXPECT_TRUE(media);
  EXPECT_TRUE(hover);
  EXPECT_FALSE(has_warning(a, "skipped-element"));
}

TEST(Svg, StyleSheetsApplyWhereverTheyStandAndInCdata) {
  // After the elements it styles, inside <defs>, as CDATA (Illustrator's form), two sheets in
  // document order; a <use> instance is styled as its element.
  Art a = read_ok(R"~(<path class="st0" d="M0 0 L1 1"/><use href="#p"/>
    <defs><path id="p" class="st1" d="M0 0 L2 2"/><style type="text/css"><![CDATA[
      .st0{fill:#FFFFFF;} .st1{fill:none;stroke:#1D1D1B;stroke-miterlimit:10;}
    ]]></style></defs><style>.st0{stroke:#ff0000}</style>)~");
  ASSERT_EQ(a.shapes.size(), 2u);
  EXPECT_EQ(a.shapes[0].style.fill, (Color{255, 255, 255, 255}));
  EXPECT_EQ(a.shapes[0].style.stroke, (Color{255, 0, 0, 255}));
  EXPECT_FALSE(a.shapes[1].style.fill);
  EXPECT_EQ(a.shapes[1].style.stroke, (Color{0x1d, 0x1d, 0x1b, 255}));
  // Geometry set through CSS is not applied, and said so; display: none from a rule hides.
  Art b = read_ok(R"~(<style>.t { transform: rotate(45deg) } .h { display: none }</style>
    <path class="t" d="M0 0 L1 0"/><g class="h"><path d="M0 0 L2 0"/></g>)~");
  ASSERT_EQ(b.curves.size(), 1u);
  EXPECT_EQ(b.curves[0].segments[0].end(), (Point{1, 0}));
  EXPECT_TRUE(has_warning(b, "ignored-property", "transform"));
}

TEST(Svg, StyleSheetMatchingIsBoundedByAWorkLimit) {
  // Deep nesting under many descendant selectors that fail only at their first compound: each
  // (element, rule) pair costs compounds x depth^2 tests without the limit.
  std::string sheet, body, close;
  for (int r = 0; r < 400; ++r) {
    sheet += ".none" + std::to_string(r);
    for (int k = 0; k < 15; ++k) sheet += " .g";
    sheet += " { fill: red }\n";
  }
  for (int d = 0; d < 200; ++d) body += "<g class=\"g\">", close += "</g>";
  const std::string doc = "<svg xmlns=\"http://www.w3.org/2000/svg\"><style>" + sheet + "</style>" + body +
                          "<path class=\"g\" d=\"M0 0 L1 1\"/>" + close + "</svg>";
  auto r = read_svg(doc);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().kind, ErrorKind::LimitExceeded);
  EXPECT_NE(r.error().message.find("style sheet"), std::string::npos);
}

// Illustrator's <switch>: its own data first (requiredExtensions), the drawing after.
TEST(Svg, SwitchDrawsTheFirstChildWhoseConditionsHold) {
  Art a = read_ok(R"~(<switch>
      <foreignObject requiredExtensions="http://ns.adobe.com/AdobeIllustrator/10.0/" width="1" height="1"/>
      <g><path d="M0 0 L1 1"/></g>
      <path d="M0 0 L9 9"/>
    </switch>
    <switch><path systemLanguage="fr, de" d="M0 0 L2 2"/><path systemLanguage="en-GB" d="M0 0 L3 3"/><path d="M0 0 L4 4"/></switch>
    <path requiredExtensions="" d="M0 0 L5 5"/><path requiredFeatures="http://www.w3.org/TR/SVG11/feature#Shape" d="M0 0 L6 6"/>)~");
  ASSERT_EQ(a.curves.size(), 3u);
  EXPECT_EQ(a.curves[0].segments[0].end(), (Point{1, 1}));
  EXPECT_EQ(a.curves[1].segments[0].end(), (Point{3, 3}));  // "en" matches "en-GB"
  EXPECT_EQ(a.curves[2].segments[0].end(), (Point{6, 6}));
  EXPECT_FALSE(has_warning(a, "skipped-element"));  // the foreignObject was not chosen
  SvgOptions fr;
  fr.language = "fr";
  auto b = read_svg(R"~(<svg xmlns="http://www.w3.org/2000/svg" width="10mm" height="10mm" viewBox="0 0 10 10">
    <switch><path systemLanguage="en" d="M0 0 L2 2"/><path systemLanguage="de,FR" d="M0 0 L3 3"/></switch></svg>)~", fr);
  ASSERT_TRUE(b.has_value());
  ASSERT_EQ(b->curves.size(), 1u);
  EXPECT_EQ(b->curves[0].segments[0].end(), (Point{3, 3}));
}

TEST(Svg, EmAndExLengthsFollowTheFontSize) {
  Art a = read_ok(R"~(<g font-size="20"><rect x="1em" y="1ex" width="2em" height="1em"/>
      <g style="font-size: 50%"><rect width="1em" height="1em"/></g>
      <rect font-size="2mm" width="1em" height="1em"/></g><rect width="1em" height="1em"/>)~",
                  R"~(width="1000mm" height="1000mm" viewBox="0 0 1000 1000")~");
  ASSERT_EQ(a.shapes.size(), 4u);
  auto box = [&](int i) {
    Box b;
    for (const Segment& s : a.curves[a.shapes[static_cast<std::size_t>(i)].first_curve].segments) b.add(s.start()), b.add(s.end());
    return b;
  };
  EXPECT_EQ(box(0).min_x, 20);
  EXPECT_EQ(box(0).min_y, 10);
  EXPECT_EQ(box(0).max_x, 60);
  EXPECT_EQ(box(0).max_y, 30);
  EXPECT_EQ(box(1).max_x, 10);
  EXPECT_NEAR(box(2).max_x, 2 * 96 / 25.4, 1e-12);  // 2 mm in px, the user unit here
  EXPECT_EQ(box(3).max_x, 16);                       // CSS's medium
}

TEST(Svg, NegativeRadiiAreAutoAndCurrentColorIsInheritedAsItself) {
  // SVG 2: a negative (invalid) rx or ry is auto, which takes the other.
  Art a = read_ok(R"~(<ellipse cx="50" cy="50" rx="-8" ry="8"/><rect width="20" height="20" rx="-1" ry="4"/>)~");
  ASSERT_EQ(a.shapes.size(), 2u);
  Box e;
  for (const Segment& s : a.curves[0].segments) e.add(s.start());
  EXPECT_NEAR(e.min_x, 42, 1e-9);
  EXPECT_NEAR(e.max_x, 58, 1e-9);
  EXPECT_TRUE(has_warning(a, "invalid-attribute", "negative rx"));
  EXPECT_GT(a.curves[1].segments.size(), 4u);  // rounded corners (rx = ry = 4)
  // currentColor set above a color change paints with the color where it paints (CSS Color 4).
  Art b = read_ok(R"~(<g fill="currentColor" color="red"><g color="#00ff00"><rect width="1" height="1"/></g></g>)~");
  EXPECT_EQ(b.shapes[0].style.fill, (Color{0, 255, 0, 255}));
}

TEST(Svg, ADocumentThatDrawsNothingSaysSo) {
  // Content only in <defs> (as in SVG font files): nothing is drawn, and the warning says why.
  Art a = read_ok(R"~(<defs><path id="p" d="M0 0 L5 5"/></defs>)~");
  EXPECT_TRUE(a.curves.empty());
  EXPECT_TRUE(has_warning(a, "empty-drawing", "<defs>"));
  Art b = read_ok(R"~(<g display="none"><path d="M0 0 L5 5"/></g>)~");
  EXPECT_TRUE(has_warning(b, "empty-drawing", "draws no curves"));
  EXPECT_FALSE(has_warning(b, "empty-drawing", "<defs>"));
  Art c = read_ok(R"~(<defs><path id="p" d="M0 0 L5 5"/></defs><use href="#p"/>)~");
  EXPECT_EQ(c.curves.size(), 1u);
  EXPECT_FALSE(has_warning(c, "empty-drawing", ""));
}

TEST(Svg, FilledOpenSubpathsAreClosedByTheLineSvgFillsThemWith) {
  Art a = read_ok(R"~(<path fill="red" d="M0 0 L10 0 L10 10 M20 0 L30 0 L30 10 Z"/>
                      <path fill="none" stroke="black" d="M0 20 L10 20 L10 30"/>
                      <path fill="red" fill-opacity="0" d="M0 40 L10 40 L10 50"/>
                      <path fill="red" d="M0 60 L10 60 L5 60"/>
                      <path fill="red" d="M0 70 L10 70 L10 80 L0 70"/>)~");
  ASSERT_EQ(a.curves.size(), 6u);
  // Filled and open: the closing line is its last segment, from the end back to the start.
  EXPECT_TRUE(a.curves[0].closed);
  EXPECT_TRUE(a.curves[0].implied_close);
  ASSERT_EQ(a.curves[0].segments.size(), 3u);
  EXPECT_EQ(a.curves[0].segments[2].degree(), 1);
  EXPECT_EQ(a.curves[0].segments[2].start(), (Point{10, 10}));
  EXPECT_EQ(a.curves[0].segments[2].end(), (Point{0, 0}));
  // Closed by Z: not implied.
  EXPECT_TRUE(a.curves[1].closed);
  EXPECT_FALSE(a.curves[1].implied_close);
  // Not filled (none, or fully transparent): stays open.
  for (std::size_t c : {2u, 3u}) {
    EXPECT_FALSE(a.curves[c].closed);
    EXPECT_EQ(a.curves[c].segments.size(), 2u);
  }
  // On one line (no area to fill) or already ending at its start: nothing to add.
  EXPECT_FALSE(a.curves[4].implied_close);
  EXPECT_EQ(a.curves[4].segments.size(), 2u);
  EXPECT_FALSE(a.curves[5].implied_close);
  EXPECT_EQ(a.curves[5].segments.size(), 3u);
  EXPECT_TRUE(has_warning(a, "implied-close", "straight line"));
}

TEST(Svg, MalformedPathDataKeepsThePrefixAndWarnsWithPosition) {
  Art a = read_ok("<path fill=\"none\" d=\"M0 0 L10 0 L10 10 L x\"/>");
  ASSERT_EQ(a.curves.size(), 1u);
  EXPECT_EQ(a.curves[0].segments.size(), 2u);
  ASSERT_TRUE(has_warning(a, "path-data", "offset 20"));
  EXPECT_GT(a.warnings[0].where.line, 0);
}

TEST(Svg, ClosedCurvesEndExactlyAtTheirStartAfterTransforms) {
  Art a = read_ok(R"~(<g transform="rotate(33.3) scale(0.7)"><path d="M0.1 0.2 C 5 0 5 5 0.3 4 Z"/><circle cx="3.3" cy="1.1" r="2.7"/></g>)~");
  for (const auto& c : a.curves) {
    ASSERT_TRUE(c.closed);
    EXPECT_EQ(c.segments.back().end(), c.segments.front().start());
    for (std::size_t k = 1; k < c.segments.size(); ++k) EXPECT_EQ(c.segments[k - 1].end(), c.segments[k].start());
  }
}

TEST(Svg, BadXmlIsAParseErrorWithLineAndColumn) {
  auto r = read_svg("<svg xmlns=\"http://www.w3.org/2000/svg\">\n  <path d=\"M0 0\">\n</svg>");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::Parse);
  EXPECT_EQ(r.error().where.line, 3);
  EXPECT_GT(r.error().where.column, 0);
  r = read_svg("");
  ASSERT_FALSE(r);
  r = read_svg("<html><body/></html>");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::InvalidInput);
}

TEST(Svg, OutOfRangeAndNonFiniteCoordinatesAreRejected) {
  auto r = read_svg(R"~(<svg xmlns="http://www.w3.org/2000/svg" width="10mm" height="10mm" viewBox="0 0 10 10"><path d="M0 0 L1e300 0"/></svg>)~");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::InvalidInput);
  EXPECT_EQ(r.error().where.element, "svg/path[1]");
  r = read_svg(R"~(<svg xmlns="http://www.w3.org/2000/svg" width="10mm" height="10mm" viewBox="0 0 10 10"><g transform="scale(1e200)"><g transform="scale(1e200)"><path d="M0 0 L1 0"/></g></g></svg>)~");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::InvalidInput);
}

TEST(Svg, EntityBombsAreNotExpanded) {
  std::string doc = "<?xml version=\"1.0\"?>\n<!DOCTYPE svg [\n<!ENTITY a \"aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\">\n";
  for (char c = 'b'; c <= 'k'; ++c) {
    doc += std::string("<!ENTITY ") + c + " \"";
    for (int i = 0; i < 10; ++i) doc += std::string("&") + static_cast<char>(c - 1) + ";";
    doc += "\">\n";
  }
  doc += "]>\n<svg xmlns=\"http://www.w3.org/2000/svg\"><desc>&k;</desc><path d=\"M0 0 L1 1\"/></svg>";
  const auto t0 = std::chrono::steady_clock::now();
  auto r = read_svg(doc);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_EQ(r->curves.size(), 1u);
  EXPECT_LT(s, 5.0);  // a limit on runaway expansion, not a performance assertion
  bool warned = false;
  for (const auto& w : r->warnings) warned |= w.code == "entities-not-expanded";
  EXPECT_TRUE(warned);
}

// Adobe Illustrator (to CS6) declares its namespaces and styles as DTD entities and writes
// xmlns="&ns_svg;": plain-text entities are expanded (the document read as nothing before), the
// rest is left as written with a warning, and expansion cannot exceed the byte limit.
TEST(Svg, PlainTextEntitiesAreExpandedAsIllustratorWritesThem) {
  const std::string doc = R"~(<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd" [
	<!ENTITY ns_svg "http://www.w3.org/2000/svg">
	<!ENTITY ns_ai "http://ns.adobe.com/AdobeIllustrator/10.0/">
	<!ENTITY st0 'fill:#FF0000;'>
	<!ENTITY markup "<rect width='1' height='1'/>">
]>
<svg version="1.1" id="Layer_1" xmlns="&ns_svg;" width="100mm" height="100mm" viewBox="0 0 100 100">
<switch>
	<foreignObject requiredExtensions="&ns_ai;" x="0" y="0" width="1" height="1"/>
	<g><rect id="a&amp;b&#x43;&#68;" x="10" y="10" style="&st0;" width="50" height="50"/><rect id="&nope;" width="1" height="1"/></g>
</switch>
</svg>)~";
  auto a = read_svg(doc);
  ASSERT_TRUE(a.has_value()) << a.error().describe();
  ASSERT_EQ(a->shapes.size(), 2u);
  EXPECT_EQ(a->shapes[0].id, "a&bCD");
  EXPECT_EQ(a->shapes[0].style.fill, (Color{255, 0, 0, 255}));
  EXPECT_EQ(a->shapes[1].id, "&nope;");  // not declared: as written
  EXPECT_TRUE(has_warning(*a, "entities-not-expanded"));
  // Without undeclared or markup entities, no warning.
  auto b = read_svg("<!DOCTYPE svg [<!ENTITY ns \"http://www.w3.org/2000/svg\">]><svg xmlns=\"&ns;\"><path d=\"M0 0 L1 1\"/></svg>");
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->curves.size(), 1u);
  EXPECT_FALSE(has_warning(*b, "entities-not-expanded"));
  // A kilobyte entity referenced a hundred times grows the text by 100 kB: over a 50 kB limit.
  std::string big = "<!DOCTYPE svg [<!ENTITY k \"" + std::string(1000, 'k') + "\">]><svg xmlns=\"http://www.w3.org/2000/svg\"><desc>";
  for (int i = 0; i < 100; ++i) big += "&k;";
  big += "</desc></svg>";
  SvgOptions small;
  small.max_bytes = 50000;
  auto c = read_svg(big, small);
  ASSERT_FALSE(c.has_value());
  EXPECT_EQ(c.error().kind, ErrorKind::LimitExceeded);
}

// kerf does not clip a nested <svg> to its viewport; it says so only where that matters: content
// reaching beyond the viewport, which is not overflow: visible.
TEST(Svg, NestedViewportsWarnOnlyWhereClippingWouldCut) {
  Art a = read_ok(R"~(<svg x="10" y="10" width="20" height="20" viewBox="0 0 2 2"><circle cx="1" cy="1" r="1"/></svg>)~");
  ASSERT_EQ(a.curves.size(), 1u);
  EXPECT_FALSE(has_warning(a, "ignored-attribute"));
  Art b = read_ok(R"~(<g transform="rotate(30)"><svg x="10" y="10" width="20" height="20"><rect x="15" width="10" height="5"/></svg></g>)~");
  EXPECT_TRUE(has_warning(b, "ignored-attribute", "beyond"));
  Art c = read_ok(R"~(<svg width="20" height="20" overflow="visible"><rect x="15" width="10" height="5"/></svg>
      <svg width="20" height="20" style="overflow: auto"><rect x="15" width="10" height="5"/></svg>)~");
  EXPECT_FALSE(has_warning(c, "ignored-attribute"));
}

TEST(Svg, LimitsAreEnforced) {
  SvgOptions o;
  o.max_elements = 50;
  std::string many = "<svg xmlns=\"http://www.w3.org/2000/svg\">";
  for (int i = 0; i < 100; ++i) many += "<path d=\"M0 0 L1 1\"/>";
  many += "</svg>";
  auto r = read_svg(many, o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::LimitExceeded);
  // Exponential <use> expansion: 10 levels of 10 uses each would be 10^10 instances.
  std::string bomb = "<svg xmlns=\"http://www.w3.org/2000/svg\"><defs><path id=\"l0\" d=\"M0 0 L1 1\"/>";
  for (int k = 1; k <= 10; ++k) {
    bomb += "<g id=\"l" + std::to_string(k) + "\">";
    for (int i = 0; i < 10; ++i) bomb += "<use href=\"#l" + std::to_string(k - 1) + "\"/>";
    bomb += "</g>";
  }
  bomb += "</defs><use href=\"#l10\"/></svg>";
  o.max_elements = 100000;
  r = read_svg(bomb, o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::LimitExceeded);
  // ... refused before any instance is built: the error names the first <use> whose own
  // expansion is far beyond the limit (its count follows e(l0) = 1, e(lk) = 1 + 10 (1 + e(lk-1)),
  // with each <g> on its own line), not the element where counting visits would have stopped.
  {
    std::string lines = "<svg xmlns=\"http://www.w3.org/2000/svg\"><defs>\n<path id=\"l0\" d=\"M0 0 L1 1\"/>\n";
    for (int k = 1; k <= 10; ++k) {
      lines += "<g id=\"l" + std::to_string(k) + "\">";
      for (int i = 0; i < 10; ++i) lines += "<use href=\"#l" + std::to_string(k - 1) + "\"/>";
      lines += "</g>\n";
    }
    lines += "</defs><use href=\"#l10\"/></svg>";
    o.max_elements = 1000;
    r = read_svg(lines, o);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().kind, ErrorKind::LimitExceeded);
    double e = 1;  // e(l0)
    int k = 1;
    while (1 + e <= 4.0 * static_cast<double>(o.max_elements)) e = 1 + 10 * (1 + e), ++k;  // the first level whose <use> exceeds 4 x
    EXPECT_EQ(r.error().where.line, k + 2) << r.error().describe();
    // A document that only refers many times to one symbol stays readable.
    std::string tiles = "<svg xmlns=\"http://www.w3.org/2000/svg\"><defs><symbol id=\"t\"><path d=\"M0 0 L1 1\"/></symbol></defs>";
    for (int i = 0; i < 400; ++i) tiles += "<use href=\"#t\" x=\"" + std::to_string(i) + "\"/>";
    tiles += "</svg>";
    auto t = read_svg(tiles, o);
    ASSERT_TRUE(t) << t.error().describe();
    EXPECT_EQ(t->curves.size(), 400u);
  }
  // Deep nesting.
  std::string deep = "<svg xmlns=\"http://www.w3.org/2000/svg\">";
  for (int i = 0; i < 300; ++i) deep += "<g>";
  deep += "<path d=\"M0 0 L1 1\"/>";
  for (int i = 0; i < 300; ++i) deep += "</g>";
  deep += "</svg>";
  r = read_svg(deep);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::LimitExceeded);
  o = SvgOptions{};
  o.max_bytes = 10;
  r = read_svg(many, o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::LimitExceeded);
  o = SvgOptions{};
  o.max_segments = 10;
  r = read_svg(many, o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().kind, ErrorKind::LimitExceeded);
}

TEST(Svg, ArcToleranceHoldsAfterScaling) {
  // A circle of radius 1 user unit scaled to 1000 mm: arcs must meet the tolerance in mm.
  SvgOptions o;
  o.arc_tolerance_mm = 1e-4;
  auto r = read_svg(R"~(<svg xmlns="http://www.w3.org/2000/svg" width="10mm" height="10mm" viewBox="0 0 10 10"><circle transform="scale(1000)" r="1"/></svg>)~", o);
  ASSERT_TRUE(r);
  double worst = 0;
  for (const auto& s : r->curves[0].segments)
    for (int k = 0; k <= 50; ++k) worst = std::max(worst, std::abs(distance(eval(s, k / 50.0), {0, 0}) - 1000));
  EXPECT_LE(worst, 1e-4);
}

}  // namespace
}  // namespace kerf
