// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/report.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>

namespace kerf {
namespace {

using Json = nlohmann::ordered_json;

Json point_json(Point p) { return Json::array({p.x == 0 ? 0.0 : p.x, p.y == 0 ? 0.0 : p.y}); }

Json color_json(const std::optional<Color>& c) { return c ? Json(c->hex()) : Json(nullptr); }

Json warning_json(const Warning& w) {
  Json j;
  j["code"] = w.code;
  j["message"] = w.message;
  if (w.where.line > 0) {
    j["line"] = w.where.line;
    j["column"] = w.where.column;
  }
  if (!w.where.element.empty()) j["element"] = w.where.element;
  return j;
}

// Curve indices as their ids.
Json curve_ids(const Art& art, const std::vector<std::uint32_t>& curves) {
  Json a = Json::array();
  for (std::uint32_t c : curves) a.push_back(art.curves[c].id);
  return a;
}

}  // namespace

std::string describe(const Warning& w) {
  std::string s = "warning[" + w.code + "]: " + w.message;
  if (w.where.line > 0) s += " (line " + std::to_string(w.where.line) + ", column " + std::to_string(w.where.column) + ")";
  return s;
}

std::string flatten_report_json(const Art& art, const Linework& lines) {
  Json j;
  j["units"] = "mm";
  j["tolerance"] = lines.tolerance_mm;
  j["width"] = art.width_mm;
  j["height"] = art.height_mm;
  Json curves = Json::array();
  std::size_t pl = 0;
  for (std::size_t ci = 0; ci < art.curves.size(); ++ci) {
    const ArtCurve& c = art.curves[ci];
    const ArtShape& sh = art.shapes[c.shape];
    Json jc;
    jc["id"] = c.id;
    jc["shape"] = sh.id;
    jc["element"] = sh.element;
    jc["closed"] = c.closed;
    jc["stroke"] = color_json(sh.style.stroke);
    jc["fill"] = color_json(sh.style.fill);
    jc["fill_rule"] = sh.style.fill_rule == FillRule::EvenOdd ? "evenodd" : "nonzero";
    jc["stroke_width"] = sh.style.stroke_width_mm;
    Json segs = Json::array();
    for (const Segment& s : c.segments) {
      Json js;
      js["kind"] = to_string(s.kind);
      Json pts = Json::array();
      for (int i = 0; i <= s.degree(); ++i) pts.push_back(point_json(s.p[i]));
      js["points"] = std::move(pts);
      segs.push_back(std::move(js));
    }
    jc["segments"] = std::move(segs);
    Json poly = Json::array(), prov = Json::array();
    while (pl < lines.polylines.size() && lines.polylines[pl].curve < ci) ++pl;
    if (pl < lines.polylines.size() && lines.polylines[pl].curve == ci) {
      const Polyline& p = lines.polylines[pl];
      for (std::size_t i = 0; i < p.points.size(); ++i) {
        poly.push_back(point_json(p.points[i]));
        prov.push_back(Json::array({p.provenance[i].segment, p.provenance[i].t}));
      }
    }
    jc["polyline"] = std::move(poly);
    jc["provenance"] = std::move(prov);
    curves.push_back(std::move(jc));
  }
  j["curves"] = std::move(curves);
  Json warns = Json::array();
  for (const auto& w : art.warnings) warns.push_back(warning_json(w));
  j["warnings"] = std::move(warns);
  Json stats;
  stats["shapes"] = art.shapes.size();
  stats["curves"] = art.curves.size();
  stats["segments"] = art.segment_count();
  stats["vertices"] = lines.vertex_count();
  j["stats"] = std::move(stats);
  return j.dump() + "\n";
}

std::string fab_report_json(const FabResult& fab) {
  const Art& art = fab.art;
  Json j;
  j["units"] = "mm";
  j["tolerance"] = fab.lines.tolerance_mm;
  j["quantum"] = fab.map.quantum_mm;
  std::map<std::uint32_t, std::vector<const Cut*>> cuts_of;
  for (const Cut& c : fab.cuts) cuts_of[c.piece].push_back(&c);
  Json pieces = Json::array();
  auto ring_json = [](const std::vector<Point>& r) {
    Json a = Json::array();
    for (const Point& p : r) a.push_back(point_json(p));
    return a;
  };
  auto cut_json = [&](const Cut& c) {
    Json hs = Json::array();
    for (const auto& h : c.holes) hs.push_back(ring_json(h));
    return Json{{"outer", ring_json(c.outer)}, {"holes", std::move(hs)}, {"area", c.area}};
  };
  for (const Piece& p : fab.pieces) {
    Json jp;
    jp["id"] = p.id;
    jp["area"] = p.area;
    jp["fill"] = color_json(p.fill);
    jp["curves"] = curve_ids(art, p.curves);
    jp["outer"] = ring_json(p.outer);
    Json holes = Json::array();
    for (const auto& h : p.holes) holes.push_back(ring_json(h));
    jp["holes"] = std::move(holes);
    Json runs = Json::array();
    for (const Run& r : p.runs) {
      runs.push_back(Json{{"ring", r.ring}, {"curve", art.curves[r.curve].id}, {"t0", r.t0}, {"t1", r.t1}});
      if (r.connector) runs.back()["connector"] = true;  // a snap junction's line from the curve's end
    }
    jp["runs"] = std::move(runs);
    if (!fab.cuts.empty() || !fab.issues.empty()) {
      Json cuts = Json::array();
      for (const Cut* c : cuts_of[p.id]) cuts.push_back(cut_json(*c));
      jp["cuts"] = std::move(cuts);
    }
    pieces.push_back(std::move(jp));
  }
  j["pieces"] = std::move(pieces);
  Json removed = Json::array();
  for (const Removal& r : fab.removed) {
    Json jr;
    jr["kind"] = r.kind;
    jr["at"] = point_json(r.at);
    jr["size"] = r.size;
    if (r.kind != "dangling-edges") {
      jr["width"] = r.width;
      jr["merged"] = r.merged;
    }
    jr["curves"] = curve_ids(art, r.curves);
    removed.push_back(std::move(jr));
  }
  j["removed"] = std::move(removed);
  Json junctions = Json::array();
  for (const Junction& jn : fab.junctions) {
    Json jj;
    jj["id"] = jn.id;
    jj["kind"] = jn.kind;
    jj["curves"] = curve_ids(art, jn.curves);
    jj["at"] = point_json(jn.at);
    jj["to"] = point_json(jn.to);
    jj["distance"] = jn.distance;
    junctions.push_back(std::move(jj));
  }
  j["junctions"] = std::move(junctions);
  Json issues = Json::array();
  for (const OffsetIssue& is : fab.issues)
    issues.push_back(Json{{"kind", is.kind}, {"severity", is.severity}, {"piece", is.piece}, {"at", point_json(is.at)},
                          {"measured", is.measured}, {"limit", is.limit}});
  for (const MachiningIssue& is : fab.machining.issues) {
    Json ji{{"kind", is.kind}, {"severity", is.severity}, {"piece", is.piece}, {"at", point_json(is.at)},
            {"measured", is.measured}, {"limit", is.limit}};
    if (is.kind == "unreachable" || is.kind == "fragile") ji["width"] = is.width;
    if (is.kind == "oversize") {
      Json split = Json::array();
      for (const Point& p : is.split) split.push_back(point_json(p));
      ji["split"] = std::move(split);  // [] when no single straight split makes both sides fit
    }
    if (!is.curves.empty()) {  // the first (most) responsible curve inline, all of them in "curves"
      ji["curve"] = art.curves[is.curves[0].curve].id;
      ji["t0"] = is.curves[0].t0;
      ji["t1"] = is.curves[0].t1;
    }
    Json spans = Json::array();
    for (const CurveSpan& c : is.curves) spans.push_back(Json{{"curve", art.curves[c.curve].id}, {"t0", c.t0}, {"t1", c.t1}});
    ji["curves"] = std::move(spans);
    issues.push_back(std::move(ji));
  }
  j["issues"] = std::move(issues);
  if (fab.machining.tool_radius_mm > 0) {
    Json m;
    m["bit_diameter"] = 2 * fab.machining.tool_radius_mm;
    m["arc_tolerance"] = fab.machining.arc_tolerance_mm;
    m["errors"] = fab.machining.count("error");
    m["warnings"] = fab.machining.count("warning");
    Json comp = Json::array();
    if (std::any_of(fab.machining.issues.begin(), fab.machining.issues.end(), [](const MachiningIssue& i) { return i.kind == "compensated"; }))
      for (const Cut& c : fab.machining.compensated) {
        Json jc = cut_json(c);
        jc["piece"] = c.piece;
        comp.push_back(std::move(jc));
      }
    m["compensated_cuts"] = std::move(comp);
    j["machining"] = std::move(m);
  }
  Json warns = Json::array();
  for (const auto& w : art.warnings) warns.push_back(warning_json(w));
  j["warnings"] = std::move(warns);
  Json stats;
  stats["curves"] = art.curves.size();
  stats["junctions"] = fab.junctions.size();
  stats["segments"] = art.segment_count();
  stats["polyline_vertices"] = fab.lines.vertex_count();
  stats["crossings"] = fab.map_stats.crossings;
  stats["vertices"] = fab.map.vertices.size();
  stats["edges"] = fab.map.edges.size();
  stats["faces"] = fab.map.faces.size();
  stats["components"] = fab.map.components;
  stats["pieces"] = fab.pieces.size();
  stats["cuts"] = fab.cuts.size();
  Json t;
  for (const auto& [stage, ms] : fab.timings_ms) t[stage] = ms;
  stats["timings_ms"] = std::move(t);
  j["stats"] = std::move(stats);
  return j.dump() + "\n";
}

}  // namespace kerf
