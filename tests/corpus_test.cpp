// SPDX-License-Identifier: GPL-3.0-or-later
// Every SVG in the shared corpus: read without crashing (errors must be clear and are counted),
// and every curve flattened within the tolerance contract, measured directly.

#include <kerf/flatten.h>
#include <kerf/preview.h>
#include <kerf/svg.h>

#include "art_check.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <iostream>
#include <map>

namespace kerf {
namespace {

struct CorpusArt {
  std::string file;
  Art art;
};

const std::vector<CorpusArt>& corpus_art() {
  static std::vector<CorpusArt> arts = [] {
    std::vector<CorpusArt> out;
    const std::string dir = test::corpus_dir();
    if (dir.empty()) return out;
    for (const auto& f : test::files_under(dir, ".svg")) {
      auto a = read_svg_file(f);
      if (a) out.push_back({f, std::move(a).value()});
    }
    return out;
  }();
  return arts;
}

void require_corpus() {
  if (!test::corpus_dir().empty()) return;
  if (test::in_ci()) FAIL() << "the shared corpus (../shared/corpus) is missing";
  GTEST_SKIP() << "shared corpus not found";
}

TEST(Corpus, EverySvgReadsOrFailsWithAClearError) {
  require_corpus();
  const auto files = test::files_under(test::corpus_dir(), ".svg");
  std::map<std::string, int> errors_by_kind;
  std::size_t ok = 0, curves = 0, warnings = 0;
  for (const auto& f : files) {
    auto a = read_svg_file(f);
    if (!a) {
      EXPECT_FALSE(a.error().message.empty()) << f;
      ++errors_by_kind[to_string(a.error().kind)];
      std::cout << "  corpus error: " << f << ": " << a.error().describe() << "\n";
      continue;
    }
    ++ok;
    curves += a->curves.size();
    warnings += a->warnings.size();
    // Real-world files (everything but the parser conformance sets) have valid path data.
    if (f.find("/parser-") == std::string::npos) {
      for (const auto& w : a->warnings) EXPECT_NE(w.code, "path-data") << f << ": " << w.message;
    }
    for (const auto& c : a->curves) {
      ASSERT_FALSE(c.segments.empty()) << f;
      for (std::size_t k = 1; k < c.segments.size(); ++k) ASSERT_EQ(c.segments[k - 1].end(), c.segments[k].start()) << f;
      if (c.closed) {
        ASSERT_EQ(c.segments.back().end(), c.segments.front().start()) << f;
      }
    }
  }
  std::size_t errors = 0;
  for (const auto& [k, n] : errors_by_kind) errors += n;
  std::cout << "  corpus: " << files.size() << " SVG files, " << ok << " read (" << curves << " curves, " << warnings
            << " warnings), " << errors << " rejected with an error\n";
  EXPECT_GT(files.size(), 1000u);
  // Errors are allowed only where the input really is unusable; nearly all files must read.
  EXPECT_GE(ok, files.size() * 98 / 100);
  EXPECT_GT(curves, 10000u);
}

// art_svg writes what kerf read as plain SVG in mm; read again, it is the same art, bit for bit:
// every curve's segments and flags, and every drawn shape's paint.
TEST(Corpus, ArtSvgReadsBackAsTheSameArt) {
  require_corpus();
  std::size_t shapes = 0;
  for (const CorpusArt& ca : corpus_art()) {
    const Art& a = ca.art;
    auto b = read_svg(art_svg(a));
    ASSERT_TRUE(b.has_value()) << ca.file << ": " << b.error().describe();
    EXPECT_EQ(test::art_difference(a, *b), "") << ca.file;
    shapes += a.shapes.size();
  }
  EXPECT_GT(shapes, 5000u);
}

TEST(Corpus, FlatteningContractHoldsOnEveryCurve) {
  require_corpus();
  std::size_t chords = 0;
  for (double tol : {1e-1, 1e-2, 1e-3, 1e-4}) {
    double worst = 0;
    for (const auto& ca : corpus_art()) {
      auto lw = flatten(ca.art, tol);
      ASSERT_TRUE(lw) << ca.file << ": " << lw.error().describe();
      for (const Polyline& p : lw->polylines) {
        const ArtCurve& c = ca.art.curves[p.curve];
        for (std::size_t i = 1; i < p.points.size(); ++i) {
          const Provenance a = p.provenance[i - 1], b = p.provenance[i];
          // The chord from vertex i-1 to i covers segment b.segment from t(a) (0 if a is on the
          // previous segment's end) to t(b) (1 when b is the next segment's start).
          const std::uint32_t k = b.t == 0.0 ? b.segment - 1 : b.segment;
          const double t0 = a.segment == k ? a.t : 0.0, t1 = b.t == 0.0 ? 1.0 : b.t;
          const Segment& s = c.segments[k];
          ASSERT_EQ(eval(s, t0), p.points[i - 1]);
          ASSERT_EQ(eval(s, t1), p.points[i]);
          for (int m = 1; m < 4; ++m) {
            const double u = m / 4.0;
            const double d1 = distance_to_segment(eval(s, t0 + u * (t1 - t0)), p.points[i - 1], p.points[i]);
            const double d2 = tol >= 1e-2 ? nearest(s, lerp(p.points[i - 1], p.points[i], u)).distance : 0.0;
            worst = std::max({worst, d1, d2});
          }
          ++chords;
        }
      }
    }
    std::cout << "  corpus flatten tol " << tol << ": worst measured deviation " << worst << " mm\n";
    EXPECT_LE(worst, tol);
    EXPECT_GT(worst, 0.3 * tol);  // not vacuous: the tolerance is actually used
  }
  std::cout << "  corpus flatten: " << chords << " chords checked\n";
  EXPECT_GT(chords, 100000u);
}

}  // namespace
}  // namespace kerf
