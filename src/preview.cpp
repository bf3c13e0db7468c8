// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/preview.h>

#include <kerf/pieces.h>

#include "format.h"
#include "text_out.h"
#include "utf8.h"

#include <algorithm>
#include <cmath>
#include <span>

namespace kerf {
namespace {

void append_xy(std::string& out, Point p) {
  detail::append_number(out, p.x);
  out += ' ';
  detail::append_number(out, p.y);
}

// Path data is broken into lines of kWrap commands (a newline in an attribute reads as a space):
// libxml2, which rsvg-convert and many other tools parse SVG with, gives up ("Huge input
// lookup") on a document whose path attributes run to megabytes without a line break.
constexpr std::size_t kWrap = 32;

// Path data for a chain of segments (each starting where the previous ends).
void append_segments_d(std::string& d, std::span<const Segment> segs, bool closed) {
  if (segs.empty()) return;
  d += "M";
  append_xy(d, segs.front().start());
  for (std::size_t k = 0; k < segs.size(); ++k) {
    const Segment& s = segs[k];
    if (k % kWrap == kWrap - 1) d += '\n';
    d += s.kind == SegmentKind::Line ? "L" : s.kind == SegmentKind::Quad ? "Q" : "C";
    for (int i = 1; i <= s.degree(); ++i) {
      if (i > 1) d += ' ';
      append_xy(d, s.p[i]);
    }
  }
  if (closed) d += "Z";
}

// Path data for a polyline or polygon.
void append_points_d(std::string& d, const std::vector<Point>& pts, bool closed) {
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i % kWrap == 0 && i > 0) d += '\n';
    d += i ? 'L' : 'M';
    append_xy(d, pts[i]);
  }
  if (closed && !pts.empty()) d += "Z";
}

// The stretch of an art curve as Bézier pieces (wrapping through the start where t0 > t1).
std::vector<Segment> span_segments(const ArtCurve& c, double t0, double t1) {
  std::vector<Segment> out;
  const auto K = static_cast<double>(c.segments.size());
  auto piece = [&](double a, double b) {
    for (std::size_t k = 0; k < c.segments.size(); ++k) {
      const double lo = std::max(a * K - static_cast<double>(k), 0.0), hi = std::min(b * K - static_cast<double>(k), 1.0);
      if (hi > lo) out.push_back(subsegment(c.segments[k], lo, hi));
    }
  };
  if (t0 <= t1) {
    piece(t0, t1);
  } else {
    piece(t0, 1);
    piece(0, t1);
  }
  return out;
}

const char* severity_colour(const std::string& severity) {
  return severity == "error" ? "#d62728" : severity == "warning" ? "#ff7f0e" : "#1f77b4";
}

// XML declaration and the opening <svg> element showing the box (x0, y0, w, h) in mm.
std::string svg_open(double x0, double y0, double w, double h) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\" width=\"" +
         detail::number(w) + "mm\" height=\"" + detail::number(h) + "mm\" viewBox=\"" + detail::number(x0) + " " +
         detail::number(y0) + " " + detail::number(w) + " " + detail::number(h) + "\">\n";
}

// The art's page: its viewport from the origin, and everything drawn (the control bounds).
Box page_box(const Art& art) {
  Box b = art.control_bounds();
  b.add(Point{0, 0});
  b.add(Point{art.width_mm, art.height_mm});
  return b;
}

// A white page over the whole drawing (page_box), and in `line` a hairline width relative to it.
std::string art_page(const Art& art, double& line) {
  const Box b = page_box(art);
  const double w = std::max(b.width(), 1e-3), h = std::max(b.height(), 1e-3);
  line = std::max(w, h) / 1500;
  return svg_open(b.min_x, b.min_y, w, h) + "<rect x=\"" + detail::number(b.min_x) + "\" y=\"" + detail::number(b.min_y) +
         "\" width=\"" + detail::number(w) + "\" height=\"" + detail::number(h) + "\" fill=\"white\"/>\n";
}

// Text for an attribute value: markup escaped, and valid XML 1.0 characters only (the bytes
// come from the input document: a byte that is not UTF-8, a control character or U+FFFE/FFFF
// would make the file unreadable as XML), each invalid one written as U+FFFD.
std::string escape(const std::string& s) {
  std::string r;
  detail::append_utf8(r, s, [](std::string& o, char ch) {
    switch (ch) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') o += detail::kReplacementCharacter;
        else o += ch;
    }
  });
  for (std::size_t k = 0; (k = r.find("\xEF\xBF", k)) != std::string::npos; k += 3)
    if (k + 2 < r.size() && (r[k + 2] == '\xBE' || r[k + 2] == '\xBF')) r.replace(k, 3, detail::kReplacementCharacter);
  return r;
}

}  // namespace

std::string flatten_preview_svg(const Art& art, const Linework& lines) {
  double line = 0;
  std::string o = art_page(art, line);
  o += "<g id=\"art\" inkscape:groupmode=\"layer\" inkscape:label=\"art (Béziers)\" fill=\"none\" stroke-width=\"" +
       detail::number(3 * line) + "\" stroke-opacity=\"0.35\">\n";
  for (const ArtCurve& c : art.curves) {
    const Style& st = art.shapes[c.shape].style;
    const std::string color = st.stroke ? st.stroke->hex().substr(0, 7) : st.fill ? st.fill->hex().substr(0, 7) : "#000000";
    std::string d;
    append_segments_d(d, c.segments, c.closed);
    o += "<path data-curve=\"" + escape(c.id) + "\" stroke=\"" + color + "\" d=\"" + d + "\"/>\n";
  }
  o += "</g>\n";
  o += "<g id=\"polylines\" inkscape:groupmode=\"layer\" inkscape:label=\"flattened polylines\" fill=\"none\" "
       "stroke=\"#d01c8b\" stroke-width=\"" + detail::number(line) + "\">\n";
  for (const Polyline& p : lines.polylines) {
    std::string d;
    append_points_d(d, p.points, false);
    o += "<path data-curve=\"" + escape(art.curves[p.curve].id) + "\" d=\"" + d + "\"/>\n";
  }
  o += "</g>\n";
  if (lines.vertex_count() <= 20000) {
    o += "<g id=\"vertices\" inkscape:groupmode=\"layer\" inkscape:label=\"polyline vertices\" fill=\"#d01c8b\">\n";
    const std::string r = detail::number(1.5 * line);
    for (const Polyline& p : lines.polylines)
      for (const Point& q : p.points) o += "<circle cx=\"" + detail::number(q.x) + "\" cy=\"" + detail::number(q.y) + "\" r=\"" + r + "\"/>\n";
    o += "</g>\n";
  }
  o += "</svg>\n";
  return o;
}

std::string art_svg(const Art& art) {
  std::string o = svg_open(0, 0, art.width_mm, art.height_mm);
  auto paint = [](const std::optional<Color>& c, const char* name) {
    std::string a = std::string(" ") + name + "=\"" + (c ? c->hex().substr(0, 7) : std::string("none")) + "\"";
    if (c && c->a != 255) a += std::string(" ") + name + "-opacity=\"" + detail::number(c->a / 255.0) + "\"";
    return a;
  };
  for (const ArtShape& sh : art.shapes) {
    std::string d;
    for (std::uint32_t k = sh.first_curve; k < sh.first_curve + sh.curve_count; ++k) {
      const ArtCurve& c = art.curves[k];
      if (c.implied_close) {
        const auto drawn = std::span(c.segments).first(c.segments.size() - 1);
        if (drawn.empty()) {  // a single drawn segment's closing line: the fill is empty anyway
          d += "M";
          append_xy(d, c.segments.front().start());
        }
        append_segments_d(d, drawn, false);
      } else {
        append_segments_d(d, c.segments, c.closed);
      }
      d += '\n';
    }
    o += "<path data-shape=\"" + escape(sh.id) + "\"" + paint(sh.style.fill, "fill") +
         (sh.style.fill_rule == FillRule::EvenOdd ? " fill-rule=\"evenodd\"" : "") + paint(sh.style.stroke, "stroke");
    if (sh.style.stroke) o += " stroke-width=\"" + detail::number(sh.style.stroke_width_mm) + "\"";
    o += " d=\"" + d + "\"/>\n";
  }
  o += "</svg>\n";
  return o;
}

namespace {

std::string write_fab_svg(const FabResult& fab, bool curves, const TextSink* sink) {
  detail::TextOut out(sink);
  std::string& o = out.buf();
  // The art's page, so that the sheet lies over the drawing, with what the job made (snapping
  // and rounding may reach a little beyond the art's control bounds).
  Box b = page_box(fab.art);
  for (const Piece& p : fab.pieces)
    for (const Point& q : p.outer) b.add(q);
  for (const Removal& r : fab.removed)
    for (const auto& path : r.paths)
      for (const Point& q : path) b.add(q);
  // The page's origin is (0, 0), or below it on the output grid (multiples of the coarser of
  // the map's and the offsets' grid steps, both powers of two). A reader that maps the
  // document to mm moves the viewBox origin to the viewport's (x − x0), which for grid
  // coordinates is exact: pieces, cuts and regions read back as the doubles written (moved
  // by whole grid steps where the origin is not (0, 0)), still a valid partition.
  const double q = std::max(fab.map.quantum_mm, kGridQuantumMm);
  const double x0 = std::floor(b.min_x / q) * q, y0 = std::floor(b.min_y / q) * q;
  const double w = std::max(b.max_x - x0, 1e-3), h = std::max(b.max_y - y0, 1e-3);
  const double line = std::max(w, h) / 1500;
  out.reserve_whole(detail::ring_output_bytes(fab) + 4096);
  o += svg_open(x0, y0, w, h);
  o += "<g id=\"pieces\" inkscape:groupmode=\"layer\" inkscape:label=\"pieces\" stroke=\"#222\" stroke-width=\"" +
       detail::number(line) + "\" fill-rule=\"evenodd\">\n";
  for (const Piece& p : fab.pieces) {
    std::string d;
    if (curves) {
      for (const auto& ring : piece_curves(p, fab.art)) append_segments_d(d, ring, true);
    } else {
      append_points_d(d, p.outer, true);
      for (const auto& hole : p.holes) append_points_d(d, hole, true);
    }
    std::string ids;
    for (std::uint32_t c : p.curves) ids += (ids.empty() ? "" : " ") + escape(fab.art.curves[c].id);
    const std::string fill = p.fill ? p.fill->hex().substr(0, 7) : "#e6e6e6";
    o += "<path id=\"piece-" + std::to_string(p.id) + "\" data-piece=\"" + std::to_string(p.id) + "\" data-curves=\"" + ids +
         "\" fill=\"" + fill + "\" d=\"" + d + "\"/>\n";
    out.boundary();
  }
  o += "</g>\n<g id=\"removed\" inkscape:groupmode=\"layer\" inkscape:label=\"removed by sanitize\" fill=\"none\" "
       "stroke=\"#e4007c\" stroke-width=\"" + detail::number(2 * line) + "\">\n";
  for (const Removal& r : fab.removed) {
    std::string d;
    for (const auto& path : r.paths) append_points_d(d, path, false);
    o += "<path data-kind=\"" + r.kind + "\" d=\"" + d + "\"/>\n";
    out.boundary();
  }
  if (!fab.cuts.empty()) {
    o += "</g>\n<g id=\"cuts\" inkscape:groupmode=\"layer\" inkscape:label=\"cuts (fit offset)\" fill=\"none\" "
         "stroke=\"#1f4fd1\" stroke-width=\"" + detail::number(line) + "\">\n";
    for (std::size_t k = 0; k < fab.cuts.size(); ++k) {
      const Cut& c = fab.cuts[k];
      std::string d;
      append_points_d(d, c.outer, true);
      for (const auto& hole : c.holes) append_points_d(d, hole, true);
      o += "<path id=\"cut-" + std::to_string(k) + "\" data-piece=\"" + std::to_string(c.piece) + "\" d=\"" + d + "\"/>\n";
      out.boundary();
    }
  }
  if (!fab.issues.empty()) {
    o += "</g>\n<g id=\"issues\" inkscape:groupmode=\"layer\" inkscape:label=\"issues\" fill=\"none\" "
         "stroke=\"#d62728\" stroke-width=\"" + detail::number(2 * line) + "\">\n";
    for (std::size_t k = 0; k < fab.issues.size(); ++k) {
      const OffsetIssue& is = fab.issues[k];
      o += "<circle data-issue=\"" + std::to_string(k) + "\" data-kind=\"" + is.kind + "\" data-piece=\"" + std::to_string(is.piece) +
           "\" cx=\"" + detail::number(is.at.x) + "\" cy=\"" + detail::number(is.at.y) + "\" r=\"" + detail::number(10 * line) + "\"/>\n";
    }
  }
  if (!fab.machining.issues.empty()) {
    o += "</g>\n<g id=\"machining\" inkscape:groupmode=\"layer\" inkscape:label=\"machinability\" stroke-width=\"" +
         detail::number(2 * line) + "\" fill-rule=\"evenodd\">\n";
    for (std::size_t k = 0; k < fab.machining.issues.size(); ++k) {
      const MachiningIssue& is = fab.machining.issues[k];
      const std::string colour = severity_colour(is.severity);
      const std::string attrs = "data-issue=\"" + std::to_string(fab.issues.size() + k) + "\" data-kind=\"" + is.kind + "\" data-piece=\"" +
                                std::to_string(is.piece) + "\" data-measured=\"" + detail::number(is.measured) + "\" data-limit=\"" +
                                detail::number(is.limit) + "\"";
      std::string d;
      for (const Region& r : is.region) {
        append_points_d(d, r.outer, true);
        for (const auto& hole : r.holes) append_points_d(d, hole, true);
      }
      if (is.kind == "concave-curvature")
        for (const CurveSpan& c : is.curves) append_segments_d(d, span_segments(fab.art.curves[c.curve], c.t0, c.t1), false);
      if (!d.empty())
        o += "<path " + attrs + " fill=\"" + (is.kind == "concave-curvature" ? std::string("none") : colour) + "\" fill-opacity=\"0.5\" stroke=\"" +
             colour + "\" d=\"" + d + "\"/>\n";
      if (is.split.size() == 2) {  // the suggested split of an oversize piece, dashed
        std::string sd;
        append_points_d(sd, is.split, false);
        o += "<path " + attrs + " data-split=\"true\" fill=\"none\" stroke=\"#1f4fd1\" stroke-dasharray=\"" + detail::number(12 * line) +
             "\" stroke-width=\"" + detail::number(4 * line) + "\" d=\"" + sd + "\"/>\n";
      }
      o += "<circle " + attrs + " fill=\"none\" stroke=\"" + colour + "\" cx=\"" + detail::number(is.at.x) + "\" cy=\"" +
           detail::number(is.at.y) + "\" r=\"" + detail::number(8 * line) + "\"/>\n";
      out.boundary();
    }
  }
  o += "</g>\n<g id=\"junctions\" inkscape:groupmode=\"layer\" inkscape:label=\"junctions inferred by snapping\" "
       "fill=\"none\" stroke=\"#0a7d32\" stroke-width=\"" + detail::number(2 * line) + "\">\n";
  for (const Junction& j : fab.junctions) {
    std::string d;
    append_points_d(d, {j.at, j.to}, false);
    o += "<path data-junction=\"" + escape(j.id) + "\" d=\"" + d + "\"/>\n<circle cx=\"" + detail::number(j.at.x) +
         "\" cy=\"" + detail::number(j.at.y) + "\" r=\"" + detail::number(4 * line) + "\"/>\n";
  }
  if (!fab.snap_borderline.empty()) {  // open ends whose snapping rounding decided (a snap-borderline warning)
    o += "</g>\n<g id=\"snap-borderline\" inkscape:groupmode=\"layer\" inkscape:label=\"ends at exactly the snapping gap\" "
         "fill=\"none\" stroke=\"#e66101\" stroke-width=\"" + detail::number(2 * line) + "\">\n";
    for (const Point& p : fab.snap_borderline)
      o += "<circle cx=\"" + detail::number(p.x) + "\" cy=\"" + detail::number(p.y) + "\" r=\"" + detail::number(10 * line) + "\"/>\n";
  }
  o += "</g>\n</svg>\n";
  return out.finish();
}

}  // namespace

std::string fab_svg(const FabResult& fab, bool curves) { return write_fab_svg(fab, curves, nullptr); }
void fab_svg(const FabResult& fab, bool curves, const TextSink& sink) { write_fab_svg(fab, curves, &sink); }

namespace {

std::string write_art_issues_svg(const FabResult& fab, const TextSink* sink) {
  detail::TextOut out(sink);
  std::string& o = out.buf();
  const Art& art = fab.art;
  double line = 0;
  o += art_page(art, line);
  o += "<g id=\"art\" inkscape:groupmode=\"layer\" inkscape:label=\"art\" fill=\"none\" stroke=\"#555\" stroke-width=\"" +
       detail::number(line) + "\">\n";
  for (const ArtCurve& c : art.curves) {
    std::string d;
    append_segments_d(d, c.segments, c.closed);
    o += "<path data-curve=\"" + escape(c.id) + "\" d=\"" + d + "\"/>\n";
    out.boundary();
  }
  o += "</g>\n<g id=\"issues\" inkscape:groupmode=\"layer\" inkscape:label=\"machinability issues on the art\" fill=\"none\" "
       "stroke-linecap=\"round\" stroke-opacity=\"0.75\">\n";
  for (std::size_t k = 0; k < fab.machining.issues.size(); ++k) {
    const MachiningIssue& is = fab.machining.issues[k];
    const std::string issue = "data-issue=\"" + std::to_string(fab.issues.size() + k) + "\" ";
    const std::string colour = severity_colour(is.severity);
    const std::string title = "<title>" + is.kind + " (" + is.severity + "), piece " + std::to_string(is.piece) + ": measured " +
                              detail::number(is.measured) + ", limit " + detail::number(is.limit) + "</title>";
    for (const CurveSpan& c : is.curves) {
      std::string d;
      append_segments_d(d, span_segments(art.curves[c.curve], c.t0, c.t1), false);
      if (d.empty()) continue;
      o += "<path " + issue + "data-kind=\"" + is.kind + "\" data-piece=\"" + std::to_string(is.piece) + "\" data-curve=\"" +
           escape(art.curves[c.curve].id) + "\" data-t0=\"" + detail::number(c.t0) + "\" data-t1=\"" + detail::number(c.t1) +
           "\" stroke=\"" + colour + "\" stroke-width=\"" + detail::number(6 * line) + "\" d=\"" + d + "\">" + title + "</path>\n";
    }
    o += "<circle " + issue + "data-kind=\"" + is.kind + "\" data-piece=\"" + std::to_string(is.piece) + "\" stroke=\"" + colour +
         "\" stroke-width=\"" + detail::number(2 * line) + "\" cx=\"" + detail::number(is.at.x) + "\" cy=\"" +
         detail::number(is.at.y) + "\" r=\"" + detail::number(10 * line) + "\">" + title + "</circle>\n";
    out.boundary();
  }
  o += "</g>\n</svg>\n";
  return out.finish();
}

}  // namespace

std::string art_issues_svg(const FabResult& fab) { return write_art_issues_svg(fab, nullptr); }
void art_issues_svg(const FabResult& fab, const TextSink& sink) { write_art_issues_svg(fab, &sink); }

}  // namespace kerf
