// SPDX-License-Identifier: GPL-3.0-or-later
// Planar map: kerf (iterated snap rounding, exact 128-bit predicates) against plain CGAL
// Arrangement_2 with Arr_segment_traits_2<Epeck> (aggregated sweep) and, when installed, GEOS
// unary-union noding + polygonize (floating point), on the same segments in the same run.
// Counters: faces = bounded faces found (pieces for kerf, bounded arrangement faces for CGAL,
// polygons for GEOS), so correctness can be compared next to time. The PeerSets family runs
// every peer over the peers' own test data (many small sets, a map each) and counts, per peer,
// the sets whose face count differs from CGAL's exact one, the sets it failed on and (GEOS)
// the invalid polygons it returned.

#include <kerf/fabricate.h>
#include <kerf/memory.h>
#include <kerf/planar_map.h>
#include <kerf/snap.h>

#include "lineart_gen.h"
#include "../tests/peer_sets.h"
#include "../tests/test_util.h"

#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>
#include <map>
#include <optional>

#ifdef KERF_HAVE_CGAL
#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#endif
#ifdef KERF_HAVE_GEOS
#include <geos_c.h>
#endif

namespace {

using kerf::Linework;

const Linework& synthetic(std::size_t n) {
  static std::map<std::size_t, Linework> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, kerf::bench::synthetic_lineart(n, 20261212)).first;
  return it->second;
}

const Linework& jigsaw(int which) {
  static std::map<int, Linework> cache;
  auto it = cache.find(which);
  if (it == cache.end()) {
    static const char* names[] = {"jigsawR-hexagonal_puzzle.svg", "mchrisman-irregular-115.svg",
                                  "mchrisman-deco-190-pattern.svg", "mchrisman-deco-620-pattern.svg"};
    std::ifstream in(std::string(KERF_CORPUS_DIR) + "/lineart-jigsaw/" + names[which]);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto art = kerf::read_svg(text);
    Linework lw;
    if (art) lw = std::move(kerf::flatten(*art, 0.001)).value();
    it = cache.emplace(which, std::move(lw)).first;
  }
  return it->second;
}

// Degenerate family f (0..2) at size 2000, exact (jitter 0) or perturbed by 1e-6 mm.
const Linework& degenerate_input(int code) {
  static std::map<int, Linework> cache;
  auto it = cache.find(code);
  if (it == cache.end()) it = cache.emplace(code, kerf::bench::degenerate(code / 2, 2000, code % 2 ? 1e-6 : 0.0, 7)).first;
  return it->second;
}

std::size_t count_segments(const Linework& lw) {
  std::size_t n = 0;
  for (const auto& p : lw.polylines) n += p.points.size() - 1;
  return n;
}

// Every peer builds once before it is timed, so each is measured in its own steady state: the
// memory its previous build freed. Without that the order of the benchmarks decided it: a peer
// run after CGAL's 1.4 GB heap got warm memory, while kerf, run first, paid for fresh pages on
// its single timed build of the 200 k case (on this VM a page touched afresh costs ~20 µs:
// 400 ms where the steady state is under 200 ms; docs/memory.md).
// `keep`: with a kerf::ScratchMemory alive around the builds, as a caller that builds again and
// again would hold (include/kerf/memory.h), so each build reuses the scratch the last one freed.
void run_kerf(benchmark::State& st, const Linework& lw, bool keep = false) {
  std::optional<kerf::ScratchMemory> scratch;
  if (keep) scratch.emplace();
  std::size_t faces = 0;
  benchmark::DoNotOptimize(kerf::build_planar_map(lw).has_value());  // warm-up, untimed
  for (auto _ : st) {
    auto map = kerf::build_planar_map(lw);
    if (!map) {
      st.SkipWithError(map.error().message.c_str());
      return;
    }
    faces = map->faces.size() - 1;
    benchmark::DoNotOptimize(faces);
  }
  st.counters["faces"] = static_cast<double>(faces);
  st.counters["segments"] = static_cast<double>(count_segments(lw));
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * count_segments(lw)));
}

#ifdef KERF_HAVE_CGAL
using K = CGAL::Exact_predicates_exact_constructions_kernel;
using Traits = CGAL::Arr_segment_traits_2<K>;
using Arr = CGAL::Arrangement_2<Traits>;

std::vector<Traits::Curve_2> cgal_segments(const Linework& lw) {
  std::vector<Traits::Curve_2> segs;
  for (const auto& p : lw.polylines)
    for (std::size_t i = 1; i < p.points.size(); ++i) {
      const K::Point_2 a(p.points[i - 1].x, p.points[i - 1].y), b(p.points[i].x, p.points[i].y);
      if (a != b) segs.emplace_back(a, b);  // CGAL needs non-degenerate segments
    }
  return segs;
}

std::size_t cgal_faces(const std::vector<Traits::Curve_2>& segs) {
  Arr arr;
  CGAL::insert(arr, segs.begin(), segs.end());
  return arr.number_of_faces() - 1;
}

// The bounded faces of the exact arrangement, and how many of them are at least `width` wide on
// average (2 area / perimeter, holes included): the faces a map rounding to a grid of width / 4
// is expected to keep. The area is summed in CGAL's exact numbers: in doubles a sliver's area is
// rounding, and a face a nanometre across far from the origin measured micrometres wide.
std::pair<std::size_t, std::size_t> cgal_faces_and_wide(const std::vector<Traits::Curve_2>& segs, double width) {
  Arr arr;
  CGAL::insert(arr, segs.begin(), segs.end());
  std::size_t wide = 0;
  for (auto f = arr.faces_begin(); f != arr.faces_end(); ++f) {
    if (f->is_unbounded()) continue;
    std::vector<Arr::Ccb_halfedge_const_circulator> ccbs{f->outer_ccb()};
    for (auto hole = f->inner_ccbs_begin(); hole != f->inner_ccbs_end(); ++hole) ccbs.push_back(*hole);
    K::FT twice = 0;
    double perimeter = 0;
    for (auto first : ccbs) {
      auto h = first;
      do {
        const K::Point_2 &a = h->source()->point(), &b = h->target()->point();
        twice += a.x() * b.y() - b.x() * a.y();
        perimeter += std::sqrt(CGAL::to_double(CGAL::squared_distance(a, b)));
      } while (++h != first);
    }
    const double area = 0.5 * CGAL::to_double(twice);
    wide += perimeter > 0 && 2 * std::abs(area) / perimeter >= width;
  }
  return {arr.number_of_faces() - 1, wide};
}

void run_cgal(benchmark::State& st, const Linework& lw) {
  const std::vector<Traits::Curve_2> segs = cgal_segments(lw);
  std::size_t faces = 0;
  {
    Arr warm;  // warm-up, untimed
    CGAL::insert(warm, segs.begin(), segs.end());
  }
  for (auto _ : st) {
    Arr arr;
    CGAL::insert(arr, segs.begin(), segs.end());
    faces = arr.number_of_faces() - 1;
    benchmark::DoNotOptimize(faces);
  }
  st.counters["faces"] = static_cast<double>(faces);
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * segs.size()));
}
#endif

#ifdef KERF_HAVE_GEOS
// One GEOS build: linestrings from the polylines, unary union (noding), polygonize; the faces.
// `failed` is set when GEOS returns no result (an exception inside, e.g. a TopologyException);
// with `invalid`, the polygons GEOSisValid rejects are counted into it (not timed: only the
// untimed build asks).
std::size_t geos_faces(GEOSContextHandle_t h, const Linework& lw, bool* failed = nullptr, std::size_t* invalid = nullptr) {
  std::vector<GEOSGeometry*> lines;
  for (const auto& p : lw.polylines) {
    GEOSCoordSequence* seq = GEOSCoordSeq_create_r(h, static_cast<unsigned>(p.points.size()), 2);
    for (unsigned i = 0; i < p.points.size(); ++i) GEOSCoordSeq_setXY_r(h, seq, i, p.points[i].x, p.points[i].y);
    lines.push_back(GEOSGeom_createLineString_r(h, seq));
  }
  GEOSGeometry* mls = GEOSGeom_createCollection_r(h, GEOS_MULTILINESTRING, lines.data(), static_cast<unsigned>(lines.size()));
  GEOSGeometry* noded = GEOSUnaryUnion_r(h, mls);
  const GEOSGeometry* in[] = {noded};
  GEOSGeometry* polys = noded ? GEOSPolygonize_r(h, in, 1) : nullptr;
  const std::size_t faces = polys ? static_cast<std::size_t>(GEOSGetNumGeometries_r(h, polys)) : 0;
  if (failed) *failed = !polys;
  if (invalid && polys)
    for (std::size_t k = 0; k < faces; ++k) *invalid += GEOSisValid_r(h, GEOSGetGeometryN_r(h, polys, static_cast<int>(k))) != 1;
  if (polys) GEOSGeom_destroy_r(h, polys);
  if (noded) GEOSGeom_destroy_r(h, noded);
  GEOSGeom_destroy_r(h, mls);
  return faces;
}
void run_geos(benchmark::State& st, const Linework& lw) {
  GEOSContextHandle_t h = GEOS_init_r();
  std::size_t faces = geos_faces(h, lw);  // warm-up, untimed
  for (auto _ : st) {
    faces = geos_faces(h, lw);
    benchmark::DoNotOptimize(faces);
  }
  GEOS_finish_r(h);
  st.counters["faces"] = static_cast<double>(faces);
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * count_segments(lw)));
}
#endif

// ---- Peers' own test data (../shared/corpus/peer-*, read as tests/peer_data_test.cpp reads it)
// Family k: 0 manifold's triangulation corpus (polygon_corpus.txt: degenerate and self-touching
// polygons from its bug reports), 1 its sponge.txt (slices of a Menger sponge), 2 Clipper2's
// clipping cases (Polygons.txt, subjects and clips together), 3 GEOS's xmltester overlay cases
// at floating precision (A and B together, moved towards the origin by whole units; the
// robust/ set holds inputs that broke GEOS's or JTS's noding). Each set is a map of its own;
// sets beyond kerf's coordinate range (±2^20 mm) are left out for every peer and counted.
struct PeerSets {
  std::vector<Linework> sets;
  std::size_t segments = 0, out_of_range = 0;
  std::vector<long> exact;  // CGAL's bounded faces per set; empty without CGAL
  std::vector<long> wide;   // those of them at least 4 grid steps wide on average
};

const PeerSets& peer_sets(int family) {
  static std::map<int, PeerSets> cache;
  auto it = cache.find(family);
  if (it != cache.end()) return it->second;
  namespace peers = kerf::test::peers;
  const std::string dir = std::string(KERF_CORPUS_DIR);
  std::vector<std::vector<peers::Ring>> rings;
  if (family == 0 || family == 1) {
    for (auto& set : peers::manifold_sets(kerf::test::read_file(dir + "/peer-manifold-polygons/" + (family == 0 ? "polygon_corpus.txt" : "sponge.txt"))))
      rings.push_back(std::move(set.rings));
  } else if (family == 2) {
    for (auto& c : peers::clipper_cases(kerf::test::read_file(dir + "/peer-clipper2/Polygons.txt"))) {
      rings.push_back(std::move(c.subjects));
      rings.back().insert(rings.back().end(), c.clips.begin(), c.clips.end());
    }
  } else {
    for (const std::string& file : kerf::test::files_under(dir + "/peer-geos/xmltester", ".xml")) {
      const std::string xml = kerf::test::read_file(file);
      if (xml.find("precisionModel scale") != std::string::npos) continue;  // fixed precision
      for (const auto& c : peers::xml_cases(xml))
        if (auto pair = peers::polygonal_pair(c)) rings.push_back(std::move(pair->rings));
    }
  }
  PeerSets out;
  for (const auto& r : rings) {
    if (r.empty()) continue;
    if (!peers::in_range(r)) {
      ++out.out_of_range;
      continue;
    }
    out.sets.push_back(peers::chains(r, true));
    out.segments += count_segments(out.sets.back());
  }
#ifdef KERF_HAVE_CGAL
  for (const Linework& lw : out.sets) {
    const auto [faces, wide] = cgal_faces_and_wide(cgal_segments(lw), 4 * kerf::kGridQuantumMm);
    out.exact.push_back(static_cast<long>(faces));
    out.wide.push_back(static_cast<long>(wide));
  }
#endif
  return cache.emplace(family, std::move(out)).first->second;
}

// The counters every peer reports on a family: its faces over all sets, and (when CGAL is there
// to give the exact arrangement) the sets whose count differs from the exact one, those with
// more faces than it (faces that do not exist) and those with fewer than its faces at least 4
// grid steps wide on average (lost faces; narrower ones a 2^-20 mm grid may collapse), and the
// sets it failed on.
void peer_set_counters(benchmark::State& st, const PeerSets& ps, const std::vector<long>& faces, std::size_t failed) {
  long total = 0, wide = 0;
  std::size_t differ = 0, above = 0, lost = 0;
  for (std::size_t k = 0; k < faces.size(); ++k) {
    total += std::max(faces[k], 0L);
    if (ps.exact.empty() || faces[k] < 0) continue;
    differ += faces[k] != ps.exact[k];
    above += faces[k] > ps.exact[k];
    lost += faces[k] < ps.wide[k];
    wide += ps.wide[k];
  }
  st.counters["faces"] = static_cast<double>(total);
  st.counters["sets"] = static_cast<double>(ps.sets.size());
  st.counters["segments"] = static_cast<double>(ps.segments);
  st.counters["out_of_range"] = static_cast<double>(ps.out_of_range);
  if (!ps.exact.empty()) {
    st.counters["differ"] = static_cast<double>(differ);
    st.counters["above"] = static_cast<double>(above);
    st.counters["lost"] = static_cast<double>(lost);
    st.counters["wide"] = static_cast<double>(wide);
  }
  st.counters["failed"] = static_cast<double>(failed);
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * ps.segments));
}

void BM_KerfPeerSets(benchmark::State& st) {
  const PeerSets& ps = peer_sets(static_cast<int>(st.range(0)));
  std::vector<long> faces(ps.sets.size(), -1);  // -1: an error
  std::size_t failed = 0, invalid = 0;
  for (std::size_t k = 0; k < ps.sets.size(); ++k) {  // untimed: the counts, and the warm-up
    auto map = kerf::build_planar_map(ps.sets[k]);
    if (!map) {
      ++failed;
      continue;
    }
    faces[k] = static_cast<long>(map->faces.size() - 1);
    invalid += map->euler_defect() != 0;
  }
  for (auto _ : st)
    for (const Linework& lw : ps.sets) benchmark::DoNotOptimize(kerf::build_planar_map(lw).has_value());
  peer_set_counters(st, ps, faces, failed);
  st.counters["invalid"] = static_cast<double>(invalid);
}
BENCHMARK(BM_KerfPeerSets)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
#ifdef KERF_HAVE_CGAL
void BM_CgalEpeckPeerSets(benchmark::State& st) {
  const PeerSets& ps = peer_sets(static_cast<int>(st.range(0)));
  std::vector<std::vector<Traits::Curve_2>> segs;
  for (const Linework& lw : ps.sets) segs.push_back(cgal_segments(lw));
  for (auto _ : st)
    for (const auto& s : segs) benchmark::DoNotOptimize(cgal_faces(s));
  peer_set_counters(st, ps, ps.exact, 0);
}
BENCHMARK(BM_CgalEpeckPeerSets)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
#endif
#ifdef KERF_HAVE_GEOS
void BM_GeosPeerSets(benchmark::State& st) {
  const PeerSets& ps = peer_sets(static_cast<int>(st.range(0)));
  GEOSContextHandle_t h = GEOS_init_r();
  std::vector<long> faces(ps.sets.size(), -1);
  std::size_t failed = 0, invalid = 0;
  for (std::size_t k = 0; k < ps.sets.size(); ++k) {  // untimed: the counts and validity, and the warm-up
    bool f = false;
    const std::size_t n = geos_faces(h, ps.sets[k], &f, &invalid);
    if (f) ++failed;
    else faces[k] = static_cast<long>(n);
  }
  for (auto _ : st)
    for (const Linework& lw : ps.sets) benchmark::DoNotOptimize(geos_faces(h, lw));
  GEOS_finish_r(h);
  peer_set_counters(st, ps, faces, failed);
  st.counters["invalid"] = static_cast<double>(invalid);
}
BENCHMARK(BM_GeosPeerSets)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
#endif

// Snapping alone, to read as a share of the planar-map time on the same input.
void BM_KerfSnapJigsaw(benchmark::State& st) {
  const Linework& lw = jigsaw(static_cast<int>(st.range(0)));
  std::size_t junctions = 0;
  for (auto _ : st) {
    auto s = kerf::snap(lw);
    junctions = s ? s->junctions.size() : 0;
    benchmark::DoNotOptimize(junctions);
  }
  st.counters["junctions"] = static_cast<double>(junctions);
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * count_segments(lw)));
}
BENCHMARK(BM_KerfSnapJigsaw)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

void BM_KerfSynthetic(benchmark::State& st) { run_kerf(st, synthetic(static_cast<std::size_t>(st.range(0)))); }
void BM_KerfJigsaw(benchmark::State& st) { run_kerf(st, jigsaw(static_cast<int>(st.range(0)))); }
BENCHMARK(BM_KerfSynthetic)->Arg(10000)->Arg(50000)->Arg(200000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KerfJigsaw)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
// Arg = 2 * family + perturbed: 0/1 collinear overlaps, 2/3 lines through one point, 4/5 near-tangent circles.
void BM_KerfDegenerate(benchmark::State& st) { run_kerf(st, degenerate_input(static_cast<int>(st.range(0)))); }
BENCHMARK(BM_KerfDegenerate)->DenseRange(0, 5)->Unit(benchmark::kMillisecond);
// Lines crossing in a crowd (bench/lineart_gen.h crowded_star, ends moved by 1 µm): kerf alone,
// its growth with the line count (the crossings grow with its square).
void BM_KerfCrowdedStar(benchmark::State& st) {
  static std::map<std::int64_t, Linework> cache;
  auto it = cache.find(st.range(0));
  if (it == cache.end()) it = cache.emplace(st.range(0), kerf::bench::crowded_star(static_cast<int>(st.range(0)), 1e-3, 9)).first;
  run_kerf(st, it->second);
  st.SetComplexityN(st.range(0) * st.range(0));
}
BENCHMARK(BM_KerfCrowdedStar)->Arg(100)->Arg(200)->Arg(400)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oNLogN);
void BM_KerfKeptSynthetic(benchmark::State& st) { run_kerf(st, synthetic(static_cast<std::size_t>(st.range(0))), true); }
void BM_KerfKeptJigsaw(benchmark::State& st) { run_kerf(st, jigsaw(static_cast<int>(st.range(0))), true); }
void BM_KerfKeptDegenerate(benchmark::State& st) { run_kerf(st, degenerate_input(static_cast<int>(st.range(0))), true); }
BENCHMARK(BM_KerfKeptSynthetic)->Arg(10000)->Arg(50000)->Arg(200000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KerfKeptJigsaw)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KerfKeptDegenerate)->DenseRange(0, 5)->Unit(benchmark::kMillisecond);
#ifdef KERF_HAVE_CGAL
void BM_CgalEpeckSynthetic(benchmark::State& st) { run_cgal(st, synthetic(static_cast<std::size_t>(st.range(0)))); }
void BM_CgalEpeckJigsaw(benchmark::State& st) { run_cgal(st, jigsaw(static_cast<int>(st.range(0)))); }
BENCHMARK(BM_CgalEpeckSynthetic)->Arg(10000)->Arg(50000)->Arg(200000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CgalEpeckJigsaw)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
void BM_CgalEpeckDegenerate(benchmark::State& st) { run_cgal(st, degenerate_input(static_cast<int>(st.range(0)))); }
BENCHMARK(BM_CgalEpeckDegenerate)->DenseRange(0, 5)->Unit(benchmark::kMillisecond);
#endif
#ifdef KERF_HAVE_GEOS
void BM_GeosSynthetic(benchmark::State& st) { run_geos(st, synthetic(static_cast<std::size_t>(st.range(0)))); }
void BM_GeosJigsaw(benchmark::State& st) { run_geos(st, jigsaw(static_cast<int>(st.range(0)))); }
BENCHMARK(BM_GeosSynthetic)->Arg(10000)->Arg(50000)->Arg(200000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeosJigsaw)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
void BM_GeosDegenerate(benchmark::State& st) { run_geos(st, degenerate_input(static_cast<int>(st.range(0)))); }
BENCHMARK(BM_GeosDegenerate)->DenseRange(0, 5)->Unit(benchmark::kMillisecond);
#endif

}  // namespace

BENCHMARK_MAIN();
