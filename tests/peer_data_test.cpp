// SPDX-License-Identifier: GPL-3.0-or-later
// The planar map, fit offsets and morphology on peers' own test data (../shared/corpus/peer-*),
// whose answers come from those projects, not from kerf: GEOS's polygonize cases (noded lines
// in, polygons out), its mitred and round buffers, Clipper2's clipping cases (subject and clip
// polygons, a fill rule, a boolean operation and the solution's area), and the polygon sets of
// Clipper2's hole-ownership tests and manifold's triangulation corpus (real-world and degenerate
// rings: the winding integral of the map must equal the rings' signed area). docs/planar_map.md,
// docs/offset.md and docs/machining.md, "How it is tested".

#include <kerf/morphology.h>
#include <kerf/offset.h>
#include <kerf/pieces.h>
#include <kerf/planar_map.h>

#include "map_check.h"
#include "peer_sets.h"
#include "test_util.h"
#include "winding.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace kerf {
namespace {

using namespace test::peers;

double face_area(const PlanarMap& map, const MapFace& f) {
  double a = 0;
  for (const auto& c : f.cycles) a += cycle_area(map, c);  // holes are clockwise: negative
  return a;
}

// The winding number of every face with respect to the rings whose curve index is in [lo, hi):
// 0 in the unbounded face, and crossing an edge from its right to its left adds the passes
// along it in its direction.
std::vector<int> windings(const PlanarMap& map, std::uint32_t lo, std::uint32_t hi) {
  std::vector<int> pass(map.edges.size(), 0);
  for (std::uint32_t e = 0; e < map.edges.size(); ++e)
    for (const EdgeSource& s : map.sources_of(e))
      if (s.curve >= lo && s.curve < hi) pass[e] += s.t1 > s.t0 ? 1 : -1;
  std::vector<int> w(map.faces.size(), 0);
  std::vector<char> known(map.faces.size(), 0);
  std::vector<std::uint32_t> queue{0};
  known[0] = 1;
  for (std::size_t q = 0; q < queue.size(); ++q)
    for (const auto& cycle : map.faces[queue[q]].cycles)
      for (HalfEdge h : cycle) {
        const std::uint32_t g = map.half_face[h ^ 1];
        if (known[g]) continue;
        known[g] = 1;
        // h has face queue[q] on its left; its twin's face lies on its right.
        w[g] = w[queue[q]] + (h & 1 ? pass[h >> 1] : -pass[h >> 1]);
        queue.push_back(g);
      }
  return w;
}

// The map's winding integral: sum over bounded faces of winding number times area. It equals
// the rings' total signed area, up to what snap rounding moves (each crossing by under a grid
// step): the check that faces, their areas and the passes along their edges agree.
// Returns false when the rings lie beyond the grid's range, where the map must refuse them.
bool expect_winding_integral(const std::vector<Ring>& rings, const std::string& what) {
  auto built = build_planar_map(chains(rings, true));
  if (!in_range(rings)) {
    // Out of the grid's range: refused with an error, not rounded into garbage.
    EXPECT_FALSE(built) << what;
    if (!built) {
      EXPECT_EQ(built.error().kind, ErrorKind::InvalidInput) << what;
    }
    return false;
  }
  if (!built) {
    ADD_FAILURE() << what << ": " << built.error().describe();
    return true;
  }
  const PlanarMap& map = *built;
  EXPECT_EQ(map.euler_defect(), 0) << what;
  const auto w = windings(map, 0, static_cast<std::uint32_t>(rings.size()));
  double integral = 0, drawn = 0, scale = 0, length = 0;
  for (std::size_t f = 1; f < map.faces.size(); ++f) integral += w[f] * face_area(map, map.faces[f]);
  for (const Ring& r : rings) {
    drawn += ring_area(r);
    scale += std::abs(ring_area(r));
    for (std::size_t i = 0; i < r.size(); ++i) length += distance(r[i], r[(i + 1) % r.size()]);
  }
  // Every face boundary is within a grid step of the drawn rings: the areas differ by at most
  // the drawn length times a grid step (times the winding depth, which these sets keep small).
  EXPECT_NEAR(integral, drawn, 1e-12 * scale + 8 * length * kGridQuantumMm) << what;
  return true;
}

std::string corpus_or_skip() {
  const std::string dir = test::corpus_dir();
  if (dir.empty() && test::in_ci()) ADD_FAILURE() << "the shared corpus is missing";
  return dir;
}

// ---- GEOS polygonize ----------------------------------------------------------------------

// A polygon as compared here: its area and the sorted set of its rings' vertices.
struct Shape {
  double area = 0;
  std::vector<std::pair<double, double>> vertices;
  friend bool operator<(const Shape& a, const Shape& b) { return std::tie(a.area, a.vertices) < std::tie(b.area, b.vertices); }
  friend bool operator==(const Shape& a, const Shape& b) = default;
};
Shape shape_of(std::vector<Ring> rings) {
  Shape s;
  std::set<std::pair<double, double>> v;
  for (std::size_t k = 0; k < rings.size(); ++k) {
    Ring& r = rings[k];
    if (r.size() > 1 && r.front() == r.back()) r.pop_back();  // WKT repeats the first vertex
    s.area += k == 0 ? std::abs(ring_area(r)) : -std::abs(ring_area(r));
    for (Point p : r) v.insert({p.x, p.y});
  }
  s.vertices.assign(v.begin(), v.end());
  return s;
}

// Polygonize takes noded lines and returns every bounded face; kerf's map nodes its input
// itself, so on noded input its bounded faces must be GEOS's polygons, vertex for vertex. With
// only_polygonal GEOS keeps a subset of them (no two sharing an edge), each a face of kerf's.
TEST(PeerData, GeosPolygonizeCasesGiveTheirPolygons) {
  const std::string dir = corpus_or_skip();
  if (dir.empty()) GTEST_SKIP() << "shared corpus not found";
  const auto doc = nlohmann::json::parse(test::read_file(dir + "/peer-geos/geos_polygonize_cases.json"));
  std::size_t compared = 0, polygons = 0;
  for (const auto& c : doc.at("cases")) {
    if (c.at("result") != "POLYGONS") continue;  // dangles and invalid rings: kerf nodes, GEOS does not
    const std::string what = "GEOS polygonize test " + std::to_string(c.at("geos_test").get<int>());
    std::vector<Ring> lines;
    bool all = true;
    for (const auto& wkt : c.at("input_wkt")) {
      bool ok = false;
      for (Ring& l : wkt_lists(wkt.get<std::string>(), ok)) lines.push_back(std::move(l));
      all = all && ok;
    }
    std::vector<Shape> expected;
    for (const auto& wkt : c.at("expected_wkt")) {
      bool ok = false;
      expected.push_back(shape_of(wkt_lists(wkt.get<std::string>(), ok)));
      all = all && ok;
    }
    if (!all) continue;  // curved geometry
    auto built = build_planar_map(chains(lines, false));
    ASSERT_TRUE(built) << what << ": " << built.error().describe();
    const PlanarMap& map = *built;
    EXPECT_EQ(map.euler_defect(), 0) << what;
    std::vector<Shape> faces;
    for (const MapFace& f : map.faces) {
      if (!f.bounded) continue;
      std::vector<Ring> rings;
      for (const auto& cycle : f.cycles) {
        Ring& r = rings.emplace_back();
        for (HalfEdge h : cycle) r.push_back(map.vertices[map.from(h)]);
      }
      faces.push_back(shape_of(std::move(rings)));
    }
    std::sort(faces.begin(), faces.end());
    std::sort(expected.begin(), expected.end());
    if (c.at("only_polygonal").get<bool>()) {
      for (const Shape& e : expected)
        EXPECT_TRUE(std::binary_search(faces.begin(), faces.end(), e)) << what << ": GEOS's polygon of area " << e.area << " is no face";
    } else {
      EXPECT_EQ(faces, expected) << what << ": " << faces.size() << " faces, GEOS " << expected.size();
    }
    ++compared;
    polygons += expected.size();
  }
  std::cout << "  GEOS polygonize: " << compared << " cases, " << polygons << " polygons\n";
  EXPECT_GE(compared, 9u);
}

// Largest distance from a point of ring a (its vertices and 15 points along each edge) to ring b:
// the directed Hausdorff distance between the boundaries, to within a sixteenth of an edge.
double directed_hausdorff(const Ring& a, const Ring& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 16; ++k) {
      const Point p = a[i] + (k / 16.0) * (a[(i + 1) % a.size()] - a[i]);
      double best = INFINITY;
      for (std::size_t j = 0; j < b.size(); ++j) best = std::min(best, squared_distance_to_segment(p, b[j], b[(j + 1) % b.size()]));
      worst = std::max(worst, std::sqrt(best));
    }
  return worst;
}

// GEOS's negative buffers with mitred joins (TestBufferMitredJoin.xml: survey-grade polygons
// with nearly collinear edges and vertices micrometres apart, shrunk by 5 units) against kerf's
// fit offset of the same polygon by the same distance with GEOS's default mitre limit (5). The
// coordinates, millions of units, are moved by whole units towards the origin (exact) and read
// as mm; the vertices then round to the grid (half a nanometre). GEOS's own matcher accepts a
// Hausdorff distance of 1/100 of the buffer distance; kerf's cut must lie within a micrometre of
// GEOS's polygon, and pass kerf's own offset validation.
TEST(PeerData, GeosMitredBuffersAreKerfFitOffsets) {
  const std::string dir = corpus_or_skip();
  if (dir.empty()) GTEST_SKIP() << "shared corpus not found";
  const std::string xml = test::read_file(dir + "/peer-geos/xmltester/general/TestBufferMitredJoin.xml");
  std::size_t cases = 0;
  double worst = 0;
  for (std::size_t at = xml.find("<case>"); at != std::string::npos; at = xml.find("<case>", at + 1)) {
    const std::string what = "TestBufferMitredJoin case " + std::to_string(cases + 1);
    auto between = [&](const std::string& open, const std::string& close) {
      const std::size_t b = xml.find(open, at) + open.size();
      return xml.substr(b, xml.find(close, b) - b);
    };
    bool ok = false;
    const auto input = wkt_lists(between("<a>", "</a>"), ok);
    const std::string op = between("<op name='bufferMitredJoin' arg1='A' arg2='", "</op>");
    const double distance_arg = std::stod(op);
    const auto expected = wkt_lists(op.substr(op.find('>') + 1), ok);
    ASSERT_EQ(input.size(), 1u) << what;
    ASSERT_EQ(expected.size(), 1u) << what;
    ASSERT_LT(distance_arg, 0) << what;
    Point low{INFINITY, INFINITY};
    for (Point p : input[0]) low = {std::min(low.x, p.x), std::min(low.y, p.y)};
    const Point origin{std::floor(low.x), std::floor(low.y)};
    auto moved = [&](Ring r, bool to_grid) {
      r.pop_back();  // WKT repeats the first vertex
      for (Point& p : r) {
        p = {p.x - origin.x, p.y - origin.y};
        if (to_grid) p = {std::round(p.x / kGridQuantumMm) * kGridQuantumMm, std::round(p.y / kGridQuantumMm) * kGridQuantumMm};
      }
      if (ring_area(r) < 0) std::reverse(r.begin(), r.end());
      return r;
    };
    Piece piece;
    piece.id = 1;
    piece.outer = moved(input[0], true);
    piece.area = ring_area(piece.outer);
    OffsetOptions o;
    o.fit_mm = -distance_arg;
    o.miter_limit = 5;
    const auto off = offset_pieces({piece}, o);
    ASSERT_TRUE(off) << what << ": " << off.error().describe();
    ASSERT_EQ(off->cuts.size(), 1u) << what;
    const OffsetReport rep = validate_offsets({piece}, off->cuts, o.fit_mm);
    EXPECT_TRUE(rep.issues.empty()) << what << ": " << rep.issues.front().kind;
    const Ring geos = moved(expected[0], false), cut = off->cuts[0].outer;
    const double d = std::max(directed_hausdorff(cut, geos), directed_hausdorff(geos, cut));
    EXPECT_LE(d, 1e-3) << what;
    worst = std::max(worst, d);
    ++cases;
  }
  std::cout << "  GEOS mitred buffers: " << cases << " cases, kerf's cut within " << worst << " mm of GEOS's\n";
  EXPECT_EQ(cases, 5u);
}

// Hausdorff distance between the boundaries of two ring sets (each ring against its nearest).
double hausdorff(const std::vector<Ring>& a, const std::vector<Ring>& b) {
  auto directed = [](const std::vector<Ring>& from, const std::vector<Ring>& to) {
    double worst = 0;
    for (const Ring& f : from) {
      double best = INFINITY;
      for (const Ring& t : to) best = std::min(best, directed_hausdorff(f, t));
      worst = std::max(worst, best);
    }
    return worst;
  };
  return std::max(directed(a, b), directed(b, a));
}

// GEOS's round buffers of polygons (TestBuffer.xml; 8 segments a quadrant, every vertex on the
// true offset curve) against kerf's morphology: `dilate` for a positive distance, `erode` for a
// negative one, with a disk polygon within 1 µm. The topology must be the same (as many
// polygons, each with as many holes, or both empty) and the boundaries within 1 µm plus GEOS's
// chord sagitta, d (1 − cos(π/16)), of each other. Flat (zero-area) rings are no regions.
TEST(PeerData, GeosRoundBuffersOfPolygonsAreKerfMorphology) {
  const std::string dir = corpus_or_skip();
  if (dir.empty()) GTEST_SKIP() << "shared corpus not found";
  const std::string xml = test::read_file(dir + "/peer-geos/xmltester/general/TestBuffer.xml");
  std::size_t compared = 0;
  double worst = 0;
  for (std::size_t at = xml.find("<case>"); at != std::string::npos; at = xml.find("<case>", at + 1)) {
    const std::size_t end = xml.find("</case>", at);
    const std::size_t a0 = xml.find("<a>", at) + 3;
    const std::string a = xml.substr(a0, xml.find("</a>", a0) - a0);
    const auto input = wkt_regions(a);
    if (a.find("POLYGON") == std::string::npos || input.empty() || !(input[0].area > 0)) continue;
    const std::string key = "<op name='buffer' arg1='A' arg2='";
    for (std::size_t t = xml.find(key, at); t != std::string::npos && t < end; t = xml.find(key, t + 1)) {
      const double d = std::stod(xml.substr(t + key.size()));
      const std::size_t r0 = xml.find('>', t) + 1;
      std::string result = xml.substr(r0, xml.find("</op>", r0) - r0);
      result = result.substr(result.find_first_not_of(" \t\r\n"));
      if (d == 0) continue;
      const std::string what = "TestBuffer " + a.substr(a.find("POLYGON"), 40) + " buffer " + std::to_string(d);
      const double tol = 1e-3;
      auto got = d > 0 ? dilate(input, d, tol, DiskBound::Outside) : erode(input, -d, tol, DiskBound::Outside);
      ASSERT_TRUE(got) << what << ": " << got.error().describe();
      const auto expected = result.find("EMPTY") != std::string::npos ? std::vector<Region>{} : wkt_regions(result);
      ASSERT_EQ(got->size(), expected.size()) << what;
      std::multiset<std::size_t> holes_got, holes_expected;
      for (const Region& r : *got) holes_got.insert(r.holes.size());
      for (const Region& r : expected) holes_expected.insert(r.holes.size());
      EXPECT_EQ(holes_got, holes_expected) << what;
      if (!expected.empty()) {
        const double h = hausdorff(all_rings(*got), all_rings(expected)), bound = tol + std::abs(d) * (1 - std::cos(std::numbers::pi / 16));
        EXPECT_LE(h, bound + 1e-6) << what;
        worst = std::max(worst, h / bound);
      }
      ++compared;
    }
  }
  std::cout << "  GEOS round buffers: " << compared << " polygon buffers compared, the boundaries apart by at most " << worst
            << " of the bound\n";
  EXPECT_GE(compared, 8u);
}

// GEOS's overlay tests (xmltester, floating precision; the robust/ set holds inputs that broke
// GEOS or JTS noding): for every case with polygonal A and B and every union, intersection,
// difference or symmetric difference whose expected result GEOS states, the result taken as
// the faces of kerf's map of A and B whose nonzero fill under A and under B satisfies the
// operation has the area of GEOS's result, to within the snap rounding of the map (the inputs'
// length times a few grid steps; the cases are moved towards the origin by whole units, read as
// mm). Cases at a fixed precision (coordinates rounded to a grid of GEOS's) are left out.
TEST(PeerData, GeosOverlaysHaveTheirAreas) {
  const std::string dir = corpus_or_skip();
  if (dir.empty()) GTEST_SKIP() << "shared corpus not found";
  std::size_t compared = 0, files = 0;
  double worst = 0;
  for (const std::string& file : test::files_under(dir + "/peer-geos/xmltester", ".xml")) {
    const std::string xml = test::read_file(file);
    if (xml.find("precisionModel scale") != std::string::npos) continue;
    ++files;
    const std::string name = file.substr(file.rfind('/') + 1);
    for (const XmlCase& c : xml_cases(xml)) {
      const auto pair = polygonal_pair(c);
      if (!pair) continue;
      const auto& [rings, a_rings, length, scale] = *pair;
      const std::size_t at = c.begin, end = c.end;
      const std::string& b_wkt = c.b;
      const std::string what = name + " case " + std::to_string(c.number);
      auto built = build_planar_map(chains(rings, true));
      ASSERT_TRUE(built) << what << ": " << built.error().describe();
      const PlanarMap& map = *built;
      const auto wa = windings(map, 0, a_rings), wb = windings(map, a_rings, static_cast<std::uint32_t>(rings.size()));
      for (std::size_t t = xml.find("<op name=", at); t != std::string::npos && t < end; t = xml.find("<op name=", t + 1)) {
        const std::size_t q = t + 10, close = xml.find('>', t);
        const std::string op = xml.substr(q, xml.find_first_of("\"'", q) - q);
        const std::string head = xml.substr(t, close - t);
        std::string kind = op.size() > 2 && op.compare(op.size() - 2, 2, "NG") == 0 ? op.substr(0, op.size() - 2) : op;
        std::transform(kind.begin(), kind.end(), kind.begin(), [](unsigned char ch) { return std::tolower(ch); });
        if (kind != "union" && kind != "intersection" && kind != "difference" && kind != "symdifference") continue;
        const bool unary = head.find("arg2") == std::string::npos;
        if (!unary && b_wkt.empty()) continue;
        const bool swapped = head.find("arg1=\"B\"") != std::string::npos || head.find("arg1='B'") != std::string::npos;
        const std::string result = xml.substr(close + 1, xml.find("</op>", close) - close - 1);
        double expected = 0;
        for (const Region& r : polygonal_parts(result)) expected += r.area;
        double area = 0;
        for (std::size_t f = 1; f < map.faces.size(); ++f) {
          bool x = wa[f] != 0, y = wb[f] != 0;
          if (swapped) std::swap(x, y);
          const bool in = unary ? x || y
                          : kind == "union"        ? x || y
                          : kind == "intersection" ? x && y
                          : kind == "difference"   ? x && !y
                                                   : x != y;
          if (in) area += face_area(map, map.faces[f]);
        }
        EXPECT_NEAR(area, expected, 1e-9 * scale + 4 * length * kGridQuantumMm) << what << " " << op << ": kerf " << area << ", GEOS " << expected;
        worst = std::max(worst, std::abs(area - expected) / std::max(scale, 1e-300));
        ++compared;
      }
    }
  }
  std::cout << "  GEOS overlays: " << compared << " results in " << files << " files, areas within " << worst << " of the inputs' area\n";
  EXPECT_GE(compared, 130u);
}

// ---- Clipper2 ----------------------------------------------------------------------------

bool filled(const std::string& rule, int w) {
  if (rule == "EVENODD") return w % 2 != 0;
  if (rule == "NONZERO") return w != 0;
  if (rule == "POSITIVE") return w > 0;
  return w < 0;  // NEGATIVE
}

bool in_solution(const ClipCase& c, int subject_winding, int clip_winding) {
  const bool s = filled(c.fill_rule, subject_winding), k = filled(c.fill_rule, clip_winding);
  if (c.clip_type == "UNION") return s || k;
  if (c.clip_type == "INTERSECTION") return s && k;
  if (c.clip_type == "DIFFERENCE") return s && !k;
  return s != k;  // XOR
}

// An oracle that shares nothing with the map: the solution's area by vertical slabs, in doubles.
// Between consecutive x of vertices and crossings no two edges cross, so within a slab the edges
// are ordered by their height at its middle, the windings are constant between neighbours, and
// each band between them is a trapezoid. Exact but for double rounding (~1e-13 relative here).
double slab_area(const ClipCase& c) {
  struct Edge {
    Point a, b;
    int group, dir;
  };
  std::vector<Edge> edges;
  for (int g = 0; g < 2; ++g)
    for (const Ring& r : g == 0 ? c.subjects : c.clips)
      for (std::size_t i = 0; i < r.size(); ++i) {
        Point a = r[i], b = r[(i + 1) % r.size()];
        if (a.x == b.x) continue;  // vertical: no slab's interior meets it
        const int dir = a.x < b.x ? 1 : -1;
        if (dir < 0) std::swap(a, b);
        edges.push_back({a, b, g, dir});
      }
  std::vector<double> xs;
  for (const Edge& e : edges) xs.push_back(e.a.x), xs.push_back(e.b.x);
  for (std::size_t i = 0; i < edges.size(); ++i)
    for (std::size_t j = i + 1; j < edges.size(); ++j) {
      const Edge &e = edges[i], &f = edges[j];
      const Vec2 d1 = e.b - e.a, d2 = f.b - f.a, w = f.a - e.a;
      const double den = cross(d1, d2);
      if (den == 0) continue;
      const double t = cross(w, d2) / den, u = cross(w, d1) / den;
      if (t > 0 && t < 1 && u > 0 && u < 1) xs.push_back(e.a.x + t * d1.x);
    }
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  auto y_at = [](const Edge& e, double x) { return e.a.y + (e.b.y - e.a.y) * (x - e.a.x) / (e.b.x - e.a.x); };
  double area = 0;
  struct Active {
    double mid, left, right;
    int group, dir;
  };
  std::vector<Active> active;
  for (std::size_t k = 0; k + 1 < xs.size(); ++k) {
    const double xl = xs[k], xr = xs[k + 1], xm = 0.5 * (xl + xr);
    active.clear();
    for (const Edge& e : edges)
      if (e.a.x <= xl && xr <= e.b.x) active.push_back({y_at(e, xm), y_at(e, xl), y_at(e, xr), e.group, e.dir});
    std::sort(active.begin(), active.end(), [](const Active& p, const Active& q) { return p.mid < q.mid; });
    int w[2] = {0, 0};
    for (std::size_t i = 0; i + 1 < active.size(); ++i) {
      // Going up across an edge running to +x (counter-clockwise rings' lower sides) enters.
      w[active[i].group] += active[i].dir;
      if (in_solution(c, w[0], w[1]))
        area += 0.5 * ((active[i + 1].left - active[i].left) + (active[i + 1].right - active[i].right)) * (xr - xl);
    }
  }
  return area;
}

// Each case's boolean operation on kerf's exact map of subjects and clips: a face is in the
// solution when the operation holds between its fill (by the rule) under the subjects and under
// the clips. Checked against two answers:
// - the slab oracle above: kerf's map moves each crossing by under a grid step, so the areas may
//   differ by at most about the drawn length times a grid step;
// - Clipper2's stored area, its own result, whose every intersection is rounded to integer
//   coordinates (moving each solution vertex by up to 0.71 unit) and whose area is truncated:
//   they may differ by up to 0.71 times the solution's perimeter, plus 1. Clipper2's own test
//   accepts 1 % (up to 50 % on some cases); on case 44 kerf and the oracle agree on 264.38,
//   Clipper2 stored 272.
// A case beyond the grid's coordinate range (±2^20 mm, taking the units as mm) must be refused
// by the map; moved by whole units towards the origin, which is exact, it is then compared.
TEST(PeerData, Clipper2ClippingCasesGiveTheirAreas) {
  const std::string dir = corpus_or_skip();
  if (dir.empty()) GTEST_SKIP() << "shared corpus not found";
  const auto cases = clipper_cases(test::read_file(dir + "/peer-clipper2/Polygons.txt"));
  ASSERT_GE(cases.size(), 190u);
  std::size_t compared = 0, within_unit = 0, moved = 0;
  double worst_oracle = 0, worst_stored = 0;
  for (ClipCase c : cases) {
    const std::string what = "Clipper2 Polygons.txt case " + std::to_string(c.number) + " (" + c.clip_type + ", " + c.fill_rule + ")";
    std::vector<Ring> rings = c.subjects;
    rings.insert(rings.end(), c.clips.begin(), c.clips.end());
    auto built = build_planar_map(chains(rings, true));
    if (!built) {
      EXPECT_EQ(built.error().kind, ErrorKind::InvalidInput) << what << ": " << built.error().describe();
      Point low{INFINITY, INFINITY};
      for (const Ring& r : rings)
        for (Point p : r) low = {std::min(low.x, p.x), std::min(low.y, p.y)};
      for (auto* set : {&c.subjects, &c.clips})
        for (Ring& r : *set)
          for (Point& p : r) p = {p.x - std::floor(low.x), p.y - std::floor(low.y)};
      rings = c.subjects;
      rings.insert(rings.end(), c.clips.begin(), c.clips.end());
      built = build_planar_map(chains(rings, true));
      ++moved;
    }
    ASSERT_TRUE(built) << what << ": " << built.error().describe();
    const PlanarMap& map = *built;
    EXPECT_EQ(map.euler_defect(), 0) << what;
    const auto ns = static_cast<std::uint32_t>(c.subjects.size());
    const auto ws = windings(map, 0, ns), wc = windings(map, ns, static_cast<std::uint32_t>(rings.size()));
    std::vector<char> in(map.faces.size());
    double area = 0, perimeter = 0, drawn = 0;
    for (std::size_t f = 1; f < map.faces.size(); ++f)
      if ((in[f] = in_solution(c, ws[f], wc[f]))) area += face_area(map, map.faces[f]);
    for (std::uint32_t e = 0; e < map.edges.size(); ++e)
      if (in[map.half_face[2 * e]] != in[map.half_face[2 * e + 1]])
        perimeter += distance(map.vertices[map.edges[e].v0], map.vertices[map.edges[e].v1]);
    for (const Ring& r : rings)
      for (std::size_t i = 0; i < r.size(); ++i) drawn += distance(r[i], r[(i + 1) % r.size()]);
    const double oracle = slab_area(c);
    EXPECT_NEAR(area, oracle, 1e-9 * oracle + 2 * drawn * kGridQuantumMm) << what;
    worst_oracle = std::max(worst_oracle, std::abs(area - oracle) / std::max(oracle, 1.0));
    if (c.area <= 0) continue;  // no stored answer
    ++compared;
    EXPECT_NEAR(area, c.area, 0.71 * perimeter + 1) << what << ": kerf " << area << ", Clipper2 " << c.area;
    within_unit += std::abs(area - c.area) < 1;
    worst_stored = std::max(worst_stored, std::abs(area - c.area) / c.area);
  }
  std::cout << "  Clipper2 clipping: " << cases.size() << " cases (" << moved << " moved into range), kerf against the slab oracle within "
            << worst_oracle << " relative; " << compared << " with a stored area, " << within_unit
            << " of them within 1 unit of it, the largest difference " << 100 * worst_stored << " %\n";
  EXPECT_GE(compared, 185u);
}

// Clipper2's offset cases (Offsets.txt: two pixel-traced outlines with holes, ~1,000 vertices,
// whose test asks that a round-join offset by 1 unit have exactly one exterior path): kerf's
// dilation by 1 (disk within 1 µm, containing the true one) of the outline's region is one
// region, which contains every vertex of the outline and has a larger area.
TEST(PeerData, Clipper2OffsetOutlinesDilateIntoOneRegion) {
  const std::string dir = corpus_or_skip();
  if (dir.empty()) GTEST_SKIP() << "shared corpus not found";
  const auto cases = clipper_cases(test::read_file(dir + "/peer-clipper2/Offsets.txt"));
  ASSERT_EQ(cases.size(), 2u);
  for (const ClipCase& c : cases) {
    const std::string what = "Clipper2 Offsets.txt case " + std::to_string(c.number);
    std::vector<Ring> rings = c.subjects;
    double total = 0;
    for (const Ring& r : rings) total += ring_area(r);
    if (total < 0)
      for (Ring& r : rings) std::reverse(r.begin(), r.end());
    auto region = detail::positive_regions(rings);
    ASSERT_TRUE(region) << what << ": " << region.error().describe();
    ASSERT_EQ(region->size(), 1u) << what;
    const auto grown = dilate(*region, 1, 1e-3, DiskBound::Outside);
    ASSERT_TRUE(grown) << what << ": " << grown.error().describe();
    EXPECT_EQ(grown->size(), 1u) << what;
    if (grown->empty()) continue;
    for (Point p : (*region)[0].outer) EXPECT_TRUE(contains((*grown)[0], p)) << what;
    EXPECT_GT((*grown)[0].area, (*region)[0].area) << what;
  }
}

// The regions of positive winding number, as fit offsets and morphology build them
// (`detail::positive_regions`), on Clipper2's polygon sets: for every subject and clip set of
// its clipping cases and its hole-ownership tests (pixel-traced outlines with hundreds of holes,
// 50,000 vertices) under a positive, negative or nonzero fill (a negative fill is the positive
// fill of the reversed rings; nonzero is both), the regions are valid pieces as the planar-map
// tests' independent oracle reads them (grid points, simple rings, outer CCW and holes CW, no
// improper contact, none inside another) and have the area of the filled faces of the map.
TEST(PeerData, PositiveRegionsOfClipper2PolygonSetsAreValid) {
  const std::string dir = corpus_or_skip();
  if (dir.empty()) GTEST_SKIP() << "shared corpus not found";
  std::size_t sets = 0, regions_n = 0, holes_n = 0;
  for (const char* file : {"Polygons.txt", "PolytreeHoleOwner.txt", "PolytreeHoleOwner2.txt"})
    for (ClipCase c : clipper_cases(test::read_file(dir + "/peer-clipper2/" + file))) {
      if (c.fill_rule == "EVENODD") continue;
      for (std::vector<Ring>* set : {&c.subjects, &c.clips}) {
        if (set->empty() || !in_range(*set)) continue;
        const std::string what = std::string(file) + " case " + std::to_string(c.number) + (set == &c.clips ? " clips" : " subjects");
        std::vector<Region> regions;
        for (int side : {1, -1}) {
          if ((c.fill_rule == "POSITIVE" && side < 0) || (c.fill_rule == "NEGATIVE" && side > 0)) continue;
          std::vector<Ring> rings = *set;
          if (side < 0)
            for (Ring& r : rings) std::reverse(r.begin(), r.end());
          auto got = detail::positive_regions(rings);
          ASSERT_TRUE(got) << what << ": " << got.error().describe();
          regions.insert(regions.end(), got->begin(), got->end());
        }
        std::vector<Piece> pieces;
        double area = 0;
        for (const Region& r : regions) {
          Piece& p = pieces.emplace_back();
          p.id = static_cast<std::uint32_t>(pieces.size());
          p.outer = r.outer;
          p.holes = r.holes;
          p.area = r.area;
          area += r.area;
          holes_n += r.holes.size();
        }
        const auto v = test::validate_pieces(pieces, kGridQuantumMm);
        EXPECT_TRUE(v.ok()) << what << ": " << (v.ok() ? "" : v.problems.front());
        auto built = build_planar_map(chains(*set, true));
        ASSERT_TRUE(built) << what;
        const auto w = windings(*built, 0, static_cast<std::uint32_t>(set->size()));
        // The same rings make the same map, so only the order of summation differs.
        double filled_area = 0;
        for (std::size_t f = 1; f < built->faces.size(); ++f)
          if (filled(c.fill_rule, w[f])) filled_area += face_area(*built, built->faces[f]);
        EXPECT_NEAR(area, filled_area, 1e-9 * filled_area + 1e-9) << what;
        ++sets;
        regions_n += regions.size();
      }
    }
  std::cout << "  positive regions: " << sets << " Clipper2 polygon sets, " << regions_n << " regions with " << holes_n
            << " holes, all valid\n";
  EXPECT_GE(sets, 40u);
}

// ---- polygon sets: the winding integral --------------------------------------------------

TEST(PeerData, WindingIntegralMatchesRingAreasOnPeerPolygonSets) {
  const std::string dir = corpus_or_skip();
  if (dir.empty()) GTEST_SKIP() << "shared corpus not found";
  std::size_t sets = 0, refused = 0;
  // Clipper2's clipping cases (subjects and clips together) and its hole-ownership sets.
  for (const char* file : {"Polygons.txt", "PolytreeHoleOwner.txt", "PolytreeHoleOwner2.txt"})
    for (const ClipCase& c : clipper_cases(test::read_file(dir + "/peer-clipper2/" + file))) {
      std::vector<Ring> rings = c.subjects;
      rings.insert(rings.end(), c.clips.begin(), c.clips.end());
      if (expect_winding_integral(rings, std::string(file) + " case " + std::to_string(c.number))) ++sets;
      else ++refused;
    }
  // manifold's triangulation corpus (coordinates near 10^38 among them, which the map refuses).
  for (const char* file : {"polygon_corpus.txt", "sponge.txt"})
    for (const NamedRings& set : manifold_sets(test::read_file(dir + "/peer-manifold-polygons/" + file))) {
      if (expect_winding_integral(set.rings, std::string(file) + " " + set.name)) ++sets;
      else ++refused;
    }
  std::cout << "  peer polygon sets: " << sets << " with the winding integral checked, " << refused << " out of range refused\n";
  EXPECT_GE(sets, 290u);
  EXPECT_GE(refused, 3u);
}

}  // namespace
}  // namespace kerf
