// SPDX-License-Identifier: GPL-3.0-or-later
// Fit offsets of every piece of a corpus jigsaw: kerf (exact, validated) against GEOS's mitre
// buffer, Clipper 6 and CGAL's straight skeleton when installed, in the same run. Every result,
// kerf's and the peers', then goes through kerf's distance validation (untimed): counter
// "invalid" = pieces with an error-severity finding, one counter per kind of finding, and the
// first such pieces in the label.

#include <kerf/fabricate.h>
#include <kerf/offset.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>

#ifdef KERF_HAVE_GEOS
#include <geos_c.h>
#endif
#ifdef KERF_HAVE_CLIPPER
#include <polyclipping/clipper.hpp>
#endif
#ifdef KERF_HAVE_CGAL
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/create_offset_polygons_from_polygon_with_holes_2.h>
#endif

namespace {

const std::vector<kerf::Piece>& jigsaw_pieces(int which) {
  static std::map<int, std::vector<kerf::Piece>> cache;
  auto it = cache.find(which);
  if (it == cache.end()) {
    static const char* names[] = {"mchrisman-irregular-115.svg", "mchrisman-deco-620-pattern.svg"};
    std::ifstream in(std::string(KERF_CORPUS_DIR) + "/lineart-jigsaw/" + names[which]);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto fab = kerf::fabricate(text);
    it = cache.emplace(which, fab ? fab->pieces : std::vector<kerf::Piece>{}).first;
  }
  return it->second;
}

// kerf's distance validation run on any peer's cuts: the number of pieces with an error-severity
// finding (counter "invalid"), a counter per kind of finding, and the first of those pieces (by
// id) in the label, so the report can say which peers fail on which pieces.
void report_validation(benchmark::State& st, const std::vector<kerf::Piece>& pieces, const std::vector<kerf::Cut>& cuts) {
  const kerf::OffsetReport rep = kerf::validate_offsets(pieces, cuts, 0.1);
  std::set<std::uint32_t> bad;
  std::map<std::string, int> kinds;
  for (const auto& i : rep.issues)
    if (i.severity == "error") bad.insert(i.piece), ++kinds[i.kind];
  st.counters["invalid"] = static_cast<double>(bad.size());
  for (const auto& [kind, n] : kinds) st.counters[kind] = n;
  std::string label;
  for (std::uint32_t id : bad) {
    if (label.size() > 60) {
      label += ",...";
      break;
    }
    label += (label.empty() ? "invalid pieces " : ",") + std::to_string(id);
  }
  st.SetLabel(label);
}

void BM_KerfOffset(benchmark::State& st) {
  const auto& pieces = jigsaw_pieces(static_cast<int>(st.range(0)));
  kerf::OffsetOptions o;
  o.fit_mm = 0.1;
  std::size_t cuts = 0;
  for (auto _ : st) {
    auto off = kerf::offset_pieces(pieces, o);
    cuts = off ? off->cuts.size() : 0;
    benchmark::DoNotOptimize(cuts);
  }
  // Untimed: validation of the cuts (the peers' results get the same).
  auto off = kerf::offset_pieces(pieces, o);
  report_validation(st, pieces, off ? off->cuts : std::vector<kerf::Cut>{});
  st.counters["pieces"] = static_cast<double>(pieces.size());
  st.counters["cuts"] = static_cast<double>(cuts);
}
BENCHMARK(BM_KerfOffset)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

#ifdef KERF_HAVE_GEOS
void BM_GeosMitreBuffer(benchmark::State& st) {
  const auto& pieces = jigsaw_pieces(static_cast<int>(st.range(0)));
  GEOSContextHandle_t h = GEOS_init_r();
  std::vector<GEOSGeometry*> polys;
  for (const auto& p : pieces) {
    auto ring = [&](const std::vector<kerf::Point>& r) {
      GEOSCoordSequence* seq = GEOSCoordSeq_create_r(h, static_cast<unsigned>(r.size() + 1), 2);
      for (unsigned i = 0; i <= r.size(); ++i) GEOSCoordSeq_setXY_r(h, seq, i, r[i % r.size()].x, r[i % r.size()].y);
      return GEOSGeom_createLinearRing_r(h, seq);
    };
    std::vector<GEOSGeometry*> holes;
    for (const auto& hole : p.holes) holes.push_back(ring(hole));
    polys.push_back(GEOSGeom_createPolygon_r(h, ring(p.outer), holes.data(), static_cast<unsigned>(holes.size())));
  }
  auto buffer = [&](GEOSGeometry* g) { return GEOSBufferWithStyle_r(h, g, -0.1, 8, GEOSBUF_CAP_FLAT, GEOSBUF_JOIN_MITRE, 4.0); };
  // Timed: the buffers only (kerf's timing leaves its validation out too).
  for (auto _ : st)
    for (GEOSGeometry* g : polys)
      if (GEOSGeometry* b = buffer(g)) GEOSGeom_destroy_r(h, b);
  // Untimed: GEOS's own validity of each buffer, and kerf's distance validation of all of them.
  std::size_t geos_invalid = 0, empty = 0;
  std::vector<kerf::Cut> cuts;
  auto points = [&](const GEOSGeometry* ring) {
    std::vector<kerf::Point> pts;
    const GEOSCoordSequence* seq = GEOSGeom_getCoordSeq_r(h, ring);
    unsigned n = 0;
    GEOSCoordSeq_getSize_r(h, seq, &n);
    for (unsigned i = 0; i + 1 < n; ++i) {  // the closing point repeats the first
      double x = 0, y = 0;
      GEOSCoordSeq_getXY_r(h, seq, i, &x, &y);
      pts.push_back({x, y});
    }
    return pts;
  };
  for (std::size_t k = 0; k < polys.size(); ++k) {
    GEOSGeometry* b = buffer(polys[k]);
    if (!b) {
      ++geos_invalid;
      continue;
    }
    if (GEOSisValid_r(h, b) != 1) ++geos_invalid;
    if (GEOSisEmpty_r(h, b)) ++empty;
    for (int part = 0, np = GEOSGetNumGeometries_r(h, b); part < np; ++part) {
      const GEOSGeometry* poly = GEOSGetGeometryN_r(h, b, part);
      if (GEOSisEmpty_r(h, poly)) continue;
      kerf::Cut c;
      c.piece = pieces[k].id;
      c.outer = points(GEOSGetExteriorRing_r(h, poly));
      for (int r = 0, nr = GEOSGetNumInteriorRings_r(h, poly); r < nr; ++r) c.holes.push_back(points(GEOSGetInteriorRingN_r(h, poly, r)));
      cuts.push_back(std::move(c));
    }
    GEOSGeom_destroy_r(h, b);
  }
  for (GEOSGeometry* g : polys) GEOSGeom_destroy_r(h, g);
  GEOS_finish_r(h);
  report_validation(st, pieces, cuts);
  st.counters["pieces"] = static_cast<double>(pieces.size());
  st.counters["cuts"] = static_cast<double>(cuts.size());
  st.counters["geos_invalid"] = static_cast<double>(geos_invalid);
  st.counters["empty"] = static_cast<double>(empty);
}
BENCHMARK(BM_GeosMitreBuffer)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
#endif

#ifdef KERF_HAVE_CLIPPER
// Clipper 6 miter offset (limit 4) on the same pieces, on the same 2^-20 mm integer grid.
void BM_Clipper6Miter(benchmark::State& st) {
  const auto& pieces = jigsaw_pieces(static_cast<int>(st.range(0)));
  const double scale = 1048576.0;
  std::vector<ClipperLib::Paths> input;
  for (const auto& p : pieces) {
    ClipperLib::Paths paths;
    auto ring = [&](const std::vector<kerf::Point>& r) {
      ClipperLib::Path path;
      for (const auto& q : r) path.push_back({static_cast<ClipperLib::cInt>(std::llround(q.x * scale)), static_cast<ClipperLib::cInt>(std::llround(q.y * scale))});
      paths.push_back(std::move(path));
    };
    ring(p.outer);
    for (const auto& h : p.holes) ring(h);
    input.push_back(std::move(paths));
  }
  auto offset = [&](const ClipperLib::Paths& paths) {
    ClipperLib::ClipperOffset co(4.0);
    co.AddPaths(paths, ClipperLib::jtMiter, ClipperLib::etClosedPolygon);
    ClipperLib::Paths out;
    co.Execute(out, -0.1 * scale);
    return out;
  };
  std::size_t parts = 0, empty = 0;
  for (auto _ : st) {
    parts = empty = 0;
    for (const auto& paths : input) {
      const ClipperLib::Paths out = offset(paths);
      parts += out.size();
      empty += out.empty();
    }
  }
  // Untimed: kerf's distance validation, every output ring taken as a cut of its piece (Clipper
  // returns rings without their nesting; validation needs none: holes are tested the same way).
  std::vector<kerf::Cut> cuts;
  for (std::size_t k = 0; k < input.size(); ++k)
    for (const ClipperLib::Path& path : offset(input[k])) {
      kerf::Cut c;
      c.piece = pieces[k].id;
      for (const auto& q : path) c.outer.push_back({static_cast<double>(q.X) / scale, static_cast<double>(q.Y) / scale});
      cuts.push_back(std::move(c));
    }
  report_validation(st, pieces, cuts);
  st.counters["pieces"] = static_cast<double>(pieces.size());
  st.counters["rings"] = static_cast<double>(parts);
  st.counters["empty"] = static_cast<double>(empty);
}
BENCHMARK(BM_Clipper6Miter)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
#endif

#ifdef KERF_HAVE_CGAL
// CGAL's straight-skeleton interior offset (inexact kernel) on the first range(1) pieces, one
// iteration: the 10 first for a quick per-piece comparison, all 620 of the large jigsaw (seconds).
void BM_CgalSkeleton(benchmark::State& st) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  const auto& pieces = jigsaw_pieces(static_cast<int>(st.range(0)));
  std::vector<CGAL::Polygon_with_holes_2<K>> polys;
  for (std::size_t i = 0; i < pieces.size() && i < static_cast<std::size_t>(st.range(1)); ++i) {
    CGAL::Polygon_2<K> outer;
    for (const auto& q : pieces[i].outer) outer.push_back(K::Point_2(q.x, q.y));
    CGAL::Polygon_with_holes_2<K> pwh(outer);
    for (const auto& h : pieces[i].holes) {
      CGAL::Polygon_2<K> hole;
      for (const auto& q : h) hole.push_back(K::Point_2(q.x, q.y));
      pwh.add_hole(hole);
    }
    polys.push_back(std::move(pwh));
  }
  std::size_t parts = 0;
  std::vector<kerf::Cut> cuts;
  for (auto _ : st) {
    parts = 0;
    cuts.clear();
    for (std::size_t k = 0; k < polys.size(); ++k) {
      const auto result = CGAL::create_interior_skeleton_and_offset_polygons_with_holes_2(0.1, polys[k]);
      parts += result.size();
      st.PauseTiming();
      auto ring = [](const CGAL::Polygon_2<K>& poly) {
        std::vector<kerf::Point> pts;
        for (const auto& q : poly.vertices()) pts.push_back({CGAL::to_double(q.x()), CGAL::to_double(q.y())});
        return pts;
      };
      for (const auto& pwh : result) {
        kerf::Cut c;
        c.piece = pieces[k].id;
        c.outer = ring(pwh->outer_boundary());
        for (const auto& hole : pwh->holes()) c.holes.push_back(ring(hole));
        cuts.push_back(std::move(c));
      }
      st.ResumeTiming();
    }
  }
  const std::vector<kerf::Piece> first(pieces.begin(), pieces.begin() + static_cast<std::ptrdiff_t>(polys.size()));
  report_validation(st, first, cuts);
  st.counters["pieces"] = static_cast<double>(polys.size());
  st.counters["parts"] = static_cast<double>(parts);
}
BENCHMARK(BM_CgalSkeleton)->Args({0, 10})->Args({1, 620})->Unit(benchmark::kMillisecond)->Iterations(1);
#endif

// kerf on the same first 10 pieces, for the per-piece comparison with the skeleton.
void BM_KerfOffsetFirst10(benchmark::State& st) {
  const auto& all = jigsaw_pieces(static_cast<int>(st.range(0)));
  const std::vector<kerf::Piece> pieces(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(10, all.size())));
  kerf::OffsetOptions o;
  o.fit_mm = 0.1;
  std::size_t cuts = 0;
  for (auto _ : st) {
    auto off = kerf::offset_pieces(pieces, o);
    cuts = off ? off->cuts.size() : 0;
    benchmark::DoNotOptimize(cuts);
  }
  st.counters["pieces"] = static_cast<double>(pieces.size());
  st.counters["cuts"] = static_cast<double>(cuts);
}
BENCHMARK(BM_KerfOffsetFirst10)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
