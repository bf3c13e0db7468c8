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
// Render.PiecesRepaintTheDrawing does the same for the fabrication pieces: with snapping and
// sanitize off, the pieces filled with their colours (the planar map's faces, coloured by the
// topmost fill over them) must repaint the drawing as librsvg paints it.

#include <kerf/fabricate.h>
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

// librsvg's image of an SVG file, 300 px wide on white, under a user style sheet unless empty.
bool render(const std::string& svg, const std::string& css, const std::string& png) {
  const std::string cmd = "rsvg-convert " + (css.empty() ? std::string() : "-s " + quoted(css) + " ") + "-w 300 -b white " + quoted(svg) +
                          " -o " + quoted(png) + " 2>/dev/null";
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
  double geometry = -1, paint = -1;  // share of the page that differs; -1 when not compared
  std::string why;                   // why not compared, or what differs
};

// The shared corpus and rsvg-convert, or a skip (a failure in CI).
bool prerequisites() {
  if (test::corpus_dir().empty()) {
    if (test::in_ci()) ADD_FAILURE() << "the shared corpus (../shared/corpus) is missing";
    return false;
  }
  if (!have_rsvg()) {
    if (test::in_ci()) ADD_FAILURE() << "rsvg-convert (Debian: librsvg2-bin) is missing";
    return false;
  }
  return true;
}

// A scratch folder with the two user style sheets, removed at the end.
struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("kerf-render-" + std::to_string(::getpid()));
  std::string geometry_css = (dir / "geometry.css").string(), paint_css = (dir / "paint.css").string();
  Scratch() {
    fs::create_directories(dir);
    std::ofstream(geometry_css) << "* { fill: #000000 !important; fill-opacity: 1 !important; opacity: 1 !important; stroke: none !important }\n"
                                   "text, image, foreignObject { display: none !important }\n";
    std::ofstream(paint_css) << "* { stroke: none !important; opacity: 1 !important }\n"
                                "text, image, foreignObject { display: none !important }\n";
  }
  ~Scratch() { fs::remove_all(dir); }
  std::string file(int worker, const std::string& name) const { return (dir / ("t" + std::to_string(worker) + name)).string(); }
};

// fn(i, worker) for every corpus file i, on up to four threads.
template <class Fn>
void for_each_file(const std::vector<std::string>& files, Fn&& fn) {
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  const unsigned n = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  for (unsigned t = 0; t < n; ++t)
    pool.emplace_back([&, t] {
      for (std::size_t i; (i = next++) < files.size();) fn(i, static_cast<int>(t));
    });
  for (auto& t : pool) t.join();
}

// Why a read document is not compared ("" when it is): no page of its own, or a warning that
// kerf draws it differently on purpose.
std::string not_compared(const std::string& file, const Art& art) {
  if (!has_page(file)) return "no page";
  for (const Warning& w : art.warnings)
    if (kNotCompared.count(w.code)) return "kerf says it draws differently";
  return {};
}

// fn(outcome, art, worker) for every corpus file that reads and is to be compared, on up to four
// threads; the others' outcomes say why not.
template <class Fn>
std::vector<Outcome> for_each_comparable(const std::vector<std::string>& files, Fn&& fn) {
  std::vector<Outcome> outcomes(files.size());
  for_each_file(files, [&](std::size_t i, int t) {
    Outcome& o = outcomes[i];
    o.file = files[i];
    auto art = read_svg_file(files[i]);
    if (!art) {
      o.why = "not read";
      return;
    }
    if (o.why = not_compared(files[i], *art); !o.why.empty()) return;
    fn(o, *art, t);
  });
  return outcomes;
}

bool has_warning(const Art& art, const std::string& code) {
  return std::any_of(art.warnings.begin(), art.warnings.end(), [&](const Warning& w) { return w.code == code; });
}

// The share of the page where librsvg's images of `original` and `ours` under `css` (none when
// empty) differ; 1 with `why` set when the pages differ by more than a pixel; nullopt when
// librsvg cannot render the original.
std::optional<double> compare(const std::string& original, const std::string& ours, const std::string& css, const std::string& css_ours,
                              const std::string& png, std::string& why) {
  if (!render(original, css, png + "-in.png")) return std::nullopt;
  EXPECT_TRUE(render(ours, css_ours, png + "-kerf.png")) << "librsvg cannot render kerf's " << ours << " for " << original;
  const auto a = read_png(png + "-in.png"), b = read_png(png + "-kerf.png");
  EXPECT_TRUE(a && b) << original;
  if (!a || !b) return 1.0;
  if (std::abs(a->w - b->w) > 1 || std::abs(a->h - b->h) > 1) {
    why = "page " + std::to_string(a->w) + " x " + std::to_string(a->h) + " px, kerf's " + std::to_string(b->w) + " x " + std::to_string(b->h);
    return 1.0;
  }
  return static_cast<double>(mismatches(*a, *b)) / (static_cast<double>(a->w) * a->h);
}

// A read is wrong where more than 0.1 % of the page differs beyond a pixel's tolerance.
constexpr double kMaxShare = 0.001;

// The verdicts: each compared file within kMaxShare (the listed librsvg departures beyond it),
// and most of the corpus compared, so that the test cannot pass by comparing nothing.
void judge(const std::vector<Outcome>& outcomes, const char* what, std::size_t min_compared) {
  std::size_t compared = 0, painted = 0;
  std::map<std::string, std::size_t> skipped;
  for (const Outcome& o : outcomes) {
    if (o.geometry < 0 && o.paint < 0) {
      ++skipped[o.why];
      continue;
    }
    ++compared;
    painted += o.paint >= 0;
    if (const std::string why = departure(o.file); !why.empty()) {
      EXPECT_GT(std::max(o.geometry, o.paint), kMaxShare) << o.file << " now matches librsvg: " << why << "? Update the list.";
      continue;
    }
    EXPECT_LE(o.geometry, kMaxShare) << o.file << ": the geometry of " << what << " differs from librsvg's " << o.why;
    EXPECT_LE(o.paint, kMaxShare) << o.file << ": the paint of " << what << " differs from librsvg's " << o.why;
  }
  std::cout << what << ": compared " << compared << " of " << outcomes.size() << " corpus SVGs with librsvg (paint: " << painted << ")";
  for (const auto& [why, count] : skipped) std::cout << "; " << why << ": " << count;
  std::cout << "\n";
  EXPECT_GE(compared, min_compared);
}

TEST(Render, KerfReadsWhatLibrsvgDraws) {
  if (!prerequisites()) GTEST_SKIP() << "needs the shared corpus and rsvg-convert (librsvg2-bin)";
  const Scratch work;
  const std::vector<std::string> files = test::files_under(test::corpus_dir(), ".svg");
  const auto outcomes = for_each_comparable(files, [&](Outcome& o, Art& art, int t) {
    const std::string ours = work.file(t, ".svg");
    std::ofstream(ours) << art_svg(art);
    const auto g = compare(o.file, ours, work.geometry_css, work.geometry_css, work.file(t, "g"), o.why);
    if (!g) {
      o.why = "librsvg cannot render it";
      return;
    }
    o.geometry = *g;
    // Gradients are one colour to kerf, with a warning: the geometry pass only.
    if (!has_warning(art, "paint-server")) o.paint = compare(o.file, ours, work.paint_css, work.paint_css, work.file(t, "p"), o.why).value_or(-1);
  });
  judge(outcomes, "what kerf read", files.size() * 3 / 4);
}

// The pieces of the fab job, snapping and sanitize off so that they are the planar map's faces
// as drawn, filled with the colour extract_pieces gives each (the topmost fill over it), must
// repaint the drawing. Translucent fills are left out: a piece takes its topmost fill, not the
// blend that a renderer paints.
TEST(Render, PiecesRepaintTheDrawing) {
  if (!prerequisites()) GTEST_SKIP() << "needs the shared corpus and rsvg-convert (librsvg2-bin)";
  const Scratch work;
  const std::vector<std::string> files = test::files_under(test::corpus_dir(), ".svg");
  FabOptions opt;
  opt.snap.gap_mm = 0;
  opt.sanitize = SanitizeOptions{};
  const auto outcomes = for_each_comparable(files, [&](Outcome& o, Art& art, int t) {
    if (has_warning(art, "paint-server")) {
      o.why = "gradients";
      return;
    }
    for (const ArtShape& sh : art.shapes)
      if (sh.style.fill && sh.style.fill->a != 255) o.why = "translucent fills";
    if (!o.why.empty()) return;
    const double w = art.width_mm, h = art.height_mm;
    auto fab = fabricate(std::move(art), opt);
    if (!fab) {
      o.why = "not fabricated: " + std::string(to_string(fab.error().kind));
      return;
    }
    // One path per colour, nonzero: the pieces' outer rings all turn one way and their holes the
    // other, so a ring two pieces share cancels inside the path and leaves no seam.
    std::map<std::string, std::string> by_colour;
    char xy[64];
    for (const Piece& p : fab->pieces) {
      if (!p.fill) continue;
      std::string& d = by_colour[p.fill->hex().substr(0, 7)];
      auto ring = [&](const std::vector<Point>& r) {
        for (std::size_t k = 0; k < r.size(); ++k) {
          std::snprintf(xy, sizeof xy, "%c%.17g %.17g", k ? 'L' : 'M', r[k].x, r[k].y);
          d += xy;
        }
        d += "Z\n";
      };
      ring(p.outer);
      for (const auto& hole : p.holes) ring(hole);
    }
    std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(w) + "mm\" height=\"" +
                      std::to_string(h) + "mm\" viewBox=\"0 0 " + std::to_string(w) + " " + std::to_string(h) + "\">\n";
    for (const auto& [c, d] : by_colour) svg += "<path fill=\"" + c + "\" d=\"" + d + "\"/>\n";
    svg += "</svg>\n";
    const std::string ours = work.file(t, "-pieces.svg");
    std::ofstream(ours) << svg;
    const auto p = compare(o.file, ours, work.paint_css, {}, work.file(t, "q"), o.why);
    if (!p) {
      o.why = "librsvg cannot render it";
      return;
    }
    o.paint = *p;
  });
  judge(outcomes, "the pieces", files.size() / 2);
}

}  // namespace
}  // namespace kerf
