// SPDX-License-Identifier: GPL-3.0-or-later
// Every stage of the fabrication job on its own, on the corpus jigsaws (115, 189 and 620
// pieces), with the input size as the complexity N so growth is visible: read, flatten, snap,
// planar map, sanitize, pieces, offset, machinability checks, and the whole fab job. Ratios
// between stages (e.g. checks / planar map) come from one run: docs/benchmarks.md.

#include <kerf/fabricate.h>
#include <kerf/machining.h>
#include <kerf/memory.h>

#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>
#include <map>

namespace {

struct Input {
  std::string text;
  kerf::Art art;
  kerf::Linework flat, snapped;
  kerf::PlanarMap map, clean;
  std::vector<kerf::Piece> pieces;
  std::vector<kerf::Cut> cuts;
  std::size_t n = 0;  // polyline vertices: the size every later stage grows with
};

const Input& input(int which) {
  static std::map<int, Input> cache;
  auto it = cache.find(which);
  if (it != cache.end()) return it->second;
  static const char* names[] = {"mchrisman-irregular-115.svg", "mchrisman-deco-190-pattern.svg", "mchrisman-deco-620-pattern.svg"};
  Input in;
  std::ifstream f(std::string(KERF_CORPUS_DIR) + "/lineart-jigsaw/" + names[which]);
  in.text.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  in.art = kerf::read_svg(in.text).value();
  in.flat = kerf::flatten(in.art, kerf::kDefaultFlattenToleranceMm).value();
  in.snapped = kerf::snap(in.flat, {}).value().lines;
  in.map = kerf::build_planar_map(in.snapped).value();
  kerf::SanitizeOptions so;
  so.sliver_width_mm = kerf::kDefaultGapMm;
  in.clean = kerf::sanitize(in.map, so).map;
  in.pieces = kerf::extract_pieces(in.clean, in.art, in.snapped);
  in.cuts = kerf::offset_pieces(in.pieces, {}).value().cuts;
  in.n = in.flat.vertex_count();
  return cache.emplace(which, std::move(in)).first->second;
}

template <class F>
void stage(benchmark::State& st, F&& f) {
  const Input& in = input(static_cast<int>(st.range(0)));
  for (auto _ : st) f(in);
  st.SetComplexityN(static_cast<benchmark::IterationCount>(in.n));
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * in.n));
  st.counters["pieces"] = static_cast<double>(in.pieces.size());
}

void BM_Read(benchmark::State& st) {
  stage(st, [](const Input& in) { benchmark::DoNotOptimize(kerf::read_svg(in.text)); });
}
void BM_Flatten(benchmark::State& st) {
  stage(st, [](const Input& in) { benchmark::DoNotOptimize(kerf::flatten(in.art, kerf::kDefaultFlattenToleranceMm)); });
}
void BM_Snap(benchmark::State& st) {
  stage(st, [](const Input& in) { benchmark::DoNotOptimize(kerf::snap(in.flat, {})); });
}
void BM_PlanarMap(benchmark::State& st) {
  stage(st, [](const Input& in) { benchmark::DoNotOptimize(kerf::build_planar_map(in.snapped)); });
}
// The same with a kerf::ScratchMemory around the loop (include/kerf/memory.h): each build reuses
// the scratch the previous one freed, so the time is the map's own, not the heap's state.
void BM_PlanarMapKept(benchmark::State& st) {
  kerf::ScratchMemory keep;
  stage(st, [](const Input& in) { benchmark::DoNotOptimize(kerf::build_planar_map(in.snapped)); });
}
void BM_Sanitize(benchmark::State& st) {
  stage(st, [](const Input& in) {
    kerf::SanitizeOptions so;
    so.sliver_width_mm = kerf::kDefaultGapMm;
    benchmark::DoNotOptimize(kerf::sanitize(in.map, so));
  });
}
void BM_Pieces(benchmark::State& st) {
  stage(st, [](const Input& in) { benchmark::DoNotOptimize(kerf::extract_pieces(in.clean, in.art, in.snapped)); });
}
void BM_Offset(benchmark::State& st) {
  stage(st, [](const Input& in) { benchmark::DoNotOptimize(kerf::offset_pieces(in.pieces, {})); });
}
void BM_Checks(benchmark::State& st) {
  stage(st, [](const Input& in) {
    benchmark::DoNotOptimize(kerf::check_machinability(in.art, in.pieces, in.cuts, kerf::Tool{3.175}, kerf::Stock{}, {}));
  });
}
// The same checks on one thread per hardware thread (CheckOptions::threads = 0): the report is
// identical; the ratio to BM_Checks is the parallel speed-up on this machine.
void BM_ChecksAllThreads(benchmark::State& st) {
  kerf::CheckOptions o;
  o.threads = 0;
  stage(st, [&](const Input& in) {
    benchmark::DoNotOptimize(kerf::check_machinability(in.art, in.pieces, in.cuts, kerf::Tool{3.175}, kerf::Stock{}, o));
  });
}
void BM_WholeFab(benchmark::State& st) {
  stage(st, [](const Input& in) { benchmark::DoNotOptimize(kerf::fabricate(in.text)); });
}

#define KERF_STAGE(fn) BENCHMARK(fn)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oNLogN)
KERF_STAGE(BM_Read);
KERF_STAGE(BM_Flatten);
KERF_STAGE(BM_Snap);
KERF_STAGE(BM_PlanarMap);
KERF_STAGE(BM_PlanarMapKept);
KERF_STAGE(BM_Sanitize);
KERF_STAGE(BM_Pieces);
KERF_STAGE(BM_Offset);
KERF_STAGE(BM_WholeFab);
BENCHMARK(BM_Checks)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oNLogN)->Iterations(1);
BENCHMARK(BM_ChecksAllThreads)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oNLogN)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
