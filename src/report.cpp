// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/report.h>

#include "format.h"
#include "json_writer.h"
#include "text_out.h"

#include <algorithm>
#include <map>

namespace kerf {
namespace {

using detail::JsonWriter;

void point(JsonWriter& w, Point p) { w.begin_array().value(p.x).value(p.y).end_array(); }

void ring(JsonWriter& w, const std::vector<Point>& r) {
  w.begin_array();
  for (const Point& p : r) point(w, p);
  w.end_array();
}

void color(JsonWriter& w, const std::optional<Color>& c) {
  if (c) w.value(c->hex());
  else w.null();
}

void warning(JsonWriter& w, const Warning& x) {
  w.begin_object().field("code", x.code).field("message", x.message);
  if (x.where.line > 0) w.field("line", x.where.line).field("column", x.where.column);
  if (!x.where.element.empty()) w.field("element", x.where.element);
  w.end_object();
}

// The reader's warnings, then the job's stages' (when given).
void warnings(JsonWriter& w, const Art& art, const std::vector<Warning>* stages = nullptr) {
  w.key("warnings").begin_array();
  for (const auto& x : art.warnings) warning(w, x);
  if (stages)
    for (const auto& x : *stages) warning(w, x);
  w.end_array();
}

// Curve indices as their ids.
void curve_ids(JsonWriter& w, const Art& art, const std::vector<std::uint32_t>& curves) {
  w.begin_array();
  for (std::uint32_t c : curves) w.value(art.curves[c].id);
  w.end_array();
}

// A cut's members (inside an object the caller opened).
void cut_members(JsonWriter& w, const Cut& c) {
  w.key("outer");
  ring(w, c.outer);
  w.key("holes").begin_array();
  for (const auto& h : c.holes) ring(w, h);
  w.end_array();
  w.field("area", c.area);
}

// Ends a complete document with a newline and hands over the text (the whole of it, or what is
// left when it goes to a sink).
std::string finish(detail::TextOut& text, const JsonWriter& w) {
  assert(w.complete());
  (void)w;
  text.buf() += '\n';
  return text.finish();
}

}  // namespace

std::string describe(const Warning& w) {
  std::string s = "warning[" + w.code + "]: " + w.message;
  if (w.where.line > 0) s += " (line " + std::to_string(w.where.line) + ", column " + std::to_string(w.where.column) + ")";
  return s;
}

std::string flatten_report_json(const Art& art, const Linework& lines) {
  detail::TextOut text(nullptr);
  std::string& out = text.buf();
  JsonWriter w(out);
  w.begin_object().field("units", "mm").field("tolerance", lines.tolerance_mm).field("width", art.width_mm).field("height", art.height_mm);
  w.key("curves").begin_array();
  std::size_t pl = 0;
  for (std::size_t ci = 0; ci < art.curves.size(); ++ci) {
    const ArtCurve& c = art.curves[ci];
    const ArtShape& sh = art.shapes[c.shape];
    w.begin_object().field("id", c.id).field("shape", sh.id).field("element", sh.element).field("closed", c.closed);
    w.key("stroke");
    color(w, sh.style.stroke);
    w.key("fill");
    color(w, sh.style.fill);
    w.field("fill_rule", sh.style.fill_rule == FillRule::EvenOdd ? "evenodd" : "nonzero").field("stroke_width", sh.style.stroke_width_mm);
    w.key("segments").begin_array();
    for (const Segment& s : c.segments) {
      w.begin_object().field("kind", to_string(s.kind)).key("points").begin_array();
      for (int i = 0; i <= s.degree(); ++i) point(w, s.p[i]);
      w.end_array().end_object();
    }
    w.end_array();
    while (pl < lines.polylines.size() && lines.polylines[pl].curve < ci) ++pl;
    const Polyline* p = pl < lines.polylines.size() && lines.polylines[pl].curve == ci ? &lines.polylines[pl] : nullptr;
    w.key("polyline").begin_array();
    if (p)
      for (const Point& q : p->points) point(w, q);
    w.end_array().key("provenance").begin_array();
    if (p)
      for (const auto& v : p->provenance) w.begin_array().value(v.segment).value(v.t).end_array();
    w.end_array().end_object();
  }
  w.end_array();
  warnings(w, art);
  w.key("stats")
      .begin_object()
      .field("shapes", art.shapes.size())
      .field("curves", art.curves.size())
      .field("segments", art.segment_count())
      .field("vertices", lines.vertex_count())
      .end_object();
  w.end_object();
  return finish(text, w);
}

namespace {

std::string write_fab_report(const FabResult& fab, const TextSink* sink) {
  const Art& art = fab.art;
  detail::TextOut text(sink);
  text.reserve_whole(detail::ring_output_bytes(fab));
  std::string& out = text.buf();
  JsonWriter w(out);
  w.begin_object().field("units", "mm").field("tolerance", fab.lines.tolerance_mm).field("quantum", fab.map.quantum_mm);
  std::map<std::uint32_t, std::vector<const Cut*>> cuts_of;
  for (const Cut& c : fab.cuts) cuts_of[c.piece].push_back(&c);
  w.key("pieces").begin_array();
  for (const Piece& p : fab.pieces) {
    w.begin_object().field("id", p.id).field("area", p.area).key("fill");
    color(w, p.fill);
    w.key("curves");
    curve_ids(w, art, p.curves);
    w.key("outer");
    ring(w, p.outer);
    w.key("holes").begin_array();
    for (const auto& h : p.holes) ring(w, h);
    w.end_array().key("runs").begin_array();
    for (const Run& r : p.runs) {
      w.begin_object().field("ring", r.ring).field("curve", art.curves[r.curve].id).field("t0", r.t0).field("t1", r.t1);
      if (r.connector) w.field("connector", true);  // a snap junction's line from the curve's end
      w.end_object();
    }
    w.end_array();
    if (!fab.cuts.empty() || !fab.issues.empty()) {
      w.key("cuts").begin_array();
      if (auto it = cuts_of.find(p.id); it != cuts_of.end())
        for (const Cut* c : it->second) {
          w.begin_object();
          cut_members(w, *c);
          w.end_object();
        }
      w.end_array();
    }
    w.end_object();
    text.boundary();
  }
  w.end_array();
  w.key("removed").begin_array();
  for (const Removal& r : fab.removed) {
    w.begin_object().field("kind", r.kind).key("at");
    point(w, r.at);
    w.field("size", r.size);
    if (r.kind != "dangling-edges") w.field("width", r.width).field("merged", r.merged);
    w.key("curves");
    curve_ids(w, art, r.curves);
    w.end_object();
  }
  w.end_array();
  w.key("junctions").begin_array();
  for (const Junction& jn : fab.junctions) {
    w.begin_object().field("id", jn.id).field("kind", jn.kind).key("curves");
    curve_ids(w, art, jn.curves);
    w.key("at");
    point(w, jn.at);
    w.key("to");
    point(w, jn.to);
    w.field("distance", jn.distance).end_object();
  }
  w.end_array();
  w.key("snap_borderline").begin_array();  // open ends whose snapping rounding decided
  for (const Point& p : fab.snap_borderline) point(w, p);
  w.end_array();
  w.key("issues").begin_array();
  for (const OffsetIssue& is : fab.issues) {
    w.begin_object().field("kind", is.kind).field("severity", is.severity).field("piece", is.piece).key("at");
    point(w, is.at);
    w.field("measured", is.measured).field("limit", is.limit).end_object();
  }
  for (const MachiningIssue& is : fab.machining.issues) {
    w.begin_object().field("kind", is.kind).field("severity", is.severity).field("piece", is.piece).key("at");
    point(w, is.at);
    w.field("measured", is.measured).field("limit", is.limit);
    if (is.kind == "unreachable" || is.kind == "fragile") w.field("width", is.width);
    if (is.kind == "oversize") {
      w.key("split");  // [] when no single straight split makes both sides fit
      ring(w, is.split);
    }
    if (!is.curves.empty())  // the first (most) responsible curve inline, all of them in "curves"
      w.field("curve", art.curves[is.curves[0].curve].id).field("t0", is.curves[0].t0).field("t1", is.curves[0].t1);
    w.key("curves").begin_array();
    for (const CurveSpan& c : is.curves) w.begin_object().field("curve", art.curves[c.curve].id).field("t0", c.t0).field("t1", c.t1).end_object();
    w.end_array().end_object();
    text.boundary();
  }
  w.end_array();
  if (fab.machining.tool_radius_mm > 0) {
    w.key("machining")
        .begin_object()
        .field("bit_diameter", 2 * fab.machining.tool_radius_mm)
        .field("arc_tolerance", fab.machining.arc_tolerance_mm)
        .field("errors", fab.machining.count("error"))
        .field("warnings", fab.machining.count("warning"));
    w.key("compensated_cuts").begin_array();
    if (std::any_of(fab.machining.issues.begin(), fab.machining.issues.end(), [](const MachiningIssue& i) { return i.kind == "compensated"; }))
      for (const Cut& c : fab.machining.compensated) {
        w.begin_object();
        cut_members(w, c);
        w.field("piece", c.piece).end_object();
        text.boundary();
      }
    w.end_array().end_object();
  }
  warnings(w, art, &fab.warnings);
  w.key("stats")
      .begin_object()
      .field("curves", art.curves.size())
      .field("junctions", fab.junctions.size())
      .field("segments", art.segment_count())
      .field("polyline_vertices", fab.lines.vertex_count())
      .field("crossings", fab.map_stats.crossings)
      .field("contacts", fab.map_stats.contacts)
      .field("vertices", fab.map.vertices.size())
      .field("edges", fab.map.edges.size())
      .field("faces", fab.map.faces.size())
      .field("components", fab.map.components)
      .field("pieces", fab.pieces.size())
      .field("cuts", fab.cuts.size());
  w.key("timings_ms").begin_object();
  for (const auto& [stage, ms] : fab.timings_ms) w.field(stage, ms);
  w.end_object().end_object();
  w.end_object();
  return finish(text, w);
}

}  // namespace

std::string fab_report_json(const FabResult& fab) { return write_fab_report(fab, nullptr); }
void fab_report_json(const FabResult& fab, const TextSink& sink) { write_fab_report(fab, &sink); }

}  // namespace kerf
