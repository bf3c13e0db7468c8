// SPDX-License-Identifier: GPL-3.0-or-later
// Flattening throughput and vertex count: kerf's certified flattener against the classical
// recursive de Casteljau subdivision with a flatness test, at the same *guaranteed* tolerance
// (the baseline subdivides until every control point is within tol of the chord, which by the
// convex-hull property guarantees the same Hausdorff bound). Both run in the same process on the
// same seeded curves, so the figures read as ratios: segments/curve and output segments/s.

#include <kerf/flatten.h>

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

namespace {

using kerf::Point;
using kerf::Segment;

std::vector<Segment> make_curves(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-50, 50);
  std::vector<Segment> out;
  for (std::size_t i = 0; i < n; ++i) {
    const Point a{u(rng), u(rng)}, d{u(rng), u(rng)};
    const Point b{u(rng), u(rng)}, c{u(rng), u(rng)};
    out.push_back(i % 4 == 3 ? Segment::quad(a, b, d) : Segment::cubic(a, b, c, d));
  }
  return out;
}

// Baseline: recursive midpoint subdivision until the control polygon is within tol of the chord.
void baseline(const Segment& s, double tol, std::vector<Point>& out, int depth = 0) {
  double dev = 0;
  for (int i = 1; i < s.degree(); ++i) dev = std::max(dev, kerf::distance_to_segment(s.p[i], s.start(), s.end()));
  if (dev <= tol || depth >= 40) {
    out.push_back(s.end());
    return;
  }
  const auto [l, r] = kerf::split(s, 0.5);
  baseline(l, tol, out, depth + 1);
  baseline(r, tol, out, depth + 1);
}

void BM_KerfFlatten(benchmark::State& st) {
  const double tol = 1.0 / static_cast<double>(st.range(0)) ;  // range(0) = 1/tolerance (mm^-1)
  const auto curves = make_curves(2000, 1);
  std::vector<Point> pts;
  std::vector<double> ts;
  std::size_t segs = 0;
  for (auto _ : st) {
    pts.clear();
    ts.clear();
    for (const auto& c : curves) kerf::flatten_segment(c, tol, pts, ts);
    benchmark::DoNotOptimize(pts.data());
    segs += pts.size();
  }
  st.SetItemsProcessed(static_cast<std::int64_t>(segs));
  st.counters["segs_per_curve"] = static_cast<double>(pts.size()) / static_cast<double>(curves.size());
}

void BM_BaselineDeCasteljau(benchmark::State& st) {
  const double tol = 1.0 / static_cast<double>(st.range(0));
  const auto curves = make_curves(2000, 1);
  std::vector<Point> pts;
  std::size_t segs = 0;
  for (auto _ : st) {
    pts.clear();
    for (const auto& c : curves) baseline(c, tol, pts);
    benchmark::DoNotOptimize(pts.data());
    segs += pts.size();
  }
  st.SetItemsProcessed(static_cast<std::int64_t>(segs));
  st.counters["segs_per_curve"] = static_cast<double>(pts.size()) / static_cast<double>(curves.size());
}

// range(0) is 1/tolerance: 10 -> 0.1 mm, 1000 -> 1 µm, 64 is the smoke-test size.
BENCHMARK(BM_KerfFlatten)->Arg(10)->Arg(64)->Arg(1000)->Arg(10000);
BENCHMARK(BM_BaselineDeCasteljau)->Arg(10)->Arg(64)->Arg(1000)->Arg(10000);

}  // namespace

BENCHMARK_MAIN();
