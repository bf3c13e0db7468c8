// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/report.h>

#include <nlohmann/json.hpp>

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

}  // namespace kerf
