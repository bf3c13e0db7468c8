// SPDX-License-Identifier: GPL-3.0-or-later
// Fit offsets of every piece of a corpus jigsaw: kerf (exact, validated) against GEOS's mitre
// buffer (floating point) when installed, in the same run. Counter "invalid" = pieces whose
// result fails kerf's distance validation (for GEOS: pieces whose buffer comes back invalid or
// empty while kerf's cut is not).

#include <kerf/fabricate.h>
#include <kerf/offset.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>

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

void BM_KerfOffset(benchmark::State& st) {
  const auto& pieces = jigsaw_pieces(static_cast<int>(st.range(0)));
  kerf::OffsetOptions o;
  o.fit_mm = 0.1;
  std::size_t cuts = 0, invalid = 0;
  for (auto _ : st) {
    auto off = kerf::offset_pieces(pieces, o);
    cuts = off ? off->cuts.size() : 0;
    benchmark::DoNotOptimize(cuts);
    st.PauseTiming();
    if (off) invalid = kerf::validate_offsets(pieces, off->cuts, o.fit_mm).issues.size();
    st.ResumeTiming();
  }
  st.counters["pieces"] = static_cast<double>(pieces.size());
  st.counters["cuts"] = static_cast<double>(cuts);
  st.counters["invalid"] = static_cast<double>(invalid);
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
  // Untimed: validity of each buffer.
  std::size_t invalid = 0, parts = 0;
  for (GEOSGeometry* g : polys) {
    GEOSGeometry* b = buffer(g);
    if (!b || GEOSisValid_r(h, b) != 1 || GEOSisEmpty_r(h, b)) ++invalid;
    else parts += static_cast<std::size_t>(GEOSGetNumGeometries_r(h, b));
    if (b) GEOSGeom_destroy_r(h, b);
  }
  for (GEOSGeometry* g : polys) GEOSGeom_destroy_r(h, g);
  GEOS_finish_r(h);
  st.counters["pieces"] = static_cast<double>(pieces.size());
  st.counters["cuts"] = static_cast<double>(parts);
  st.counters["invalid"] = static_cast<double>(invalid);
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
  std::size_t parts = 0, empty = 0;
  for (auto _ : st) {
    parts = empty = 0;
    for (const auto& paths : input) {
      ClipperLib::ClipperOffset co(4.0);
      co.AddPaths(paths, ClipperLib::jtMiter, ClipperLib::etClosedPolygon);
      ClipperLib::Paths out;
      co.Execute(out, -0.1 * scale);
      parts += out.size();
      empty += out.empty();
    }
  }
  st.counters["pieces"] = static_cast<double>(pieces.size());
  st.counters["rings"] = static_cast<double>(parts);
  st.counters["empty"] = static_cast<double>(empty);
}
BENCHMARK(BM_Clipper6Miter)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
#endif

#ifdef KERF_HAVE_CGAL
// CGAL's straight-skeleton interior offset (inexact kernel) on the first 10 pieces only: it is far
// too slow for all of them (compare per piece: kerf and the others above cover every piece).
void BM_CgalSkeletonFirst10(benchmark::State& st) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  const auto& pieces = jigsaw_pieces(static_cast<int>(st.range(0)));
  std::vector<CGAL::Polygon_with_holes_2<K>> polys;
  for (std::size_t i = 0; i < pieces.size() && i < 10; ++i) {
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
  for (auto _ : st) {
    parts = 0;
    for (const auto& p : polys) parts += CGAL::create_interior_skeleton_and_offset_polygons_with_holes_2(0.1, p).size();
  }
  st.counters["pieces"] = static_cast<double>(polys.size());
  st.counters["parts"] = static_cast<double>(parts);
}
BENCHMARK(BM_CgalSkeletonFirst10)->Arg(0)->Unit(benchmark::kMillisecond)->Iterations(1);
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
