// SPDX-License-Identifier: GPL-3.0-or-later
// Curves, unflattened: CGAL's exact Bézier arrangement (Arr_Bezier_curve_traits_2 over CORE
// algebraic numbers, every line, quadratic and cubic segment inserted as a Bézier curve) against
// kerf on the same curves in the same run (flattening to 1 µm plus the exact planar map, the
// way kerf fab builds its map). CGAL runs in a child process under a time cap (seconds in
// KERF_BEZIER_CAP_S, default 60): a case that exceeds it, crashes or throws counts as a failure
// instead of hanging the run (CGAL issue 9176 reports crashes on ordinary curves).
// Counters: faces = bounded faces found; failed = 1 on time-out (timeout = 1) or crash (an
// exception: exception = 1, its message on stderr; or a signal: its number in signal).

#include <kerf/flatten.h>
#include <kerf/planar_map.h>
#include <kerf/svg.h>

#include <benchmark/benchmark.h>

#include <CGAL/Arr_Bezier_curve_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <CGAL/CORE_algebraic_number_traits.h>
#include <CGAL/Cartesian.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <poll.h>
#include <random>
#include <sys/wait.h>
#include <unistd.h>

namespace {

using Nt = CGAL::CORE_algebraic_number_traits;
using RatKernel = CGAL::Cartesian<Nt::Rational>;
using AlgKernel = CGAL::Cartesian<Nt::Algebraic>;
using Traits = CGAL::Arr_Bezier_curve_traits_2<RatKernel, AlgKernel, Nt>;
using Arrangement = CGAL::Arrangement_2<Traits>;

// Inputs 0-3: corpus jigsaws; 10 + k: k-th random cubic set.
const kerf::Art& input(int code) {
  static std::map<int, kerf::Art> cache;
  auto it = cache.find(code);
  if (it != cache.end()) return it->second;
  kerf::Art art;
  if (code < 10) {
    static const char* names[] = {"jigsawR-hexagonal_puzzle.svg", "mchrisman-irregular-115.svg", "mchrisman-deco-190-pattern.svg",
                                  "mchrisman-deco-620-pattern.svg"};
    std::ifstream in(std::string(KERF_CORPUS_DIR) + "/lineart-jigsaw/" + names[code]);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (auto a = kerf::read_svg(text)) art = std::move(*a);
  } else {
    // Random cubics in a 100 mm square (seeded): many crossings, some near-tangencies.
    static const int counts[] = {10, 30, 100};
    std::mt19937_64 rng(20261213 + code);
    std::uniform_real_distribution<double> c(0, 100);
    art.shapes.emplace_back();
    for (int i = 0; i < counts[code - 10]; ++i) {
      kerf::ArtCurve curve;
      curve.id = "cubic#" + std::to_string(i);
      curve.segments.push_back(kerf::Segment::cubic({c(rng), c(rng)}, {c(rng), c(rng)}, {c(rng), c(rng)}, {c(rng), c(rng)}));
      art.curves.push_back(std::move(curve));
    }
  }
  return cache.emplace(code, std::move(art)).first->second;
}

void BM_KerfCurves(benchmark::State& st) {
  const kerf::Art& art = input(static_cast<int>(st.range(0)));
  std::size_t faces = 0;
  for (auto _ : st) {
    auto lw = kerf::flatten(art, 0.001);
    auto map = lw ? kerf::build_planar_map(*lw) : kerf::Expected<kerf::PlanarMap>(lw.error());
    if (!map) {
      st.SkipWithError(map.error().message.c_str());
      return;
    }
    faces = map->faces.size() - 1;
    benchmark::DoNotOptimize(faces);
  }
  st.counters["faces"] = static_cast<double>(faces);
  st.counters["curves"] = static_cast<double>(art.segment_count());
}

struct ChildResult {
  bool timeout = false, crash = false;
  bool exception = false;  // the child threw (a precondition or assertion of CGAL's, say)
  int signal = 0;          // the signal that ended the child, if one did
  double seconds = 0;
  long faces = -1;
};

// Inserts every segment of the art as a Bézier curve into a CGAL arrangement, in a child
// process; the parent waits at most `cap` seconds.
ChildResult run_cgal_child(const kerf::Art& art, double cap) {
  int fd[2];
  if (pipe(fd) != 0) return {false, true};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    try {
      std::vector<Traits::Curve_2> curves;
      for (const auto& curve : art.curves)
        for (const auto& s : curve.segments) {
          std::vector<RatKernel::Point_2> pts;
          for (int k = 0; k <= s.degree(); ++k) pts.emplace_back(Nt::Rational(s.p[k].x), Nt::Rational(s.p[k].y));
          if (pts.front() == pts.back() && s.degree() == 1) continue;  // zero-length line
          curves.emplace_back(pts.begin(), pts.end());
        }
      const auto t0 = std::chrono::steady_clock::now();
      Arrangement arr;
      CGAL::insert(arr, curves.begin(), curves.end());
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      char buf[64];
      const int n = std::snprintf(buf, sizeof buf, "%ld %.9f\n", static_cast<long>(arr.number_of_faces()) - 1, secs);
      if (write(fd[1], buf, static_cast<std::size_t>(n)) != n) _exit(3);
      _exit(0);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "CGAL Bézier arrangement threw: %s\n", e.what());
      _exit(2);
    } catch (...) {
      std::fprintf(stderr, "CGAL Bézier arrangement threw a non-standard exception\n");
      _exit(2);
    }
  }
  close(fd[1]);
  ChildResult res;
  pollfd p{fd[0], POLLIN, 0};
  const int ready = poll(&p, 1, static_cast<int>(cap * 1000));
  if (ready <= 0) {
    kill(pid, SIGKILL);
    res.timeout = true;
  } else {
    char buf[64] = {};
    const ssize_t got = read(fd[0], buf, sizeof buf - 1);
    if (got <= 0 || std::sscanf(buf, "%ld %lf", &res.faces, &res.seconds) != 2) res.crash = true;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!res.timeout && !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
    res.crash = true;
    res.exception = WIFEXITED(status) && WEXITSTATUS(status) == 2;
    res.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  }
  close(fd[0]);
  return res;
}

void BM_CgalBezierCurves(benchmark::State& st) {
  const kerf::Art& art = input(static_cast<int>(st.range(0)));
  const char* env = std::getenv("KERF_BEZIER_CAP_S");
  const double cap = env ? std::atof(env) : 60.0;
  ChildResult res;
  for (auto _ : st) {
    res = run_cgal_child(art, cap);
    st.SetIterationTime(res.timeout || res.crash ? cap : res.seconds);
  }
  st.counters["faces"] = static_cast<double>(res.faces);
  st.counters["failed"] = res.timeout || res.crash ? 1 : 0;
  st.counters["timeout"] = res.timeout ? 1 : 0;
  st.counters["exception"] = res.exception ? 1 : 0;
  st.counters["signal"] = res.signal;
  st.counters["curves"] = static_cast<double>(art.segment_count());
}

#define KERF_CURVE_INPUTS ->DenseRange(0, 3)->Arg(10)->Arg(11)->Arg(12)->Unit(benchmark::kMillisecond)
BENCHMARK(BM_KerfCurves) KERF_CURVE_INPUTS;
BENCHMARK(BM_CgalBezierCurves) KERF_CURVE_INPUTS->UseManualTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
