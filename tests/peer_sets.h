// SPDX-License-Identifier: GPL-3.0-or-later
// Readers for peers' own test data (../shared/corpus/peer-*): WKT and GEOS's xmltester cases,
// Clipper2's clipping-case files, manifold's triangulation corpus; and rings as the linework a
// planar map is built from. Shared by tests/peer_data_test.cpp (which checks kerf against the
// peers' stated answers) and bench/planar_map_bench.cpp (which times every peer on the same
// sets: docs/benchmarks.md, "Peers' own test data").
#pragma once

#include <kerf/geometry.h>
#include <kerf/morphology.h>
#include <kerf/pieces.h>
#include <kerf/planar_map.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace kerf::test::peers {

using Ring = std::vector<Point>;  // closed, the first point not repeated

// One polyline per ring (closed) or chain (open), its provenance increasing along it, so every
// map edge's sources say in which direction each ring passed it; ring k is curve k.
inline Linework chains(const std::vector<Ring>& rings, bool closed) {
  Linework lw;
  for (std::size_t r = 0; r < rings.size(); ++r) {
    const Ring& ring = rings[r];
    if (ring.size() < 2) continue;
    Polyline pl;
    pl.curve = static_cast<std::uint32_t>(r);
    pl.closed = closed;
    const auto n = static_cast<std::uint32_t>(ring.size());
    for (std::uint32_t k = 0; k < n; ++k) {
      pl.points.push_back(ring[k]);
      pl.provenance.push_back({k, 0.0});
    }
    if (closed) {
      pl.points.push_back(ring[0]);
      pl.provenance.push_back({n - 1, 1.0});
    } else {
      pl.provenance.back() = {n - 2, 1.0};
    }
    lw.polylines.push_back(std::move(pl));
  }
  return lw;
}

// Whether every vertex lies within the grid's range (kMaxCoordinateMm), where a map is built;
// beyond it the map refuses the input with an error.
inline bool in_range(const std::vector<Ring>& rings) {
  for (const Ring& r : rings)
    for (Point p : r)
      if (!(std::abs(p.x) <= kMaxCoordinateMm && std::abs(p.y) <= kMaxCoordinateMm)) return false;
  return true;
}

// ---- WKT ----------------------------------------------------------------------------------

// One WKT coordinate list, "x y [z [m]], ...", as points (Z and M dropped).
inline Ring wkt_coordinates(const std::string& list) {
  Ring out;
  std::stringstream vertices(list);
  for (std::string v; std::getline(vertices, v, ',');) {
    std::stringstream xy(v);
    Point p;
    xy >> p.x >> p.y;
    out.push_back(p);
  }
  return out;
}

// The coordinate lists of a WKT LINESTRING, MULTILINESTRING, POLYGON or GEOMETRYCOLLECTION of
// those (x and y of each vertex; Z and M dropped), or nothing for any other type.
inline std::vector<Ring> wkt_lists(const std::string& text, bool& supported) {
  const std::string wkt = text.substr(std::min(text.size(), text.find_first_not_of(" \t\r\n")));
  supported = wkt.rfind("LINESTRING", 0) == 0 || wkt.rfind("MULTILINESTRING", 0) == 0 || wkt.rfind("POLYGON", 0) == 0 ||
              (wkt.rfind("GEOMETRYCOLLECTION", 0) == 0 && wkt.find("CURVE") == std::string::npos &&
               wkt.find("CIRCULAR") == std::string::npos);
  std::vector<Ring> out;
  if (!supported || wkt.find("EMPTY") != std::string::npos) return out;
  // Every innermost parenthesis holds one list "x y [z [m]], ...".
  for (std::size_t open = wkt.find('('); open != std::string::npos; open = wkt.find('(', open + 1)) {
    const std::size_t close = wkt.find(')', open);
    const std::string body = wkt.substr(open + 1, close - open - 1);
    if (body.find('(') != std::string::npos) continue;
    out.push_back(wkt_coordinates(body));
  }
  return out;
}

// The polygons of a WKT POLYGON or MULTIPOLYGON as regions (outer counter-clockwise, holes
// clockwise, the repeated first vertex dropped): rings are the groups at parenthesis depth 2
// (3 in a MULTIPOLYGON), a polygon's rings those within one group a level up.
inline std::vector<Region> wkt_regions(const std::string& wkt) {
  const int ring_depth = wkt.find("MULTIPOLYGON") != std::string::npos ? 3 : 2;
  std::vector<Region> out;
  std::vector<Ring> rings;
  auto finish = [&] {
    if (rings.empty()) return;
    Region r;
    for (std::size_t k = 0; k < rings.size(); ++k) {
      Ring& ring = rings[k];
      ring.pop_back();
      if ((ring_area(ring) < 0) == (k == 0)) std::reverse(ring.begin(), ring.end());
      r.area += ring_area(ring);
      (k == 0 ? r.outer : r.holes.emplace_back()) = std::move(ring);
    }
    out.push_back(std::move(r));
    rings.clear();
  };
  int depth = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i < wkt.size(); ++i) {
    if (wkt[i] == '(' && ++depth == ring_depth) start = i + 1;
    if (wkt[i] != ')') continue;
    if (depth == ring_depth) {
      rings.push_back(wkt_coordinates(wkt.substr(start, i - start)));
    }
    if (depth-- == ring_depth - 1) finish();
  }
  return out;
}

inline std::vector<Ring> all_rings(const std::vector<Region>& regions) {
  std::vector<Ring> out;
  for (const Region& r : regions) {
    out.push_back(r.outer);
    out.insert(out.end(), r.holes.begin(), r.holes.end());
  }
  return out;
}

// The polygonal parts of any WKT geometry (POLYGON and MULTIPOLYGON, also inside a
// GEOMETRYCOLLECTION; points and lines have no area), as regions.
inline std::vector<Region> polygonal_parts(const std::string& wkt) {
  std::vector<Region> out;
  for (std::size_t at = wkt.find("POLYGON"); at != std::string::npos; at = wkt.find("POLYGON", at + 1)) {
    const bool multi = at >= 5 && wkt.compare(at - 5, 5, "MULTI") == 0;
    const std::size_t open = wkt.find_first_of("(E", at);  // a group, or EMPTY
    if (open == std::string::npos || wkt[open] == 'E') continue;
    int depth = 0;
    std::size_t close = open;
    for (; close < wkt.size(); ++close)
      if (wkt[close] == '(') ++depth;
      else if (wkt[close] == ')' && --depth == 0) break;
    for (Region& r : wkt_regions((multi ? "MULTIPOLYGON " : "POLYGON ") + wkt.substr(open, close - open + 1))) out.push_back(std::move(r));
    if (multi) at = close;  // its polygons are not read again
  }
  return out;
}

// ---- GEOS xmltester -----------------------------------------------------------------------

// One <case> of an xmltester file: its number in the file, the text between <case> and
// </case> ([begin, end) in the file, where its <op>s are), and its geometries A and B (WKT;
// B empty when the case has none).
struct XmlCase {
  int number = 0;
  std::size_t begin = 0, end = 0;
  std::string a, b;
};

inline std::vector<XmlCase> xml_cases(const std::string& xml) {
  std::vector<XmlCase> out;
  int number = 0;
  for (std::size_t at = xml.find("<case>"); at != std::string::npos; at = xml.find("<case>", at + 1)) {
    XmlCase c;
    c.number = ++number;
    c.begin = at;
    c.end = std::min(xml.find("</case>", at), xml.size());
    auto element = [&](const std::string& tag) {
      const std::size_t b = xml.find("<" + tag + ">", at);
      if (b == std::string::npos || b > c.end) return std::string{};
      const std::size_t s = b + tag.size() + 2;
      return xml.substr(s, xml.find("</" + tag + ">", s) - s);
    };
    c.a = element("a");
    c.b = element("b");
    out.push_back(std::move(c));
  }
  return out;
}

// A case whose A and (if present) B are polygonal, as rings: A's first, then B's, all moved
// towards the origin by whole units (exact in doubles: the coordinates of GEOS's survey data
// lie beyond the grid's range), with the rings' total length and absolute area.
struct PolygonalPair {
  std::vector<Ring> rings;
  std::uint32_t a_rings = 0;
  double length = 0, scale = 0;
};

inline std::optional<PolygonalPair> polygonal_pair(const XmlCase& c) {
  auto polygonal = [](const std::string& w) {
    const std::size_t k = w.find_first_not_of(" \t\r\n");
    return k != std::string::npos && (w.compare(k, 7, "POLYGON") == 0 || w.compare(k, 12, "MULTIPOLYGON") == 0);
  };
  if (!polygonal(c.a) || (!c.b.empty() && !polygonal(c.b))) return std::nullopt;
  const std::vector<Region> ab[2] = {polygonal_parts(c.a), polygonal_parts(c.b)};
  Point low{INFINITY, INFINITY};
  for (const auto& set : ab)
    for (const Region& r : set)
      for (Point p : r.outer) low = {std::min(low.x, p.x), std::min(low.y, p.y)};
  const Point origin{std::floor(low.x), std::floor(low.y)};
  PolygonalPair out;
  for (int g = 0; g < 2; ++g)
    for (const Region& r : ab[g]) {
      out.scale += std::abs(r.area);
      for (const Ring& ring : all_rings({r})) {
        Ring& moved = out.rings.emplace_back(ring);
        for (Point& p : moved) p = {p.x - origin.x, p.y - origin.y};
        for (std::size_t i = 0; i < ring.size(); ++i) out.length += distance(ring[i], ring[(i + 1) % ring.size()]);
        out.a_rings += g == 0;
      }
    }
  if (out.rings.empty()) return std::nullopt;
  return out;
}

// ---- Clipper2 -----------------------------------------------------------------------------

struct ClipCase {
  int number = 0;
  std::string clip_type, fill_rule;
  double area = -1;
  std::vector<Ring> subjects, clips;
};

// Clipper2's test file format: CAPTION, CLIPTYPE, FILLRULE, SOL_AREA, SOL_COUNT, then SUBJECTS
// and CLIPS, each followed by one path a line ("x,y, x,y" or "x,y x,y").
inline std::vector<ClipCase> clipper_cases(const std::string& text) {
  std::vector<ClipCase> out;
  std::vector<Ring>* paths = nullptr;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    auto value = [&](const char* key) { return line.substr(std::string(key).size()); };
    if (line.rfind("CAPTION:", 0) == 0) {
      const int number = static_cast<int>(out.size()) + 1;
      out.emplace_back().number = number;
      paths = nullptr;
    } else if (out.empty()) {
      continue;
    } else if (line.rfind("CLIPTYPE: ", 0) == 0) {
      out.back().clip_type = value("CLIPTYPE: ");
    } else if (line.rfind("FILLRULE: ", 0) == 0) {
      out.back().fill_rule = value("FILLRULE: ");
    } else if (line.rfind("SOL_AREA: ", 0) == 0) {
      out.back().area = std::stod(value("SOL_AREA: "));
    } else if (line == "SUBJECTS") {
      paths = &out.back().subjects;
    } else if (line == "CLIPS") {
      paths = &out.back().clips;
    } else if (line.rfind("SOL_COUNT", 0) == 0 || line.find_first_of("0123456789") == std::string::npos) {
      if (line.empty()) paths = nullptr;
    } else if (paths) {
      std::replace(line.begin(), line.end(), ',', ' ');
      std::stringstream xy(line);
      Ring r;
      for (Point p; xy >> p.x >> p.y;) r.push_back(p);
      paths->push_back(std::move(r));
    }
  }
  return out;
}

// ---- manifold -----------------------------------------------------------------------------

struct NamedRings {
  std::string name;
  std::vector<Ring> rings;
};

// manifold's triangulation corpus: "name triangles epsilon rings", then each ring as a vertex
// count and that many "x y" lines. Its rings are in units of about 1 (some near 10^38, beyond
// any grid): taken as centimetres (coordinates times 10 as mm), so the drawings are a few cm
// across.
inline std::vector<NamedRings> manifold_sets(const std::string& text) {
  std::vector<NamedRings> out;
  std::stringstream in(text);
  std::string name;
  long triangles = 0, rings_n = 0;
  double eps = 0;
  while (in >> name >> triangles >> eps >> rings_n) {
    NamedRings& set = out.emplace_back();
    set.name = name;
    set.rings.resize(static_cast<std::size_t>(std::max(rings_n, 0L)));
    for (Ring& r : set.rings) {
      std::size_t n = 0;
      in >> n;
      for (std::size_t k = 0; k < n; ++k) {
        Point p;
        in >> p.x >> p.y;
        r.push_back({10 * p.x, 10 * p.y});
      }
    }
  }
  return out;
}

}  // namespace kerf::test::peers
