// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Shared helpers for kerf's tests: seeded random curves and corpus discovery.

#include <kerf/bezier.h>
#include <kerf/fabricate.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace kerf::test {

/// Random segments from a fixed seed, with a share of degenerate families: cusps, loops,
/// collinear and coincident control points, and curves far below the tolerance.
class CurveGen {
 public:
  explicit CurveGen(unsigned seed) : rng_(seed) {}

  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  Point pt(double scale) { return {uni(-scale, scale), uni(-scale, scale)}; }

  Segment next() {
    const double scale = std::pow(10.0, uni(-1, 2));  // 0.1 mm .. 100 mm
    const Point a = pt(scale), b = pt(scale), c = pt(scale), d = pt(scale);
    switch (pick(10)) {
      case 0: return Segment::quad(a, b, c);
      case 1: {  // cusp: control points crossed so that the derivative vanishes
        const Point m = midpoint(a, d);
        return Segment::cubic(a, m + (d - m) * 1.5, m + (a - m) * 1.5, d);
      }
      case 2: return Segment::cubic(a, d, a, d);                       // loop-ish / self overlap
      case 3: return Segment::cubic(a, lerp(a, d, 0.3), lerp(a, d, 1.4), d);  // collinear, overshoot
      case 4: return Segment::cubic(a, a, d, d);                       // coincident control points
      case 5: return Segment::cubic(a, a, a, d);
      case 6: return Segment::quad(a, lerp(a, c, -0.5), c);           // collinear quad, backtracks
      case 7: {  // tiny curve, far below typical tolerances
        const Vec2 e{uni(-1e-5, 1e-5), uni(-1e-5, 1e-5)};
        return Segment::cubic(a, a + e, a - e, a + 2.0 * e);
      }
      default: return Segment::cubic(a, b, c, d);
    }
  }

 private:
  std::mt19937_64 rng_;
};

/// The shared corpus directory (../shared/corpus), or empty when it is not there.
inline std::string corpus_dir() {
  const std::string d = KERF_CORPUS_DIR;
  return std::filesystem::is_directory(d) ? d : std::string{};
}

/// Every file under `dir` with the extension `ext`, sorted.
inline std::vector<std::string> files_under(const std::string& dir, const std::string& ext) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

/// The whole file as a string (empty when it cannot be read).
inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A fab job on a corpus jigsaw (lineart-jigsaw/`name`) with fit offsets of 0.1 mm and the
/// checks for a 3.175 mm bit on `threads` threads; nullopt when the corpus is not there.
inline std::optional<Expected<FabResult>> fab_jigsaw(const std::string& name, unsigned threads = 1) {
  const std::string dir = corpus_dir();
  if (dir.empty()) return std::nullopt;
  FabOptions o;
  o.fit = true;
  o.offset.fit_mm = 0.1;
  o.check = true;
  o.tool.diameter_mm = 3.175;
  o.checks.threads = threads;
  return fabricate(read_file(dir + "/lineart-jigsaw/" + name), o);
}

/// True when running under CI, where a missing corpus is a failure rather than a skip.
inline bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

}  // namespace kerf::test
