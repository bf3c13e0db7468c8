// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/fabricate.h>
#include <kerf/geometry.h>
#include <kerf/morphology.h>
#include <kerf/offset.h>

#include "test_util.h"

#include <gtest/gtest.h>

#include <numbers>

#include <cmath>
#include <iostream>
#include <map>
#include <set>
#include <tuple>

namespace kerf {
namespace {

std::vector<Piece> pieces_of(const std::string& body, double size = 100) {
  const std::string s = std::to_string(size);
  FabOptions o;
  o.snap.gap_mm = 0;
  auto r = fabricate("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + s + "mm\" height=\"" + s + "mm\" viewBox=\"0 0 " + s + " " + s +
                         "\" fill=\"none\" stroke=\"black\">" + body + "</svg>",
                     o);
  EXPECT_TRUE(r) << (r ? "" : r.error().describe());
  return r ? r->pieces : std::vector<Piece>{};
}

// Seeded random designs: each `curves` closed random cubics in a 100 mm square, as pieces.
void add_random_designs(std::vector<std::pair<std::string, std::vector<Piece>>>& inputs, unsigned seed, int designs, int curves) {
  test::CurveGen gen(seed);
  for (int i = 0; i < designs; ++i) {
    std::string body;
    for (int k = 0; k < curves; ++k) {
      const Point a = gen.pt(40), b = gen.pt(40), c = gen.pt(40), d = gen.pt(40);
      auto P = [](Point p) { return std::to_string(50 + p.x) + " " + std::to_string(50 + p.y); };
      body += "<path d=\"M" + P(a) + " C" + P(b) + " " + P(c) + " " + P(d) + " Z\"/>";
    }
    inputs.emplace_back("random " + std::to_string(i), pieces_of(body));
  }
}

Offsets offsets_ok(const std::vector<Piece>& pieces, double fit, double limit = 4) {
  OffsetOptions o;
  o.fit_mm = fit;
  o.miter_limit = limit;
  auto r = offset_pieces(pieces, o);
  EXPECT_TRUE(r) << (r ? "" : r.error().describe());
  return r ? std::move(r).value() : Offsets{};
}

void expect_valid(const std::vector<Piece>& pieces, const Offsets& off, double fit, const std::string& what = "") {
  const OffsetReport rep = validate_offsets(pieces, off.cuts, fit);
  for (std::size_t i = 0; i < rep.issues.size() && i < 5; ++i)
    ADD_FAILURE() << what << ": " << rep.issues[i].kind << " piece " << rep.issues[i].piece << " at (" << rep.issues[i].at.x << ", "
                  << rep.issues[i].at.y << ") measured " << rep.issues[i].measured << " limit " << rep.issues[i].limit;
  if (!off.cuts.empty()) {
    EXPECT_GE(rep.min_boundary_distance, fit - 2e-6) << what;
  }
}

std::size_t count(const Offsets& o, const std::string& kind) {
  std::size_t n = 0;
  for (const auto& i : o.issues) n += i.kind == kind;
  return n;
}

// The miter-capped issues are exactly the reflex corners (right turns, the piece on the left)
// of pieces that keep a cut whose miter would lie farther than `limit` fits from the corner,
// each at its corner with that distance in fits, measured here from the turning angle θ as
// 1 / cos(θ / 2). Corners within 1e-9 of the limit may go either way; a point where a ring
// touches itself is several corners. Returns the count.
std::size_t expect_capped_corners(const std::vector<Piece>& pieces, const Offsets& off, double limit, const std::string& what) {
  std::map<std::tuple<std::uint32_t, double, double>, std::vector<double>> corners;  // (piece, x, y) -> ratios
  std::set<std::uint32_t> with_cut;
  for (const auto& c : off.cuts) with_cut.insert(c.piece);
  for (const Piece& p : pieces) {
    if (!with_cut.count(p.id)) continue;
    for (std::size_t r = 0; r <= p.holes.size(); ++r) {
      const auto& ring = r == 0 ? p.outer : p.holes[r - 1];
      const std::size_t n = ring.size();
      for (std::size_t i = 0; i < n; ++i) {
        const Vec2 d1 = ring[i] - ring[(i + n - 1) % n], d2 = ring[(i + 1) % n] - ring[i];
        const double turn = cross(d1, d2);
        if (!(turn < 0)) continue;
        const double theta = std::atan2(-turn, dot(d1, d2));
        corners[{p.id, ring[i].x, ring[i].y}].push_back(1 / std::cos(theta / 2));
      }
    }
  }
  std::size_t found = 0;
  std::set<std::tuple<std::uint32_t, double, double>> reported;
  for (const auto& is : off.issues) {
    if (is.kind != "miter-capped") continue;
    ++found;
    EXPECT_EQ(is.severity, "info") << what;
    EXPECT_EQ(is.limit, limit) << what;
    const auto key = std::make_tuple(is.piece, is.at.x, is.at.y);
    reported.insert(key);
    const auto it = corners.find(key);
    if (it == corners.end()) {
      ADD_FAILURE() << what << ": miter-capped at (" << is.at.x << ", " << is.at.y << ") is no reflex corner of piece " << is.piece;
      continue;
    }
    EXPECT_TRUE(std::any_of(it->second.begin(), it->second.end(),
                            [&](double ratio) { return ratio > limit * (1 - 1e-9) && std::abs(is.measured - ratio) <= 1e-6 * ratio; }))
        << what << ": miter-capped at (" << is.at.x << ", " << is.at.y << ") measured " << is.measured << ", corner ratios there "
        << testing::PrintToString(it->second);
  }
  for (const auto& [key, ratios] : corners)
    if (*std::max_element(ratios.begin(), ratios.end()) > limit * (1 + 1e-9)) {
      EXPECT_TRUE(reported.count(key)) << what << ": a reflex corner of piece " << std::get<0>(key) << " at (" << std::get<1>(key)
                                       << ", " << std::get<2>(key) << ") with miter ratio above " << limit
                                       << " is not reported as capped";
    }
  return found;
}

// Every split issue is where its piece splits: on the piece's boundary, at a point where the
// cut nearest to the boundary changes, so equally far (within the bisection's grid step) from
// two of the piece's cuts, and at least δ from all of them. Returns the count.
std::size_t expect_split_locations(const std::vector<Piece>& pieces, const Offsets& off, double fit, const std::string& what) {
  std::size_t found = 0;
  for (const auto& is : off.issues) {
    if (is.kind != "split") continue;
    ++found;
    const auto piece = std::find_if(pieces.begin(), pieces.end(), [&](const Piece& p) { return p.id == is.piece; });
    if (piece == pieces.end()) {
      ADD_FAILURE() << what << ": split issue of no piece";
      continue;
    }
    EXPECT_LE(distance_to_boundary({piece->outer, piece->holes, piece->area}, is.at), 1e-6)
        << what << ": split issue of piece " << is.piece << " not on its boundary";
    std::vector<double> to_cuts;
    for (const auto& c : off.cuts)
      if (c.piece == is.piece) to_cuts.push_back(distance_to_boundary({c.outer, c.holes, c.area}, is.at));
    EXPECT_EQ(static_cast<double>(to_cuts.size()), is.measured) << what;
    if (to_cuts.size() < 2) continue;
    std::sort(to_cuts.begin(), to_cuts.end());
    EXPECT_NEAR(to_cuts[0], to_cuts[1], 2e-6) << what << ": split issue of piece " << is.piece << " is no switch between two cuts";
    EXPECT_GE(to_cuts[0], fit - 2e-6) << what;
  }
  return found;
}

TEST(Offset, SquareShrinksByExactlyDelta) {
  const auto pieces = pieces_of(R"~(<rect x="10" y="10" width="40" height="30"/>)~");
  ASSERT_EQ(pieces.size(), 1u);
  const auto off = offsets_ok(pieces, 0.25);
  expect_valid(pieces, off, 0.25);
  ASSERT_EQ(off.cuts.size(), 1u);
  EXPECT_NEAR(off.cuts[0].area, 39.5 * 29.5, 1e-4);
  EXPECT_EQ(off.cuts[0].outer.size(), 4u);  // sharp corners kept
  const OffsetReport rep = validate_offsets(pieces, off.cuts, 0.25);
  EXPECT_LE(rep.max_fit_deviation, 2e-6);
  EXPECT_GT(rep.straight_samples, 3u);
}

// The mitered-offset area formula A - delta P + delta^2 sum tan(theta/2), exact while no edge
// vanishes, on convex polygons and a polygon with a reflex corner (negative theta).
TEST(Offset, AreaFollowsTheMiterFormula) {
  const char* shapes[] = {
      R"~(<polygon points="10,10 70,10 40,60"/>)~",
      R"~(<polygon points="20,10 60,15 75,45 50,70 15,55"/>)~",
      R"~(<path d="M10 10 H50 V30 H30 V50 H10 Z"/>)~",
      R"~(<polygon points="10,10 80,12 75,30 60,30 55,70 12,60"/>)~",
  };
  for (const char* sh : shapes) {
    const auto pieces = pieces_of(sh);
    ASSERT_EQ(pieces.size(), 1u) << sh;
    for (double fit : {0.05, 0.5, 2.0}) {
      const auto off = offsets_ok(pieces, fit, 1e9);
      expect_valid(pieces, off, fit, sh);
      ASSERT_EQ(off.cuts.size(), 1u);
      const auto& ring = pieces[0].outer;
      double perim = 0, corner = 0;
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const Point a = ring[(i + ring.size() - 1) % ring.size()], v = ring[i], b = ring[(i + 1) % ring.size()];
        perim += distance(v, b);
        corner += std::tan(std::atan2(cross(v - a, b - v), dot(v - a, b - v)) / 2);
      }
      EXPECT_NEAR(off.cuts[0].area, pieces[0].area - fit * perim + fit * fit * corner, 1e-4) << sh << " fit " << fit;
    }
  }
}

TEST(Offset, NarrowNeckSplitsInTwo) {
  // Two squares joined by a 0.15 mm neck: narrower than 2 delta = 0.2 mm.
  const auto pieces = pieces_of(R"~(<path d="M10 10 H30 V19.925 H40 V10 H60 V30 H40 V20.075 H30 V30 H10 Z"/>)~");
  ASSERT_EQ(pieces.size(), 1u);
  const auto off = offsets_ok(pieces, 0.1);
  expect_valid(pieces, off, 0.1);
  EXPECT_EQ(off.cuts.size(), 2u);
  EXPECT_EQ(count(off, "split"), 1u);
  EXPECT_EQ(expect_split_locations(pieces, off, 0.1, "neck"), 1u);
  // Located in the neck, on a side, halfway between the two cuts (which end at x = 29.9, 40.1).
  for (const auto& is : off.issues)
    if (is.kind == "split") {
      EXPECT_NEAR(is.at.x, 35, 1e-5);
      EXPECT_NEAR(std::abs(is.at.y - 20), 0.075, 1e-5);
    }
  // A thin strip vanishes.
  const auto thin = pieces_of(R"~(<rect x="10" y="10" width="40" height="0.15"/>)~");
  const auto gone = offsets_ok(thin, 0.1);
  EXPECT_TRUE(gone.cuts.empty());
  EXPECT_EQ(count(gone, "vanished"), 1u);
}

TEST(Offset, FitsAroundTheInradiusOfADiskAgreeWithTheAreaShortcut) {
  // A 256-gon of radius 10: inradius 10 cos(pi / 256) ~ 9.99925 < sqrt(area / pi) ~ 9.99975.
  // Below the inradius a small cut is left (through the map); between the two the map finds
  // nothing; above sqrt(area / pi) the piece vanishes without the map. Same issue either way.
  std::string d = "M";
  for (int i = 0; i < 256; ++i) {
    const double a = 2 * std::numbers::pi * i / 256;
    d += std::to_string(50 + 10 * std::cos(a)) + " " + std::to_string(50 + 10 * std::sin(a)) + (i == 0 ? " L" : " ");
  }
  const auto pieces = pieces_of("<path d=\"" + d + "Z\"/>");
  ASSERT_EQ(pieces.size(), 1u);
  const double inradius = 10 * std::cos(std::numbers::pi / 256), bound = std::sqrt(pieces[0].area / std::numbers::pi);
  ASSERT_LT(inradius + 1e-4, bound);
  const auto left = offsets_ok(pieces, inradius - 0.05);
  ASSERT_EQ(left.cuts.size(), 1u);
  EXPECT_EQ(count(left, "vanished"), 0u);
  for (double fit : {0.5 * (inradius + bound), bound + 1e-3, 1000.0}) {
    const auto gone = offsets_ok(pieces, fit);
    EXPECT_TRUE(gone.cuts.empty()) << fit;
    ASSERT_EQ(count(gone, "vanished"), 1u) << fit;
    for (const auto& is : gone.issues)
      if (is.kind == "vanished") {
        EXPECT_EQ(is.limit, 2 * fit);
      }
  }
}

TEST(Offset, NeedleSlitIsCappedAtTheMiterLimit) {
  // A square with a 0.02 mm wide slit cut into it, ending in a point at (30, 18): a reflex needle.
  const auto pieces = pieces_of(R"~(<path d="M10 10 H50 V50 H30.01 V18.5 L30 18 L29.99 18.5 V50 H10 Z"/>)~");
  ASSERT_EQ(pieces.size(), 1u);
  const double fit = 0.1, limit = 3;
  const auto off = offsets_ok(pieces, fit, limit);
  expect_valid(pieces, off, fit);
  ASSERT_EQ(off.cuts.size(), 1u);
  // One capped corner, the needle's tip, whose miter would lie 1 / sin(atan(0.01 / 0.5)) fits away
  // (as drawn: the grid moves the slit's sides by up to half a nanometre, the ratio by ~1e-4).
  EXPECT_EQ(expect_capped_corners(pieces, off, limit, "needle"), 1u);
  for (const auto& is : off.issues)
    if (is.kind == "miter-capped") {
      EXPECT_NEAR(is.at.x, 30, 1e-6);
      EXPECT_NEAR(is.at.y, 18, 1e-6);
      EXPECT_NEAR(is.measured, 1 / std::sin(std::atan(0.02)), 0.01);
    }
  // The cut's notch ends within limit x delta (plus a grid step) beyond the slit's end at y = 18.
  double lowest = 1e9;
  for (const Point& p : off.cuts[0].outer)
    if (p.x > 29 && p.x < 31) lowest = std::min(lowest, p.y);
  EXPECT_GE(lowest, 18 - limit * fit - 1e-5);
  EXPECT_LE(lowest, 18 - fit * 0.99);
}

TEST(Offset, HoleGrowingIntoTheOuterBoundary) {
  // A disc with an off-centre hole 0.15 mm from the outer boundary at one place.
  const auto pieces = pieces_of(R"~(<path fill-rule="evenodd" d="M10 50 A40 40 0 1 0 90 50 A40 40 0 1 0 10 50 Z M10.15 50 A25 25 0 1 0 60.15 50 A25 25 0 1 0 10.15 50 Z"/>)~");
  ASSERT_EQ(pieces.size(), 2u);  // the ring and the island disc
  const auto off = offsets_ok(pieces, 0.1);
  expect_valid(pieces, off, 0.1);
  // The ring's cut opens into a C: one cut and no hole.
  std::size_t ring_cuts = 0;
  for (const auto& c : off.cuts)
    if (c.holes.empty() && c.area > 2000) ++ring_cuts;
  EXPECT_EQ(ring_cuts, 1u);
}

TEST(Offset, RingOfPiecesAroundAHoleKeepsTwoDeltaApart) {
  const auto pieces = pieces_of(R"~(<rect x="10" y="10" width="60" height="60"/><rect x="30" y="30" width="20" height="20"/>
                                   <line x1="40" y1="10" x2="40" y2="30"/><line x1="40" y1="50" x2="40" y2="70"/>
                                   <line x1="10" y1="40" x2="30" y2="40"/><line x1="50" y1="40" x2="70" y2="40"/>)~");
  ASSERT_EQ(pieces.size(), 5u);
  std::vector<Piece> ring;
  for (const auto& p : pieces)
    if (p.area < 399) ring.push_back(p);  // all but the 20 x 20 centre
  ring.clear();
  for (const auto& p : pieces)
    if (std::abs(p.area - 400) > 1) ring.push_back(p);
  ASSERT_EQ(ring.size(), 4u);
  const auto off = offsets_ok(pieces, 0.2);
  expect_valid(pieces, off, 0.2);
  const auto rep = validate_offsets(pieces, off.cuts, 0.2);
  EXPECT_NEAR(rep.min_neighbour_gap, 0.4, 2e-6);
  EXPECT_GT(rep.neighbour_pairs, 0u);
}

TEST(Offset, PiecesSharingAReflexCornerKeepTheGapAtTheCorner) {
  // An L-shaped piece and the square filling its corner.
  const auto pieces = pieces_of(R"~(<path d="M10 10 H50 V30 H30 V50 H10 Z"/><path d="M30 30 H50 V50 H30 Z"/>)~");
  ASSERT_EQ(pieces.size(), 2u);
  const auto off = offsets_ok(pieces, 0.15);
  expect_valid(pieces, off, 0.15);
  const auto rep = validate_offsets(pieces, off.cuts, 0.15);
  EXPECT_NEAR(rep.min_neighbour_gap, 0.3, 2e-6);  // exactly 2 delta, also at the shared corner
}

TEST(Offset, TopologyIsIdempotentForTinyDelta) {
  const auto pieces = pieces_of(R"~(<circle cx="50" cy="50" r="40"/><circle cx="50" cy="50" r="20"/><path d="M 5 50 C 30 10 70 90 95 50"/>)~");
  ASSERT_GE(pieces.size(), 4u);
  const auto off = offsets_ok(pieces, 1e-4);
  expect_valid(pieces, off, 1e-4);
  ASSERT_EQ(off.cuts.size(), pieces.size());
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    EXPECT_EQ(off.cuts[i].piece, pieces[i].id);
    EXPECT_EQ(off.cuts[i].holes.size(), pieces[i].holes.size());
  }
}

TEST(Offset, ValidatorCatchesBrokenOffsets) {
  const auto pieces = pieces_of(R"~(<rect x="10" y="10" width="40" height="40"/><line x1="30" y1="10" x2="30" y2="50"/>)~");
  ASSERT_EQ(pieces.size(), 2u);
  const double fit = 0.2;
  const auto off = offsets_ok(pieces, fit);
  ASSERT_TRUE(validate_offsets(pieces, off.cuts, fit).ok());
  auto has = [](const OffsetReport& r, const std::string& kind) {
    for (const auto& i : r.issues)
      if (i.kind == kind) return true;
    return false;
  };
  // Offset by only half of delta: too close, and neighbours too near.
  const auto half = offsets_ok(pieces, fit / 2);
  const auto r1 = validate_offsets(pieces, half.cuts, fit);
  EXPECT_TRUE(has(r1, "too-close"));
  EXPECT_TRUE(has(r1, "neighbour-gap"));
  EXPECT_LT(r1.min_boundary_distance, fit / 2 + 1e-5);
  // A cut pushed across its piece's boundary into the neighbour.
  auto moved = off.cuts;
  for (auto& p : moved[0].outer) p.x += 1.0;
  const auto r2 = validate_offsets(pieces, moved, fit);
  EXPECT_TRUE(has(r2, "outside-piece") || has(r2, "overlap"));
  // A self-intersecting cut (two vertices swapped: a bow tie).
  auto bow = off.cuts;
  std::swap(bow[0].outer[0], bow[0].outer[1]);
  EXPECT_TRUE(has(validate_offsets(pieces, bow, fit), "self-intersection"));
}

// The validator's least distances (a cut to its own piece's boundary, two neighbouring cuts)
// against every pair of segments measured: the candidates it skips (by their boxes) must never
// have been the nearest.
TEST(Offset, ValidationMinimaAreThoseOfEveryPair) {
  auto seg_distance = [](Point a, Point b, Point c, Point d) {
    auto orient = [](Point p, Point q, Point r) { return cross(q - p, r - p); };
    const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
    if (((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0)) && o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0) return 0.0;
    return std::sqrt(std::min({squared_distance_to_segment(a, c, d), squared_distance_to_segment(b, c, d),
                               squared_distance_to_segment(c, a, b), squared_distance_to_segment(d, a, b)}));
  };
  auto for_segments = [](const std::vector<Point>& outer, const std::vector<std::vector<Point>>& holes, auto&& f) {
    auto ring = [&](const std::vector<Point>& r) {
      for (std::size_t i = 0; i < r.size(); ++i) f(r[i], r[(i + 1) % r.size()]);
    };
    ring(outer);
    for (const auto& h : holes) ring(h);
  };
  std::vector<std::pair<std::string, std::vector<Piece>>> inputs;
  add_random_designs(inputs, 91, 4, 4);
  for (const auto& [what, pieces] : inputs) {
    const auto off = offsets_ok(pieces, 0.2);
    // Also the cuts with every vertex moved by up to 0.06 mm, so that the distances vary and
    // the least one is one pair's, not every pair's.
    std::vector<Cut> jittered = off.cuts;
    test::CurveGen jit(5);
    for (Cut& c : jittered) {
      for (Point& p : c.outer) p = p + 0.0015 * (jit.pt(40) - Point{0, 0});
      for (auto& h : c.holes)
        for (Point& p : h) p = p + 0.0015 * (jit.pt(40) - Point{0, 0});
    }
    for (int variant = 0; variant < 3; ++variant) {  // as they are, as if offset by half the fit, jittered
      const double fit = variant == 1 ? 0.4 : 0.2;
      const std::vector<Cut>& cuts = variant == 2 ? jittered : off.cuts;
      const OffsetReport rep = validate_offsets(pieces, cuts, fit);
      double boundary = INFINITY, gap = INFINITY;
      for (const Cut& c : cuts) {
        const Piece* own = nullptr;
        for (const Piece& p : pieces)
          if (p.id == c.piece) own = &p;
        ASSERT_NE(own, nullptr);
        for_segments(c.outer, c.holes, [&](Point a, Point b) {
          for_segments(own->outer, own->holes, [&](Point p, Point q) { boundary = std::min(boundary, seg_distance(a, b, p, q)); });
          for (const Cut& o : cuts)
            if (o.piece != c.piece)
              for_segments(o.outer, o.holes, [&](Point p, Point q) { gap = std::min(gap, seg_distance(a, b, p, q)); });
        });
      }
      EXPECT_EQ(rep.min_boundary_distance, boundary) << what << " fit " << fit;
      // Pairs farther apart than twice the fit need not be candidates.
      if (gap <= 2 * fit) EXPECT_EQ(rep.min_neighbour_gap, gap) << what << " fit " << fit;
      else EXPECT_GE(rep.min_neighbour_gap, gap) << what << " fit " << fit;
    }
  }
}

// Offsets and their validation are the same on any number of threads (each piece, and each
// cut's validation, on its own, merged in order), for good offsets and for broken ones.
TEST(Offset, ResultDoesNotDependOnTheThreadCount) {
  std::vector<std::pair<std::string, std::vector<Piece>>> inputs;
  add_random_designs(inputs, 77, 4, 6);
  inputs.emplace_back("grid", pieces_of(R"~(<rect x="10" y="10" width="40" height="40"/><line x1="30" y1="10" x2="30" y2="50"/><line x1="10" y1="30" x2="50" y2="30"/>)~"));
  for (const auto& [what, pieces] : inputs) {
    OffsetOptions o;
    o.fit_mm = 0.2;
    o.threads = 1;
    const auto one = offset_pieces(pieces, o);
    ASSERT_TRUE(one) << what;
    for (unsigned threads : {2u, 7u}) {
      o.threads = threads;
      const auto many = offset_pieces(pieces, o);
      ASSERT_TRUE(many) << what;
      ASSERT_EQ(many->cuts.size(), one->cuts.size()) << what;
      for (std::size_t c = 0; c < one->cuts.size(); ++c) {
        EXPECT_EQ(many->cuts[c].piece, one->cuts[c].piece);
        EXPECT_EQ(many->cuts[c].outer, one->cuts[c].outer);
        EXPECT_EQ(many->cuts[c].holes, one->cuts[c].holes);
      }
      ASSERT_EQ(many->issues.size(), one->issues.size()) << what;
      for (std::size_t k = 0; k < one->issues.size(); ++k) EXPECT_EQ(many->issues[k].kind, one->issues[k].kind);
      // Validation of the good cuts and of cuts offset by half the fit (many issues).
      for (double fit : {0.2, 0.4}) {
        const OffsetReport a = validate_offsets(pieces, one->cuts, fit, 1), b = validate_offsets(pieces, one->cuts, fit, threads);
        EXPECT_EQ(a.min_boundary_distance, b.min_boundary_distance);
        EXPECT_EQ(a.min_neighbour_gap, b.min_neighbour_gap);
        EXPECT_EQ(a.neighbour_pairs, b.neighbour_pairs);
        EXPECT_EQ(a.max_fit_deviation, b.max_fit_deviation);
        ASSERT_EQ(a.issues.size(), b.issues.size()) << what << " fit " << fit;
        for (std::size_t k = 0; k < a.issues.size(); ++k) {
          EXPECT_EQ(a.issues[k].kind, b.issues[k].kind);
          EXPECT_EQ(a.issues[k].at, b.issues[k].at);
          EXPECT_EQ(a.issues[k].measured, b.issues[k].measured);
        }
        if (fit == 0.4) {
          EXPECT_FALSE(a.ok()) << what;
        }
      }
    }
  }
}

// The seed system's offset: every segment moved along its normal and neighbours re-intersected
// (miter at every corner), without any topology clean-up.
std::vector<Point> naive_offset(const std::vector<Point>& ring, double d) {
  const std::size_t n = ring.size();
  std::vector<Point> out;
  for (std::size_t i = 0; i < n; ++i) {
    const Point a = ring[(i + n - 1) % n], v = ring[i], b = ring[(i + 1) % n];
    const Vec2 d1 = (1 / distance(a, v)) * (v - a), d2 = (1 / distance(v, b)) * (b - v);
    const Vec2 n1{-d1.y, d1.x}, n2{-d2.y, d2.x};
    out.push_back(v + (d / (1 + dot(n1, n2))) * (n1 + n2));
  }
  return out;
}

// Edges of an offset ring running against the original edge they came from.
std::size_t inverted_edges(const std::vector<Point>& ring, const std::vector<Point>& off) {
  std::size_t c = 0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const std::size_t j = (i + 1) % ring.size();
    if (dot(off[j] - off[i], ring[j] - ring[i]) < 0) ++c;
  }
  return c;
}

// Pairs of non-adjacent edges of a ring that cross, touch or overlap.
std::size_t self_crossings(const std::vector<Point>& r) {
  std::size_t c = 0;
  const std::size_t n = r.size();
  auto o = [](Point p, Point q, Point s) { return cross(q - p, s - p); };
  auto on = [](Point p, Point q, Point s) {
    return std::min(p.x, q.x) <= s.x && s.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= s.y && s.y <= std::max(p.y, q.y);
  };
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      const Point a = r[i], b = r[(i + 1) % n], p = r[j], q = r[(j + 1) % n];
      const double o1 = o(a, b, p), o2 = o(a, b, q), o3 = o(p, q, a), o4 = o(p, q, b);
      const bool proper = ((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0));
      const bool touch = (o1 == 0 && on(a, b, p)) || (o2 == 0 && on(a, b, q)) || (o3 == 0 && on(p, q, a)) || (o4 == 0 && on(p, q, b));
      c += proper || touch;
    }
  return c;
}

TEST(Offset, NaiveMiterBreaksWhereKerfDoesNot) {
  const char* cases[] = {
      R"~(<path d="M10 10 H30 V19.925 H40 V10 H60 V30 H40 V20.075 H30 V30 H10 Z"/>)~",  // narrow neck
      R"~(<path d="M10 10 H50 V50 H30.01 V18.5 L30 18 L29.99 18.5 V50 H10 Z"/>)~",       // needle slit
      R"~(<path d="M10 50 C 40 49.8 60 49.8 90 50 C 60 50.2 40 50.2 10 50 Z"/>)~",       // lens thinner than 2 delta
  };
  for (const char* c : cases) {
    const auto pieces = pieces_of(c);
    ASSERT_EQ(pieces.size(), 1u) << c;
    const double fit = 0.25;
    const auto naive = naive_offset(pieces[0].outer, fit);
    const std::size_t broken = self_crossings(naive) + inverted_edges(pieces[0].outer, naive);
    std::cout << "  naive miter on " << c << ": " << broken << " crossing/inverted edges\n";
    EXPECT_GT(broken, 0u) << "naive miter unexpectedly fine on " << c;
    const auto off = offsets_ok(pieces, fit);
    expect_valid(pieces, off, fit, c);
  }
}

TEST(Offset, RejectsBadOptions) {
  OffsetOptions o;
  o.fit_mm = 0;
  EXPECT_FALSE(offset_pieces({}, o));
  o.fit_mm = 0.1;
  o.miter_limit = 1.0;
  EXPECT_FALSE(offset_pieces({}, o));
}

// The sanity bound on cut areas, in a form that holds always: every cut point is at least delta
// from its piece's boundary, so the cuts grown by delta (with an inscribed disk polygon, which
// grows less than the disk) stay inside the piece: area(cuts + disk) <= area(piece), up to the
// output grid. Where the delta-band does not overlap itself this is the Steiner-type bound
// area(cut) <= area(piece) - delta * perimeter(cut) - (corner terms). A negative control: cuts
// made at delta / 2 must break it.
TEST(OffsetCorpus, CutsGrownByTheFitStayInsideTheirPieces) {
  std::vector<std::pair<std::string, std::vector<Piece>>> inputs;
  const std::string dir = test::corpus_dir();
  if (!dir.empty()) {
    auto hex = fabricate(test::read_file(dir + "/lineart-jigsaw/jigsawR-hexagonal_puzzle.svg"));
    if (hex) inputs.emplace_back("hexagonal jigsaw", hex->pieces);
    std::size_t k = 0;
    for (const auto& f : test::files_under(dir + "/fabrication-boxespy", ".svg")) {
      if (k++ % 4) continue;
      auto r = fabricate(test::read_file(f));
      if (r && !r->pieces.empty()) inputs.emplace_back(f, r->pieces);
    }
  } else if (test::in_ci()) {
    FAIL() << "corpus missing";
  }
  add_random_designs(inputs, 91, 6, 5);
  auto perimeter = [](const Piece& p) {
    double per = 0;
    auto ring = [&](const std::vector<Point>& r) {
      for (std::size_t i = 0; i < r.size(); ++i) per += distance(r[i], r[(i + 1) % r.size()]);
    };
    ring(p.outer);
    for (const auto& h : p.holes) ring(h);
    return per;
  };
  // Largest excess of area(cuts made at `made` grown by `fit`) over the piece's area (plus the
  // grid allowance), per piece with cuts.
  auto excesses = [&](const std::vector<Piece>& ps, double made, double fit) {
    const auto off = offsets_ok(ps, made);
    std::map<std::uint32_t, std::vector<Region>> cuts;
    for (const Cut& c : off.cuts) cuts[c.piece].push_back({c.outer, c.holes, c.area});
    std::vector<double> out;
    std::size_t n = 0;
    for (const Piece& p : ps) {
      auto it = cuts.find(p.id);
      if (it == cuts.end() || n++ >= 60) continue;  // at most 60 pieces a drawing keep it quick
      auto grown = dilate(it->second, fit, 0.02 * fit, DiskBound::Inside);
      EXPECT_TRUE(grown);
      if (!grown) continue;
      double area = 0;
      for (const Region& g : *grown) area += g.area;
      out.push_back(area - (p.area + 2 * kGridQuantumMm * perimeter(p)));
    }
    return out;
  };
  std::size_t checked = 0, caught = 0, controls = 0;
  for (double fit : {0.05, 0.1, 0.25})
    for (const auto& [name, ps] : inputs) {
      for (double e : excesses(ps, fit, fit)) {
        EXPECT_LE(e, 1e-9) << name << " fit " << fit;
        ++checked;
      }
      if (fit != 0.1) continue;
      for (double e : excesses(ps, 0.5 * fit, fit)) {  // too little offset: must be caught
        caught += e > 0;
        ++controls;
      }
    }
  std::cout << "  grown cuts: " << checked << " inside their pieces; " << caught << " of " << controls
            << " cuts made at half the fit caught\n";
  EXPECT_GT(checked, 300u);
  EXPECT_GT(controls, 100u);
  EXPECT_EQ(caught, controls);
}

// Corpus drawings and seeded random pieces, for delta in {0.05, 0.1, 0.25} mm.
TEST(OffsetCorpus, ValidationPassesOnCorpusAndRandomPieces) {
  std::vector<std::pair<std::string, std::vector<Piece>>> inputs;
  const std::string dir = test::corpus_dir();
  if (!dir.empty()) {
    std::size_t k = 0;
    for (const std::string set : {"/lineart-stroke-icons/feather", "/lineart-kanjivg", "/lineart-openmoji-black", "/fabrication-boxespy", "/filled-game-icons"})
      for (const auto& f : test::files_under(dir + set, ".svg")) {
        if (k++ % 3) continue;  // every third file keeps the run short
        auto r = fabricate(test::read_file(f));
        if (r && !r->pieces.empty()) inputs.emplace_back(f, r->pieces);
      }
    auto hex = fabricate(test::read_file(dir + "/lineart-jigsaw/jigsawR-hexagonal_puzzle.svg"));
    if (hex) inputs.emplace_back("hexagonal jigsaw", hex->pieces);
  } else if (test::in_ci()) {
    FAIL() << "corpus missing";
  }
  add_random_designs(inputs, 55, 20, 6);
  std::size_t pieces = 0, cuts = 0, vanished = 0, split = 0, capped = 0, checked = 0, bounded = 0;
  for (double fit : {0.05, 0.1, 0.25}) {
    for (const auto& [name, ps] : inputs) {
      const auto off = offsets_ok(ps, fit);
      capped += expect_capped_corners(ps, off, 4, name);
      expect_split_locations(ps, off, fit, name);
      const auto rep = validate_offsets(ps, off.cuts, fit);
      for (std::size_t i = 0; i < rep.issues.size() && i < 3; ++i)
        ADD_FAILURE() << name << " fit " << fit << ": " << rep.issues[i].kind << " piece " << rep.issues[i].piece << " measured "
                      << rep.issues[i].measured << " limit " << rep.issues[i].limit;
      pieces += ps.size();
      cuts += off.cuts.size();
      vanished += count(off, "vanished");
      split += count(off, "split");
      checked += rep.straight_samples;
      // Cut area never exceeds the piece's area. (The delta-band bound A - delta P + corner
      // terms is exact only while no edge vanishes, and not an upper bound after: a vanishing
      // edge leaves a reversed loop that the winding rule drops. AreaFollowsTheMiterFormula
      // checks it where it holds.)
      std::map<std::uint32_t, double> cut_area;
      for (const auto& c : off.cuts) cut_area[c.piece] += c.area;
      for (const auto& p : ps) {
        EXPECT_LE(cut_area[p.id], p.area) << name;
        ++bounded;
      }
    }
  }
  std::cout << "  offsets: " << inputs.size() << " drawings x 3 fits, " << pieces << " pieces -> " << cuts << " cuts (" << vanished
            << " vanished, " << split << " split, " << capped << " capped corners), " << checked << " straight-stretch samples at exactly delta\n";
  EXPECT_GT(pieces, 1000u);
  EXPECT_GT(checked, 1000u);
  EXPECT_GT(bounded, 50u);
  EXPECT_GT(capped, 10u);
}

}  // namespace
}  // namespace kerf
