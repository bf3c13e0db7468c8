// SPDX-License-Identifier: GPL-3.0-or-later
// What kerf reads against what a browser-grade renderer draws: every corpus SVG is rendered by
// librsvg (rsvg-convert) as it stands and as kerf read it (art_svg: exact Béziers in mm with the
// resolved paint), and the two images must agree. Two passes, each with a user style sheet laid
// over both documents: the geometry pass fills every shape black with strokes off, so a misread
// coordinate, transform, unit, arc, <use>, <switch> or display shows wherever a shape encloses
// area; the paint pass keeps each shape's own fill (strokes off), so a misread colour, fill
// rule, opacity or style sheet shows. Text, images and foreign objects (kerf skips them, with a
// warning) are hidden in both; so are line caps and widths, which do not survive non-uniform
// transforms in kerf's stroke model (a display width) and are not geometry.

#include <kerf/preview.h>
#include <kerf/svg.h>

#include "test_util.h"

#include <gtest/gtest.h>
#include <png.h>
#include <pugixml.hpp>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include <unistd.h>

namespace kerf {
namespace {

namespace fs = std::filesystem;

struct Image {
  int w = 0, h = 0;
  std::vector<std::uint8_t> rgb;
  const std::uint8_t* at(int x, int y) const { return &rgb[3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x))]; }
};

std::optional<Image> read_png(const std::string& path) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str())) return std::nullopt;
  img.format = PNG_FORMAT_RGB;
  Image out;
  out.w = static_cast<int>(img.width), out.h = static_cast<int>(img.height);
  out.rgb.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out.rgb.data(), 0, nullptr)) return std::nullopt;
  return out;
}

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

bool have_rsvg() { return std::system("rsvg-convert --version > /dev/null 2>&1") == 0; }

bool render(const std::string& svg, const std::string& css, const std::string& png) {
  const std::string cmd = "rsvg-convert -s " + quoted(css) + " -w 300 -b white " + quoted(svg) + " -o " + quoted(png) + " 2>/dev/null";
  return std::system(cmd.c_str()) == 0;
}

bool close(const std::uint8_t* a, const std::uint8_t* b) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(int{a[k]} - int{b[k]}) > 96) return false;
  return true;
}

// Pixels of the common area where the images differ: a colour that the other image has nowhere
// within a pixel (anti-aliased edges and a pixel of rounding in the page size are not misreads).
std::size_t mismatches(const Image& a, const Image& b) {
  const int w = std::min(a.w, b.w), h = std::min(a.h, b.h);
  auto found_near = [&](const Image& in, int x, int y, const std::uint8_t* c) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int u = x + dx, v = y + dy;
        if (u >= 0 && v >= 0 && u < w && v < h && close(in.at(u, v), c)) return true;
      }
    return false;
  };
  std::size_t bad = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint8_t *p = a.at(x, y), *q = b.at(x, y);
      if (close(p, q)) continue;
      if (found_near(b, x, y, p) && found_near(a, x, y, q)) continue;
      ++bad;
    }
  return bad;
}

// The page is the document's only when it says so: without a positive width and height or a
// viewBox, SVG leaves it to the viewer (librsvg takes the drawing's bounds, kerf 100 x 100 px).
bool has_page(const std::string& file) {
  pugi::xml_document doc;
  if (!doc.load_file(file.c_str())) return false;
  const pugi::xml_node root = doc.document_element();
  auto positive = [&](const char* a) { return std::strtod(root.attribute(a).value(), nullptr) > 0; };
  return root.attribute("viewBox") || (positive("width") && positive("height"));
}

// Where librsvg 2.54 (Debian 12's) departs from SVG, kerf follows SVG: these files must differ
// (so that the list goes when librsvg or kerf changes).
const std::map<std::string, std::string> kLibrsvgDepartures = {
    {"shapes/polygon/ignore-odd-points.svg", "librsvg drops a polygon with an odd number of coordinates; SVG renders up to the error"},
    {"shapes/polygon/stop-processing-on-invalid-data.svg", "librsvg drops a polygon with invalid points; SVG renders up to the error"},
    {"w3c-shapes-polygon-03-t.svg", "librsvg drops a polygon with an odd number of coordinates (the test asks for it to be drawn)"},
    {"shapes/rect/q-values.svg", "librsvg does not know the Q unit (CSS Values 3: a quarter millimetre)"},
    {"structure/style/invalid-type.svg", "librsvg applies a <style> whose type is not text/css"},
    {"shapes/rect/invalid-coordinates.svg", "x=\"inherit\" is not a length; librsvg takes the parent's x attribute, kerf 0 with a warning"}};

std::string departure(const std::string& file) {
  for (const auto& [tail, why] : kLibrsvgDepartures)
    if (file.size() >= tail.size() && file.compare(file.size() - tail.size(), tail.size(), tail) == 0) return why;
  return {};
}

// Warnings that say kerf draws differently on purpose: what it does not apply (clipping, masks,
// filters, geometry set by CSS, style sheet parts), and entities it does not expand.
const std::set<std::string> kNotCompared = {"ignored-attribute", "ignored-property", "css-skipped", "entities-not-expanded"};

struct Outcome {
  std::string file;
  double geometry = 0, paint = 0;  // mismatching share of the page, -1 when not compared
  std::string why;
};

TEST(Render, KerfReadsWhatLibrsvgDraws) {
  if (test::corpus_dir().empty()) {
    if (test::in_ci()) FAIL() << "the shared corpus (../shared/corpus) is missing";
    GTEST_SKIP() << "shared corpus not found";
  }
  if (!have_rsvg()) {
    if (test::in_ci()) FAIL() << "rsvg-convert (Debian: librsvg2-bin) is missing";
    GTEST_SKIP() << "rsvg-convert not found (Debian: librsvg2-bin)";
  }
  const fs::path work = fs::temp_directory_path() / ("kerf-render-" + std::to_string(::getpid()));
  fs::create_directories(work);
  const std::string geometry_css = (work / "geometry.css").string(), paint_css = (work / "paint.css").string();
  std::ofstream(geometry_css) << "* { fill: #000000 !important; fill-opacity: 1 !important; opacity: 1 !important; stroke: none !important }\n"
                                 "text, image, foreignObject { display: none !important }\n";
  std::ofstream(paint_css) << "* { stroke: none !important; opacity: 1 !important }\n"
                              "text, image, foreignObject { display: none !important }\n";

  const std::vector<std::string> files = test::files_under(test::corpus_dir(), ".svg");
  std::vector<Outcome> outcomes(files.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&](int t) {
    for (std::size_t i; (i = next++) < files.size();) {
      Outcome& o = outcomes[i];
      o.file = files[i];
      o.geometry = o.paint = -1;
      auto art = read_svg_file(files[i]);
      if (!art) {
        o.why = "not read";
        continue;
      }
      if (!has_page(files[i])) {
        o.why = "no page";
        continue;
      }
      bool skip = false, paint_server = false;
      for (const Warning& w : art->warnings) {
        skip = skip || kNotCompared.count(w.code) > 0;
        paint_server = paint_server || w.code == "paint-server";
      }
      if (skip) {
        o.why = "kerf says it draws differently";
        continue;
      }
      const std::string base = (work / ("t" + std::to_string(t))).string();
      std::ofstream(base + ".svg") << art_svg(*art);
      for (const bool paint : {false, true}) {
        if (paint && paint_server) break;  // gradients are one colour to kerf, with a warning
        const std::string& css = paint ? paint_css : geometry_css;
        if (!render(files[i], css, base + "-in.png")) {
          o.why = "librsvg cannot render it";
          break;
        }
        ASSERT_TRUE(render(base + ".svg", css, base + "-kerf.png")) << "librsvg cannot render kerf's art_svg of " << files[i];
        const auto a = read_png(base + "-in.png"), b = read_png(base + "-kerf.png");
        ASSERT_TRUE(a && b) << files[i];
        double& share = paint ? o.paint : o.geometry;
        if (std::abs(a->w - b->w) > 1 || std::abs(a->h - b->h) > 1) {
          share = 1;  // the page itself is misread
          o.why = "page " + std::to_string(a->w) + " x " + std::to_string(a->h) + " px, kerf's " + std::to_string(b->w) + " x " +
                  std::to_string(b->h);
        } else {
          share = static_cast<double>(mismatches(*a, *b)) / (static_cast<double>(a->w) * a->h);
        }
      }
    }
  };
  std::vector<std::thread> pool;
  const unsigned n = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  for (unsigned t = 0; t < n; ++t) pool.emplace_back(worker, static_cast<int>(t));
  for (auto& t : pool) t.join();
  fs::remove_all(work);

  // A read is wrong where more than 0.1 % of the page differs beyond a pixel's tolerance.
  constexpr double kMaxShare = 0.001;
  std::size_t compared = 0, painted = 0;
  std::map<std::string, std::size_t> skipped;
  for (const Outcome& o : outcomes) {
    if (o.geometry < 0) {
      ++skipped[o.why];
      continue;
    }
    ++compared;
    painted += o.paint >= 0;
    if (const std::string why = departure(o.file); !why.empty()) {
      EXPECT_GT(std::max(o.geometry, o.paint), kMaxShare) << o.file << " now matches librsvg: " << why << "? Update the list.";
      continue;
    }
    EXPECT_LE(o.geometry, kMaxShare) << o.file << ": the geometry differs from librsvg's " << o.why;
    EXPECT_LE(o.paint, kMaxShare) << o.file << ": the paint differs from librsvg's " << o.why;
  }
  std::cout << "compared " << compared << " of " << files.size() << " corpus SVGs with librsvg (paint too: " << painted << ")";
  for (const auto& [why, count] : skipped) std::cout << "; " << why << ": " << count;
  std::cout << "\n";
  // Most of the corpus is compared: the test cannot pass by comparing nothing.
  EXPECT_GT(compared, files.size() * 3 / 4);
}

}  // namespace
}  // namespace kerf
