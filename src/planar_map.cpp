// SPDX-License-Identifier: GPL-3.0-or-later
// Planar map by iterated snap rounding on a power-of-two grid with exact integer predicates,
// then a half-edge structure traced from the snapped fragments. docs/planar_map.md.

#include <kerf/planar_map.h>

#include "box_grid.h"
#include "exact.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <span>
#include <utility>
#include <string>

namespace kerf {

using detail::BoxGrid;
using detail::CellGrid;
using detail::i128;
using detail::IBox;
using detail::IPoint;
using detail::LargeVector;

namespace {

// A piece of a polyline chord between two grid points, with curve parameters at its ends.
struct Frag {
  IPoint a, b;
  std::uint32_t curve;
  double ta, tb;
  std::uint32_t chord = 0;  // the (deduplicated) input chord it came from
  bool connector = false;
};

// Grid points to their index in a sorted vector of distinct points (open addressing).
class PointIndex {
 public:
  explicit PointIndex(const LargeVector<IPoint>& pts) : pts_(pts) {
    std::size_t cap = 64;
    while (cap < 2 * pts.size()) cap *= 2;
    slot_.assign(cap, 0);
    mask_ = cap - 1;
    for (std::uint32_t i = 0; i < pts.size(); ++i) {
      std::size_t h = std::hash<IPoint>{}(pts[i]) & mask_;
      while (slot_[h] != 0) h = (h + 1) & mask_;
      slot_[h] = i + 1;
    }
  }
  // Precondition: p is one of the points.
  std::uint32_t operator()(IPoint p) const {
    for (std::size_t h = std::hash<IPoint>{}(p) & mask_;; h = (h + 1) & mask_)
      if (pts_[slot_[h] - 1] == p) return slot_[h] - 1;
  }

 private:
  const LargeVector<IPoint>& pts_;
  LargeVector<std::uint32_t> slot_;
  std::size_t mask_ = 0;
};

// Cell size for a set of segments: twice the mean extent, so a segment touches few cells.
template <class GetSeg>
std::int64_t pick_cell(std::size_t n, GetSeg&& seg) {
  if (n == 0) return 1;
  double sum = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto [a, b] = seg(i);
    sum += static_cast<double>(std::max(std::abs(b.x - a.x), std::abs(b.y - a.y)));
  }
  return std::max<std::int64_t>(16, static_cast<std::int64_t>(2 * sum / static_cast<double>(n)));
}

// The median extent of a set of segments (or boxes given by their corners), 0 for none: what
// sizes the cells of a grid whose coarser levels take the large boxes, where a mean that a few
// long segments dominate would make the cells hold whole crowds of small ones.
template <class GetSeg>
std::int64_t median_extent(std::size_t n, GetSeg&& seg) {
  if (n == 0) return 0;
  LargeVector<std::int64_t> extent(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto [a, b] = seg(i);
    extent[i] = std::max(std::abs(b.x - a.x), std::abs(b.y - a.y));
  }
  std::nth_element(extent.begin(), extent.begin() + static_cast<std::ptrdiff_t>(n / 2), extent.end());
  return extent[n / 2];
}

// Chords split into monotone chains: maximal runs of consecutive chords (in input order), each
// starting where the previous one ends, that never turn back in x or in y. Within a chain no
// two chords cross, and no chord meets the pixel of a chain vertex other than its own two end
// points (the chain moves away from it by at least one grid step in some coordinate), so pairs
// are only sought between chains. The box of a run of a chain is the box of its two ends; runs
// are bisected to find chord pairs (as in GEOS's monotone chains), starting from the pairs of
// overlapping pieces (runs of bounded extent) that the broad phase finds. Boxes are grown by one grid
// step: a chord meets a pixel only within half a step of its box.
class Chains {
 public:
  explicit Chains(const LargeVector<Frag>& chords) : a_(chords.size()), b_(chords.size()), chain_of_(chords.size()) {
    int sx = 0, sy = 0;
    for (std::uint32_t i = 0; i < chords.size(); ++i) {
      const Frag& c = chords[i];
      a_[i] = c.a;
      b_[i] = c.b;
      const int dx = (c.b.x > c.a.x) - (c.b.x < c.a.x), dy = (c.b.y > c.a.y) - (c.b.y < c.a.y);
      const bool extends = i > 0 && chords[i - 1].b == c.a && (dx == 0 || sx == 0 || dx == sx) && (dy == 0 || sy == 0 || dy == sy);
      if (!extends) start_.push_back(i), sx = 0, sy = 0;
      if (dx != 0) sx = dx;
      if (dy != 0) sy = dy;
      chain_of_[i] = static_cast<std::uint32_t>(start_.size() - 1);
    }
    start_.push_back(static_cast<std::uint32_t>(chords.size()));
    // The broad phase works on pieces of chains no wider or taller than twice the median
    // chain: a long slanted chain's box is mostly empty, and overlaps the boxes of many chains
    // it never comes near (200 k segments of synthetic art: 268 k chain pairs, of which 30 k
    // hold a chord pair). Pieces of one chain are not paired with each other.
    const std::size_t chains = start_.size() - 1;
    auto chain_ends = [&](std::uint32_t k) { return std::pair{a_[start_[k]], b_[start_[k + 1] - 1]}; };
    const std::int64_t limit = std::max<std::int64_t>(16, 2 * median_extent(chains, chain_ends));
    for (std::uint32_t k = 0; k < chains; ++k) {
      piece_.push_back(start_[k]), piece_chain_.push_back(k);
      for (std::uint32_t i = start_[k] + 1; i < start_[k + 1]; ++i) {
        const IPoint p = a_[piece_.back()], q = b_[i];
        if (std::max(std::abs(q.x - p.x), std::abs(q.y - p.y)) > limit) piece_.push_back(i), piece_chain_.push_back(k);
      }
    }
    piece_.push_back(static_cast<std::uint32_t>(chords.size()));
    const std::size_t n = piece_.size() - 1;
    split_ = n > chains;
    auto ends = [&](std::uint32_t k) { return std::pair{a_[piece_[k]], b_[piece_end(k) - 1]}; };  // a run's box is its ends'
    grid_.emplace(n, pick_cell(n, ends), 1, ends);
  }

  IBox grown(std::uint32_t chord) const { return run_box(chord, chord + 1); }

  // The chain-box pairs the enumeration below tests (BoxGrid::cell_pair_tests), up to cap.
  std::uint64_t pair_tests(std::uint64_t cap) const { return grid_ ? grid_->cell_pair_tests(cap) : 0; }
  // f(i, j), i < j, once for every two chords of different chains whose grown boxes overlap.
  template <class F>
  void pairs(F&& f) const {
    if (!grid_) return;
    grid_->pairs([&](std::uint32_t k, std::uint32_t l) {
      if (!split_ || piece_chain_[k] != piece_chain_[l]) bisect(piece_[k], piece_end(k), piece_[l], piece_end(l), f);
    });
  }
  // f(i) for every chord whose grown box overlaps q (a chord may be reported more than once).
  template <class F>
  void overlapping(const IBox& q, F&& f) const {
    grid_->overlapping(q, [&](std::uint32_t k) { descend(piece_[k], piece_end(k), q, f); });
  }
  // f(j) for every other chord of i's chain whose grown box overlaps i's: they are consecutive
  // around i (the chain moves monotonically away).
  template <class F>
  void chain_neighbours(std::uint32_t i, F&& f) const {
    const std::uint32_t k = chain_of_[i];
    const IBox g = grown(i);
    for (std::uint32_t j = i + 1; j < start_[k + 1] && grown(j).overlaps(g); ++j) f(j);
    for (std::uint32_t j = i; j > start_[k] && grown(j - 1).overlaps(g); --j) f(j - 1);
  }

 private:
  std::uint32_t piece_end(std::uint32_t k) const { return piece_[k + 1]; }
  IBox run_box(std::uint32_t s, std::uint32_t e) const {  // chords [s, e) of one chain, grown
    return IBox::around(a_[s], b_[e - 1], 1);
  }
  template <class F>
  void bisect(std::uint32_t s0, std::uint32_t e0, std::uint32_t s1, std::uint32_t e1, F& f) const {
    if (!run_box(s0, e0).overlaps(run_box(s1, e1))) return;
    if (e0 - s0 <= 4 && e1 - s1 <= 4) {  // short runs: every chord pair directly
      for (std::uint32_t i = s0; i < e0; ++i) {
        const IBox bi = run_box(i, i + 1);
        for (std::uint32_t j = s1; j < e1; ++j)
          if (bi.overlaps(run_box(j, j + 1))) f(std::min(i, j), std::max(i, j));
      }
    } else if (e0 - s0 >= e1 - s1) {
      const std::uint32_t m = s0 + (e0 - s0) / 2;
      bisect(s0, m, s1, e1, f);
      bisect(m, e0, s1, e1, f);
    } else {
      const std::uint32_t m = s1 + (e1 - s1) / 2;
      bisect(s0, e0, s1, m, f);
      bisect(s0, e0, m, e1, f);
    }
  }
  template <class F>
  void descend(std::uint32_t s, std::uint32_t e, const IBox& q, F& f) const {
    if (!run_box(s, e).overlaps(q)) return;
    if (e - s == 1) return f(s);
    const std::uint32_t m = s + (e - s) / 2;
    descend(s, m, q, f);
    descend(m, e, q, f);
  }

  LargeVector<IPoint> a_, b_;         // chord end points, compact
  LargeVector<std::uint32_t> start_;  // chain k is chords [start_[k], start_[k + 1])
  LargeVector<std::uint32_t> chain_of_;
  LargeVector<std::uint32_t> piece_, piece_chain_;  // piece k: chords [piece_[k], piece_end(k)) of chain piece_chain_[k]
  bool split_ = false;  // some chain has several pieces
  std::optional<BoxGrid> grid_;
};

// Hot pixels met by a segment. The pixels given are indexed by the cells their squares overlap.
// With `chains`, chord end points are hot too and are found through the chains (cheap to set up
// when few chords need queries); without, the pixels given must include them.
class HotIndex {
 public:
  HotIndex(const Chains* chains, const LargeVector<Frag>& chords, const LargeVector<IPoint>& extra, std::int64_t cell)
      : chains_(chains), chords_(chords), extra_(extra), stamp_(extra.size(), 0) {
    // A pixel's square (side 2) lies in one cell of side >= 16 mostly: ~1.3 entries per pixel.
    // The cells are sized for a few pixels each, so fewer cells than pixels are occupied.
    levels_.push_back({CellGrid(cell), CellGrid(cell), {}});
    CellGrid& top = levels_[0].grid;
    top.reserve(extra.size() + extra.size() / 2, extra.size() / 4);
    // Added last to first: a cell lists its items newest first, so each cell gives its pixels in
    // point order (as sort_along mostly finds them).
    for (auto i = static_cast<std::uint32_t>(extra.size()); i-- > 0;) top.add(i, extra[i].x - 1, extra[i].y - 1, extra[i].x + 1, extra[i].y + 1);
    // Cells are sized as if the pixels spread evenly; where they crowd (many lines crossing near
    // one point: a million crossing pixels within a micrometre), a cell holding more than kDense
    // is split into cells an eighth the side, recursively, and a query descends into them, so no
    // query scans a crowd it only passes near.
    for (std::size_t lv = 0; levels_[lv].grid.shift() > 4; ++lv) {
      LargeVector<std::pair<std::uint64_t, std::uint32_t>> crowded;  // (cell key, first entry)
      levels_[lv].grid.cells_above(kDense, [&](std::uint64_t key, std::uint32_t head) { crowded.emplace_back(key, head); });
      if (crowded.empty()) break;
      const int parent_shift = levels_[lv].grid.shift();
      const int child_shift = std::max(4, parent_shift - 3);
      levels_.push_back({CellGrid::with_shift(child_shift), CellGrid::with_shift(child_shift), {}});  // cells and split cells alike
      Level &parent = levels_[lv], &child = levels_[lv + 1];
      parent.split.reserve(crowded.size(), crowded.size());
      child.grid.reserve(2 * extra.size() / 8 + 64, extra.size() / 16 + 64);
      const std::int64_t side = parent.grid.cell_size();
      for (const auto& [key, head] : crowded) {
        // The cell's coordinates, from a pixel its list holds (the key keeps 32 bits of each:
        // lists of far cells may share a key, and only the cell found here is split; the other
        // keeps its list).
        const IPoint p = extra[parent.grid.entry_item(head)];
        std::int64_t cx = 0, cy = 0;
        for (std::int64_t x : {p.x - 1, p.x + 1})
          for (std::int64_t y : {p.y - 1, p.y + 1}) {
            const std::int64_t gx = parent.grid.cell_of(x), gy = parent.grid.cell_of(y);
            if (CellGrid::key(gx, gy) == key) cx = gx, cy = gy;
          }
        parent.split.add(static_cast<std::uint32_t>(parent.split_cells.size()), cx * side, cy * side, cx * side, cy * side);  // the same cells
        parent.split_cells.push_back({cx, cy});
        const IBox box{cx * side, cy * side, cx * side + side - 1, cy * side + side - 1};
        // (The parent's list is in point order, so the finer cells list their pixels in reverse:
        // sort_along then sorts instead of checking; the answers are the same.)
        for (std::uint32_t e = head; e != 0; e = parent.grid.next_entry(e)) {
          const std::uint32_t i = parent.grid.entry_item(e);
          const IBox sq{std::max(extra[i].x - 1, box.x0), std::max(extra[i].y - 1, box.y0), std::min(extra[i].x + 1, box.x1), std::min(extra[i].y + 1, box.y1)};
          if (sq.x0 <= sq.x1 && sq.y0 <= sq.y1) child.grid.add(i, sq.x0, sq.y0, sq.x1, sq.y1);
        }
      }
    }
  }

  // Hot pixels met by segment ab (including those of a and b), sorted along a -> b. For the
  // extra pixels the cells visited are those along the segment (per column of cells, the rows
  // its y-range spans there, padded by a pixel), not its whole box: long diagonal chords over a
  // fine grid stay linear. An end point's pixel can only meet ab if the chord's grown box meets
  // ab's box.
  void along(IPoint a, IPoint b, LargeVector<IPoint>& out) {
    out.clear();
    const IBox box = IBox::around(a, b, 1);  // cheap rejection before the exact test
    visit(a, b, 0, [&](IPoint p) {
      if (box.contains(p) && detail::segment_meets_pixel(a, b, p)) out.push_back(p);
    });
    sort_along(a, b, out);
  }
  // As along(), and in `close` (appended, unsorted, possibly repeated) every other hot pixel in
  // ab's box grown by kTube within L-infinity distance kTube of ab's line (|orient| <= kTube
  // times the L1 length of b - a). With `out`, a superset of the pixels within L-infinity
  // distance kTube of ab, hence of those any segment whose end points are within kTube - 1 of ab
  // can meet (that set is convex, and a segment meets a pixel only within half a step of it).
  static constexpr std::int64_t kTube = 3;
  void along_and_close(IPoint a, IPoint b, LargeVector<IPoint>& out, LargeVector<IPoint>& close) {
    out.clear();
    const IBox box = IBox::around(a, b, kTube), pixel_box = IBox::around(a, b, 1);
    const i128 tube = static_cast<i128>(kTube) * (std::abs(b.x - a.x) + std::abs(b.y - a.y));
    visit(a, b, kTube - 1, [&](IPoint p) {
      if (!box.contains(p)) return;
      const i128 o = detail::orient(a, b, p);
      if (o > tube || -o > tube) return;
      if (pixel_box.contains(p) && detail::segment_meets_pixel(a, b, p)) out.push_back(p);
      else close.push_back(p);
    });
    sort_along(a, b, out);
  }
  // Sorts close pixels by their projection on the chord cd (then by point) and drops repeats.
  static void sort_by_projection(IPoint c, IPoint d, std::span<IPoint> close, std::size_t& size) {
    std::sort(close.begin(), close.end(), [&](IPoint p, IPoint q) {
      const i128 dp = detail::dot(c, d, p), dq = detail::dot(c, d, q);
      return dp < dq || (dp == dq && p < q);
    });
    size = static_cast<std::size_t>(std::unique(close.begin(), close.end()) - close.begin());
  }
  // The pixels of `close` (sorted by projection on the chord cd) that segment ab, lying along
  // the chord, can meet: a pixel met lies within half a step (L-infinity) of a point of ab, so
  // its projection on d - c (unnormalised) is within (|dx| + |dy|) / 2 of that point's, which
  // lies between the projections of a and b.
  static std::span<const IPoint> projection_range(IPoint c, IPoint d, std::span<const IPoint> close, IPoint a, IPoint b) {
    const i128 pa = detail::dot(c, d, a), pb = detail::dot(c, d, b);
    const i128 slack = std::abs(d.x - c.x) + std::abs(d.y - c.y);
    const i128 lo = std::min(pa, pb) - slack, hi = std::max(pa, pb) + slack;
    auto first = std::partition_point(close.begin(), close.end(), [&](IPoint p) { return detail::dot(c, d, p) < lo; });
    auto last = std::partition_point(first, close.end(), [&](IPoint p) { return detail::dot(c, d, p) <= hi; });
    return {first, last};
  }
  // Hot pixels met by ab among `close` (which holds all the pixels ab can meet).
  static void along_among(IPoint a, IPoint b, std::span<const IPoint> close, LargeVector<IPoint>& out) {
    out.clear();
    const IBox box = IBox::around(a, b, 1);
    for (const IPoint& p : close)
      if (box.contains(p) && detail::segment_meets_pixel(a, b, p)) out.push_back(p);
    sort_along(a, b, out);
  }

 private:
  static void sort_along(IPoint a, IPoint b, LargeVector<IPoint>& out) {
    const auto before = [&](IPoint p, IPoint q) {
      const i128 dp = detail::dot(a, b, p), dq = detail::dot(a, b, q);
      return dp < dq || (dp == dq && p < q);
    };
    // The cells are walked along the segment and hold their pixels in point order, so the
    // pixels mostly come in order already, or in reverse (a segment running to lower x).
    if (!std::is_sorted(out.begin(), out.end(), before)) {
      if (std::is_sorted(out.rbegin(), out.rend(), before)) std::reverse(out.begin(), out.end());
      else std::sort(out.begin(), out.end(), before);
    }
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }
  // f(p) for (at least) every hot pixel p within L-infinity distance grow + 1 of ab; pixels
  // through the chains may repeat.
  template <class F>
  void visit(IPoint a, IPoint b, std::int64_t grow, F&& f) {
    if (chains_) chains_->overlapping(IBox::around(a, b, grow), [&](std::uint32_t i) {
      f(chords_[i].a);
      f(chords_[i].b);
    });
    if (!extra_.empty()) walk_extra(a, b, grow, f);
  }
  // Extra pixels are registered in the cells their squares [p - 1, p + 1]^2 overlap, so visiting
  // the cells that meet the segment grown by `grow` finds every pixel within grow + 1 of it; in a
  // split cell, the finer cells within it that meet the grown segment hold those pixels.
  template <class F>
  void walk_extra(IPoint a, IPoint b, std::int64_t grow, F& f) {
    ++query_;
    IPoint l = a, r = b;
    if (r.x < l.x) std::swap(l, r);
    walk_level(0, l, r, grow, IBox{INT64_MIN / 4, INT64_MIN / 4, INT64_MAX / 4, INT64_MAX / 4}, f);
  }
  // The cells of level lv within `region` that meet segment lr (l.x <= r.x) grown by `grow`.
  template <class F>
  void walk_level(std::size_t lv, IPoint l, IPoint r, std::int64_t grow, const IBox& region, F& f) {
    const Level& level = levels_[lv];
    const CellGrid& grid = level.grid;
    const bool deeper = lv + 1 < levels_.size();
    auto visit_cell = [&](std::int64_t cx, std::int64_t cy) {
      if (deeper) {
        bool split = false;
        level.split.items(CellGrid::key(cx, cy), [&](std::uint32_t k) { split |= level.split_cells[k] == IPoint{cx, cy}; });
        if (split) {
          const std::int64_t side = grid.cell_size();
          return walk_level(lv + 1, l, r, grow, IBox{cx * side, cy * side, cx * side + side - 1, cy * side + side - 1}, f);
        }
      }
      grid.items(CellGrid::key(cx, cy), [&](std::uint32_t i) {
        if (stamp_[i] == query_) return;
        stamp_[i] = query_;
        f(extra_[i]);
      });
    };
    const std::int64_t c0 = std::max(grid.cell_of(l.x - 1 - grow), grid.cell_of(region.x0)), c1 = std::min(grid.cell_of(r.x + 1 + grow), grid.cell_of(region.x1));
    const std::int64_t rlo = grid.cell_of(region.y0), rhi = grid.cell_of(region.y1);
    const double dx = static_cast<double>(r.x - l.x), dy = static_cast<double>(r.y - l.y);
    const double cell = static_cast<double>(grid.cell_size()), g = static_cast<double>(grow);
    for (std::int64_t cx = c0; cx <= c1; ++cx) {
      double y0 = static_cast<double>(l.y), y1 = static_cast<double>(r.y);
      if (dx > 0) {
        const double xl = std::max(static_cast<double>(cx) * cell - g, static_cast<double>(l.x));
        const double xr = std::min(static_cast<double>(cx + 1) * cell + g, static_cast<double>(r.x));
        y0 = static_cast<double>(l.y) + dy * std::clamp((xl - static_cast<double>(l.x)) / dx, 0.0, 1.0);
        y1 = static_cast<double>(l.y) + dy * std::clamp((xr - static_cast<double>(l.x)) / dx, 0.0, 1.0);
      }
      if (y1 < y0) std::swap(y0, y1);
      const std::int64_t r0 = std::max(rlo, grid.cell_of(static_cast<std::int64_t>(std::floor(y0)) - 2 - grow));
      const std::int64_t r1 = std::min(rhi, grid.cell_of(static_cast<std::int64_t>(std::ceil(y1)) + 2 + grow));
      for (std::int64_t cy = r0; cy <= r1; ++cy) visit_cell(cx, cy);
    }
  }

  static constexpr std::size_t kDense = 64;  // pixels in a cell beyond which it is split
  struct Level {
    CellGrid grid;   // the pixels of this level's cells
    CellGrid split;                 // cells of `grid` whose pixels are in the next level instead:
    LargeVector<IPoint> split_cells;  // their coordinates, by the index `split` holds
  };
  const Chains* chains_;
  const LargeVector<Frag>& chords_;
  LargeVector<Level> levels_;
  const LargeVector<IPoint>& extra_;
  LargeVector<std::uint32_t> stamp_;
  std::uint32_t query_ = 0;
};

// The hot pixels each fragment meets, by directed grid segment, within one round of snap rounding
// (whose hot pixels are fixed): the answer is a function of the segment alone, and chords lying
// along one another (near-collinear strokes, duplicated outlines a pixel apart) are rerouted
// through the same pixels into the same fragments, so each distinct fragment is queried once.
// A slot is 8 bytes (a tag from the hash and a reference): a final fragment's segment is read
// from the round's fragment list, where it is put as soon as it is answered, so the memo adds
// 16-32 bytes per distinct fragment to the 64 its first copy takes anyway.
class FragmentMemo {
 public:
  static constexpr std::uint32_t kFinal = UINT32_MAX;  ///< meets only its own two end pixels
  explicit FragmentMemo(const LargeVector<Frag>& frags) : frags_(frags) {}
  // ab's answer (kFinal, or an id for pixels()), if stored.
  std::optional<std::uint32_t> find(IPoint a, IPoint b) const {
    if (slots_.empty()) return std::nullopt;
    const std::size_t h = hash(a, b);
    const auto tag = static_cast<std::uint32_t>(h >> 32);
    for (std::size_t k = h & mask_;; k = (k + 1) & mask_) {
      const Slot& s = slots_[k];
      if (s.ref == kEmpty) return std::nullopt;
      if (s.tag != tag) continue;
      if (s.ref & kOpen) {
        const Open& o = open_[s.ref & ~kOpen];
        if (o.a == a && o.b == b) return s.ref & ~kOpen;
      } else if (frags_[s.ref].a == a && frags_[s.ref].b == b) {
        return kFinal;
      }
    }
  }
  // Stores ab's answer, the pixels it meets sorted along a -> b (its own two included), and
  // returns it as find() will. A final ab must be the next fragment put on the list.
  std::uint32_t add(IPoint a, IPoint b, const LargeVector<IPoint>& met) {
    if (2 * (size_ + 1) > slots_.size()) grow();
    std::uint32_t ref = static_cast<std::uint32_t>(frags_.size()), answer = kFinal;
    if (met.size() > 2) {
      answer = static_cast<std::uint32_t>(open_.size());
      ref = answer | kOpen;
      open_.push_back({a, b, static_cast<std::uint32_t>(pixels_.size()), static_cast<std::uint32_t>(met.size())});
      pixels_.insert(pixels_.end(), met.begin(), met.end());
    }
    const std::size_t h = hash(a, b);
    place(static_cast<std::uint32_t>(h >> 32), h, ref);
    ++size_;
    return answer;
  }
  std::span<const IPoint> pixels(std::uint32_t answer) const {
    const Open& o = open_[answer];
    return {pixels_.data() + o.begin, o.count};
  }
  // f(fragment) for the first copy of every distinct final fragment.
  template <class F>
  void for_each_final(F&& f) const {
    for (const Slot& s : slots_)
      if (s.ref != kEmpty && !(s.ref & kOpen)) f(frags_[s.ref]);
  }
  std::size_t finals() const { return size_ - open_.size(); }
  void clear() {
    slots_.clear();
    open_.clear();
    pixels_.clear();
    size_ = 0;
    mask_ = 0;
  }

 private:
  static constexpr std::uint32_t kEmpty = UINT32_MAX, kOpen = 0x80000000u;  // fragment lists stay below 2^31 (the work limit)
  struct Slot {
    std::uint32_t tag = 0, ref = kEmpty;  // ref: index in the fragment list, or kOpen | index in open_
  };
  struct Open {  // a fragment that meets further pixels
    IPoint a, b;
    std::uint32_t begin, count;  // its pixels in pixels_
  };
  static std::size_t hash(IPoint a, IPoint b) {
    const std::hash<IPoint> h;
    const std::uint64_t x = h(a) * 0x9E3779B97F4A7C15ull ^ h(b);
    return static_cast<std::size_t>(x ^ (x >> 31));
  }
  void place(std::uint32_t tag, std::size_t h, std::uint32_t ref) {
    std::size_t k = h & mask_;
    while (slots_[k].ref != kEmpty) k = (k + 1) & mask_;
    slots_[k] = {tag, ref};
  }
  void grow() {
    LargeVector<Slot> old(std::max<std::size_t>(64, 2 * slots_.size()));
    old.swap(slots_);
    mask_ = slots_.size() - 1;
    for (const Slot& s : old) {
      if (s.ref == kEmpty) continue;
      const IPoint a = s.ref & kOpen ? open_[s.ref & ~kOpen].a : frags_[s.ref].a, b = s.ref & kOpen ? open_[s.ref & ~kOpen].b : frags_[s.ref].b;
      place(s.tag, hash(a, b), s.ref);
    }
  }
  const LargeVector<Frag>& frags_;
  LargeVector<Slot> slots_;
  LargeVector<Open> open_;
  LargeVector<IPoint> pixels_;
  std::size_t size_ = 0, mask_ = 0;
};

// Calls f(i, j) once for every pair of segments whose bounding boxes overlap (i < j).
// Small sets are swept along x instead (sorted by left side; no grid to set up).
template <class GetSeg, class F>
void for_overlapping_pairs(std::size_t n, GetSeg&& seg, F&& f) {
  // Cells of twice the median fragment: thousands of tiny fragments in one spot (many lines
  // crossing near one point) must not share a cell that a few long ones sized.
  if (n > 2048) return BoxGrid(n, std::max<std::int64_t>(16, 2 * median_extent(n, seg)), 0, seg).pairs(f);
  struct Item {
    IBox box;
    std::uint32_t i;
  };
  LargeVector<Item> items(n);  // sorted by value, so the sweep reads memory in order
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto [a, b] = seg(i);
    items[i] = {IBox::around(a, b), i};
  }
  const auto by_left = [](const Item& x, const Item& y) { return x.box.x0 < y.box.x0 || (x.box.x0 == y.box.x0 && x.i < y.i); };
  if (!std::is_sorted(items.begin(), items.end(), by_left)) std::sort(items.begin(), items.end(), by_left);
  for (std::size_t p = 0; p < n; ++p) {
    const IBox& u = items[p].box;
    for (std::size_t q = p + 1; q < n && items[q].box.x0 <= u.x1; ++q) {
      if (u.overlaps(items[q].box)) f(std::min(items[p].i, items[q].i), std::max(items[p].i, items[q].i));
    }
  }
}

// Stable LSD radix sort of v by key(element) (an unsigned integer below 2^bits), 11 bits a pass:
// every pass's counts from one read, and passes whose digit is the same for all keys skipped.
template <class T, class Key>
void radix_sort(LargeVector<T>& v, LargeVector<T>& tmp, int bits, Key&& key) {
  constexpr int kDigit = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kDigit;
  if (v.empty() || bits <= 0) return;
  const int passes = (bits + kDigit - 1) / kDigit;
  LargeVector<std::uint32_t> count(kBuckets * static_cast<std::size_t>(passes), 0);
  for (const T& x : v) {
    const std::uint64_t k = key(x);
    for (int p = 0; p < passes; ++p) ++count[kBuckets * p + ((k >> (kDigit * p)) & (kBuckets - 1))];
  }
  tmp.resize(v.size());
  for (int p = 0; p < passes; ++p) {
    std::uint32_t* c = count.data() + kBuckets * p;
    if (c[(key(v[0]) >> (kDigit * p)) & (kBuckets - 1)] == v.size()) continue;  // one digit for all
    std::uint32_t sum = 0;
    for (std::size_t b = 0; b < kBuckets; ++b) sum += std::exchange(c[b], sum);
    for (const T& x : v) tmp[c[(key(x) >> (kDigit * p)) & (kBuckets - 1)]++] = x;
    v.swap(tmp);
  }
}

int bit_width(std::uint64_t range) { return range == 0 ? 0 : 64 - __builtin_clzll(range); }

// Sorts grid points as operator< does (x, then y) and removes repeats. Radix passes over the
// offsets from the minimum: linear for the coordinate ranges of drawings. Where both offsets fit
// one 64-bit key (x above y, so the keys sort like the points), the keys are sorted instead of
// the points: half the memory moved.
void sort_unique_points(LargeVector<IPoint>& v) {
  if (v.size() < 2048) {  // below this std::sort is as quick
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    return;
  }
  IBox box = IBox::none();
  for (const IPoint& p : v) box.add(p);
  const int bx = bit_width(static_cast<std::uint64_t>(box.x1 - box.x0)), by = bit_width(static_cast<std::uint64_t>(box.y1 - box.y0));
  if (bx + by <= 64 && by < 64) {
    LargeVector<std::uint64_t> keys(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      keys[i] = static_cast<std::uint64_t>(v[i].x - box.x0) << by | static_cast<std::uint64_t>(v[i].y - box.y0);
    LargeVector<std::uint64_t> tmp;
    radix_sort(keys, tmp, bx + by, [](std::uint64_t k) { return k; });
    const std::uint64_t ymask = by == 0 ? 0 : ~std::uint64_t{0} >> (64 - by);
    v.clear();
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (i == 0 || keys[i] != keys[i - 1])
        v.push_back({box.x0 + static_cast<std::int64_t>(by == 0 ? keys[i] : keys[i] >> by), box.y0 + static_cast<std::int64_t>(keys[i] & ymask)});
    return;
  }
  LargeVector<IPoint> tmp;
  radix_sort(v, tmp, by, [&](IPoint p) { return static_cast<std::uint64_t>(p.y - box.y0); });
  radix_sort(v, tmp, bx, [&](IPoint p) { return static_cast<std::uint64_t>(p.x - box.x0); });
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

double lerp_param(double ta, double tb, IPoint a, IPoint b, IPoint g) {
  const double len2 = static_cast<double>(detail::dot(a, b, b));
  const double u = std::clamp(static_cast<double>(detail::dot(a, b, g)) / len2, 0.0, 1.0);
  return ta + u * (tb - ta);
}

}  // namespace

long long PlanarMap::euler_defect() const {
  return static_cast<long long>(vertices.size()) - static_cast<long long>(edges.size()) +
         static_cast<long long>(faces.size()) - 1 - static_cast<long long>(components);
}

double cycle_area(const PlanarMap& map, const std::vector<HalfEdge>& cycle) {
  if (cycle.empty()) return 0;
  i128 twice = 0;
  const double q = map.quantum_mm, inv_q = 1.0 / q;  // exact: q is a power of two
  auto grid = [&](std::uint32_t v) {
    const Point p = map.vertices[v];
    return IPoint{detail::round_to_int(p.x * inv_q), detail::round_to_int(p.y * inv_q)};
  };
  // Each vertex converted once: a cycle's half-edges follow each other head to tail.
  const IPoint first = grid(map.from(cycle.front()));
  IPoint a = first;
  for (std::size_t k = 0; k < cycle.size(); ++k) {
    const IPoint b = k + 1 < cycle.size() ? grid(map.from(cycle[k + 1])) : first;
    twice += static_cast<i128>(a.x) * b.y - static_cast<i128>(a.y) * b.x;
    a = b;
  }
  return static_cast<double>(twice) * 0.5 * q * q;
}

namespace {

// rebuild_topology() for a map whose vertices are all used, with their grid points given.
void build_topology(PlanarMap& map, const LargeVector<IPoint>& ip) {
  const std::size_t nv = map.vertices.size(), ne = map.edges.size();

  // Outgoing half-edges per vertex, sorted counter-clockwise by direction (exact).
  LargeVector<std::uint32_t> start(nv + 1, 0);
  for (const auto& e : map.edges) ++start[e.v0 + 1], ++start[e.v1 + 1];
  for (std::size_t i = 0; i < nv; ++i) start[i + 1] += start[i];
  LargeVector<HalfEdge> out(2 * ne);
  {
    LargeVector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::uint32_t e = 0; e < ne; ++e) {
      out[fill[map.edges[e].v0]++] = 2 * e;
      out[fill[map.edges[e].v1]++] = 2 * e + 1;
    }
  }
  auto dir = [&](HalfEdge h) {
    const IPoint a = ip[map.from(h)], b = ip[map.to(h)];
    return IPoint{b.x - a.x, b.y - a.y};
  };
  auto half = [](IPoint d) { return d.y > 0 || (d.y == 0 && d.x > 0) ? 0 : 1; };  // angle in [0, pi) or [pi, 2pi)
  // next(h): at h's head, the outgoing half-edge just clockwise of twin(h): faces lie on the left.
  // Every half-edge arrives at its head as the twin of one outgoing half-edge there, so one pass
  // over each vertex's sorted list sets every next.
  map.half_next.assign(2 * ne, 0);
  for (std::size_t v = 0; v < nv; ++v) {
    // Two half-edges have one cyclic order: only higher degrees need sorting.
    if (start[v + 1] - start[v] > 2)
      std::sort(out.begin() + start[v], out.begin() + start[v + 1], [&](HalfEdge x, HalfEdge y) {
      const IPoint dx = dir(x), dy = dir(y);
      const int hx = half(dx), hy = half(dy);
      if (hx != hy) return hx < hy;
      return static_cast<i128>(dx.x) * dy.y - static_cast<i128>(dx.y) * dy.x > 0;
    });
    for (std::uint32_t k = start[v]; k < start[v + 1]; ++k) map.half_next[out[k] ^ 1] = out[k == start[v] ? start[v + 1] - 1 : k - 1];
  }
  // Cycles with exact doubled areas.
  // Cycle c is order[cstart[c], cstart[c + 1]); the faces get their own copies at the end.
  LargeVector<std::uint32_t> cycle_of(2 * ne, UINT32_MAX);
  LargeVector<HalfEdge> order(2 * ne);
  LargeVector<std::uint32_t> cstart;
  LargeVector<i128> area2;
  {
    std::uint32_t pos = 0;
    for (HalfEdge h0 = 0; h0 < 2 * ne; ++h0) {
      if (cycle_of[h0] != UINT32_MAX) continue;
      const auto id = static_cast<std::uint32_t>(cstart.size());
      cstart.push_back(pos);
      for (HalfEdge h = h0; cycle_of[h] == UINT32_MAX; h = map.half_next[h]) {
        cycle_of[h] = id;
        order[pos++] = h;
      }
    }
    cstart.push_back(pos);
  }
  const auto ncycles = static_cast<std::uint32_t>(cstart.size() - 1);
  const auto cycle = [&](std::uint32_t c) { return std::span<const HalfEdge>(order.data() + cstart[c], cstart[c + 1] - cstart[c]); };
  // Doubled areas, edge by edge in order (each edge's cross product once, to the cycles on its
  // two sides with opposite signs) rather than in walk order: the same exact sums.
  area2.assign(ncycles, 0);
  for (std::uint32_t e = 0; e < ne; ++e) {
    const IPoint p = ip[map.edges[e].v0], r = ip[map.edges[e].v1];
    const i128 c = static_cast<i128>(p.x) * r.y - static_cast<i128>(p.y) * r.x;
    area2[cycle_of[2 * e]] += c;
    area2[cycle_of[2 * e + 1]] -= c;
  }
  // Connected components: each has exactly one boundary walk of area <= 0, around its outside
  // (a bounded face has positive area), so counting those counts components. Which component a
  // cycle is in only matters when there are several: union-find over cycles, joining the two
  // sides of every edge (around a vertex, consecutive edges share the cycle of the corner
  // between them, so this joins exactly the cycles of one component; the cycles are few and
  // both half-edges of an edge are adjacent, unlike a union over vertices).
  std::size_t comps = 0;
  for (const i128& a : area2) comps += a <= 0;
  map.components = comps;
  LargeVector<std::uint32_t> parent(comps > 1 ? ncycles : 0);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    if (parent.empty()) return 0u;
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  if (comps > 1)
    for (std::uint32_t e = 0; e < ne; ++e) parent[find(cycle_of[2 * e])] = find(cycle_of[2 * e + 1]);

  // Bounded faces: positive cycles. Every other cycle is the outer side of a component and is a
  // hole of the smallest positive cycle of another component that contains it.
  map.faces.assign(1, MapFace{});
  LargeVector<std::uint32_t> face_of_cycle(ncycles, 0);
  struct Pos {
    std::uint32_t cycle;
    HalfEdge first;  // smallest half-edge
    i128 area2;
    IBox box;
    std::uint32_t comp;
  };
  LargeVector<Pos> positives;
  for (std::uint32_t c = 0; c < ncycles; ++c) {
    if (area2[c] <= 0) continue;
    // Cycles were traced from the smallest half-edge not yet visited, so that is their first.
    Pos p{c, cycle(c)[0], area2[c], IBox::none(), find(c)};
    if (comps > 1)  // boxes serve the hole queries below, which a single component does not need
      for (HalfEdge h : cycle(c)) p.box.add(ip[map.from(h)]);
    positives.push_back(p);
  }
  // Deterministic face order: by the cycle's smallest half-edge.
  std::sort(positives.begin(), positives.end(), [](const Pos& x, const Pos& y) { return x.first < y.first; });
  for (const Pos& p : positives) {
    face_of_cycle[p.cycle] = static_cast<std::uint32_t>(map.faces.size());
    MapFace f;
    f.bounded = true;
    f.cycles.emplace_back(cycle(p.cycle).begin(), cycle(p.cycle).end());
    map.faces.push_back(std::move(f));
  }
  // Positive cycles by box, for the hole queries below: worth a grid only when there are many
  // queries (one per component) against many cycles; a single component needs none.
  std::size_t negatives = 0;
  for (std::uint32_t c = 0; c < ncycles; ++c) negatives += area2[c] <= 0;
  const bool use_grid = comps > 1 && negatives * positives.size() > 4096;
  // Cells of the median box's size: the grid's levels take the few large boxes (the outer ring
  // around thousands of small faces), so a mean they dominate must not size the cells.
  const auto pos_box = [&](std::uint32_t k) {
    return std::pair{IPoint{positives[k].box.x0, positives[k].box.y0}, IPoint{positives[k].box.x1, positives[k].box.y1}};
  };
  const std::size_t n_pos = use_grid ? positives.size() : 0;
  const BoxGrid pos_grid(n_pos, std::max<std::int64_t>(16, median_extent(n_pos, pos_box)), 0, pos_box);
  LargeVector<std::uint32_t> candidates;
  auto inside = [&](const std::vector<HalfEdge>& cyc, IPoint pt) {  // crossing number, exact
    bool in = false;
    for (HalfEdge h : cyc) {
      const IPoint a = ip[map.from(h)], b = ip[map.to(h)];
      if ((a.y > pt.y) != (b.y > pt.y)) {
        const i128 o = detail::orient(a, b, pt);
        if ((b.y > a.y) ? o > 0 : o < 0) in = !in;
      }
    }
    return in;
  };
  for (std::uint32_t c = 0; c < ncycles; ++c) {
    if (area2[c] > 0) continue;
    const std::uint32_t comp = find(c);
    IPoint v = ip[map.from(cycle(c)[0])];
    for (HalfEdge h : cycle(c)) v = std::min(v, ip[map.from(h)]);
    // The smallest positive cycle of another component containing v: candidates by box, by
    // increasing area.
    candidates.clear();
    if (comps > 1) {
      auto consider = [&](std::uint32_t k) {
        if (positives[k].comp != comp) candidates.push_back(k);
      };
      if (use_grid) pos_grid.containing(v, consider);
      else
        for (std::uint32_t k = 0; k < positives.size(); ++k)
          if (positives[k].box.contains(v)) consider(k);
    }
    std::sort(candidates.begin(), candidates.end(), [&](std::uint32_t x, std::uint32_t y) {
      return positives[x].area2 < positives[y].area2 || (positives[x].area2 == positives[y].area2 && x < y);
    });
    std::uint32_t face = 0;
    for (std::uint32_t k : candidates)
      if (inside(map.faces[face_of_cycle[positives[k].cycle]].cycles[0], v)) {
        face = face_of_cycle[positives[k].cycle];
        break;
      }
    face_of_cycle[c] = face;
    map.faces[face].cycles.emplace_back(cycle(c).begin(), cycle(c).end());
  }
  map.half_face.assign(2 * ne, 0);
  for (HalfEdge h = 0; h < 2 * ne; ++h) map.half_face[h] = face_of_cycle[cycle_of[h]];
}

}  // namespace

void rebuild_topology(PlanarMap& map) {
  // Drop unused vertices and renumber (keeps the order of the rest).
  LargeVector<std::uint32_t> used(map.vertices.size(), 0);
  for (const auto& e : map.edges) used[e.v0] = used[e.v1] = 1;
  LargeVector<std::uint32_t> remap(map.vertices.size(), 0);
  std::vector<Point> verts;
  for (std::size_t i = 0; i < map.vertices.size(); ++i)
    if (used[i]) remap[i] = static_cast<std::uint32_t>(verts.size()), verts.push_back(map.vertices[i]);
  for (auto& e : map.edges) e.v0 = remap[e.v0], e.v1 = remap[e.v1];
  map.vertices = std::move(verts);
  LargeVector<IPoint> ip(map.vertices.size());
  const double inv_q = 1.0 / map.quantum_mm;  // exact: q is a power of two
  for (std::size_t i = 0; i < ip.size(); ++i) ip[i] = {detail::round_to_int(map.vertices[i].x * inv_q), detail::round_to_int(map.vertices[i].y * inv_q)};
  build_topology(map, ip);
}

namespace {
Error work_limit(const char* what, std::size_t limit) {
  return Error{ErrorKind::LimitExceeded,
               "the drawing makes more than " + std::to_string(limit) + " " + what +
                   " in the planar map (PlanarMapOptions limit): its curves cross or overlap far more than line art does",
               {}};
}
}  // namespace

Expected<PlanarMap> build_planar_map(const Linework& lines, const PlanarMapOptions& options, PlanarMapStats* stats) {
  const detail::CallScope arena;  // the call's medium-sized scratch on huge pages (src/large_alloc.h)
  const double q = options.quantum_mm;
  int exp2 = 0;
  if (!(q > 0) || std::frexp(q, &exp2) != 0.5 || exp2 - 1 < -30 || exp2 - 1 > -4)
    return Error{ErrorKind::InvalidArgument, "the planar-map quantum must be a power of two in [2^-30, 2^-4] mm", {}};
  PlanarMapStats st;
  // Fragment lists are indexed by 31 bits (FragmentMemo), whatever the option says.
  const std::size_t max_fragments = std::min<std::size_t>(options.max_fragments, 0x7fffffff);
  // 1. Chords on the grid, with curve parameters at their ends, in input order (docs/planar_map.md
  //    numbers the steps the same way).
  LargeVector<Frag> chords;
  LargeVector<const Point*> drawn;  // each chord's two end points as drawn: drawn[i][0], drawn[i][1]
  {
    std::size_t total = 0;
    for (const Polyline& pl : lines.polylines) total += pl.points.size();
    chords.reserve(total);
    drawn.reserve(total);
  }
  const double inv_q = 1.0 / q;  // exact: q is a power of two
  // Vertices that coincide as drawn up to rounding noise (the same corner computed twice, through
  // different transforms or sums) but lie on either side of a pixel side would round to two
  // neighbouring grid points, a grid step apart and joined by nothing. A vertex within
  // kCoincident grid steps of its pixel's side ("on a side": ~1.6 % of vertices placed at random)
  // takes instead the least grid point among those of the vertices on a side within kCoincident
  // of it (L-infinity), its own included. That is a function of the drawn points alone, and
  // moves a vertex at most into a neighbouring pixel whose square lies within kCoincident of it.
  // The chords are made again only where some vertex moves (rarely: it takes two such vertices).
  constexpr double kCoincident = 1.0 / 256;
  struct Sided {
    Point p;
    IPoint g, to;  // its own grid point, the one it takes
  };
  LargeVector<Sided> sided;
  const auto by_point = [](const Sided& u, const Sided& w) { return u.p.x < w.p.x || (u.p.x == w.p.x && u.p.y < w.p.y); };
  // The grid point of p, noting whether p is on a side (its coordinates' fractions within
  // kCoincident of a half).
  auto round_point = [&](Point p, bool& side) {
    double fx, fy;
    const IPoint g{detail::round_to_int(p.x * inv_q, fx), detail::round_to_int(p.y * inv_q, fy)};
    auto near_half = [](double f) { return std::abs(std::abs(f) - 0.5) <= kCoincident; };
    side = near_half(fx) || near_half(fy);
    return g;
  };
  auto make_chords = [&](bool moved) {  // false: a vertex beyond the coordinate range
    chords.clear();
    drawn.clear();
    st.input_segments = 0;
    for (const Polyline& pl : lines.polylines) {
      if (pl.points.size() < 2) continue;
      const double nseg = static_cast<double>(pl.provenance.back().segment + 1);
      IPoint prev{};
      double tprev = 0;
      for (std::size_t i = 0; i < pl.points.size(); ++i) {
        const Point p = pl.points[i];
        if (!is_finite(p) || std::abs(p.x) > kMaxCoordinateMm || std::abs(p.y) > kMaxCoordinateMm) return false;
        bool side = false;
        IPoint g = round_point(p, side);
        if (side) {
          if (!moved) sided.push_back({p, g, g});
          else g = std::lower_bound(sided.begin(), sided.end(), Sided{p, {}, {}}, by_point)->to;
        }
        const double t = (pl.provenance[i].segment + pl.provenance[i].t) / nseg;
        if (i > 0) {
          ++st.input_segments;
          if (!(g == prev)) chords.push_back({prev, g, pl.curve, tprev, t, 0, pl.connector}), drawn.push_back(&pl.points[i - 1]);
        }
        prev = g;
        tprev = t;
      }
    }
    return true;
  };
  const Error out_of_range{ErrorKind::InvalidInput, "polyline vertex beyond the accepted coordinate range", {}};
  if (!make_chords(false)) return out_of_range;
  if (sided.size() > 1) {
    std::sort(sided.begin(), sided.end(), [&](const Sided& u, const Sided& w) { return u.g < w.g || (u.g == w.g && by_point(u, w)); });
    bool moved = false;
    for (Sided& u : sided)
      for (std::int64_t dx = -1; dx <= 1; ++dx)
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
          const IPoint n{u.g.x + dx, u.g.y + dy};
          if (!(n < u.to)) continue;  // only a lesser grid point changes anything
          auto it = std::lower_bound(sided.begin(), sided.end(), n, [](const Sided& w, IPoint k) { return w.g < k; });
          for (; it != sided.end() && it->g == n; ++it)
            if (std::abs(it->p.x - u.p.x) <= kCoincident * q && std::abs(it->p.y - u.p.y) <= kCoincident * q) {
              u.to = n;
              moved = true;
              break;
            }
        }
    if (moved) {
      std::sort(sided.begin(), sided.end(), by_point);
      make_chords(true);
    }
  }
  // 2. Exact duplicates (the same grid segment, in either direction) are set aside: they
  //    produce the same fragments as their representative (its first occurrence) and only add
  //    sources to its edges. A hash table keeps the input order.
  LargeVector<Frag> dups;
  std::int64_t cell = 0;
  std::optional<Chains> chains_of;
  LargeVector<std::uint8_t> near;
  LargeVector<std::pair<std::uint32_t, std::uint32_t>> grown_pairs;  // chords of different chains, grown boxes overlapping
  LargeVector<IPoint> extra;  // hot pixels of crossings (some may also be end points)
  // 3a. Contacts as drawn: a vertex (the end point of a chord) lying within a quarter grid step
  //     of another chord as drawn. Rounding the two independently may lose the contact (the
  //     rounded chord passing beside the vertex's pixel) or cross them near it; so the first
  //     enumeration of chord pairs also finds them, the chords are split at their contacts'
  //     grid points, and steps 2 and 3 are done again on the split chords (docs/planar_map.md).
  struct Contact {
    std::uint32_t chord;
    IPoint at;  // the grid point of a vertex lying on the chord as drawn
    bool on;    // at lies exactly on the rounded chord, between its ends
  };
  LargeVector<Contact> contacts;
  const double touch_within = q / 4;  // mm, as drawn
  for (bool split = false;; split = true) {
    dups.clear();
    {
      auto lo = [](const Frag& c) { return c.b < c.a ? c.b : c.a; };
      auto hi = [](const Frag& c) { return c.b < c.a ? c.a : c.b; };
      std::size_t cap = 64;
      while (cap < 2 * chords.size()) cap *= 2;
      LargeVector<std::uint32_t> slot(cap, 0);  // 1 + index among the unique chords; 0 is empty
      const std::hash<IPoint> hp;
      std::uint32_t kept = 0;  // the unique chords are compacted in place, in input order
      for (std::size_t i = 0; i < chords.size(); ++i) {
        Frag c = chords[i];
        const IPoint l = lo(c), h = hi(c);
        for (std::size_t k = (hp(l) * 31 + hp(h)) & (cap - 1);; k = (k + 1) & (cap - 1)) {
          if (slot[k] == 0) {
            if (kept == i) chords[i].chord = kept;  // no duplicate so far: already in place
            else {
              c.chord = kept, chords[kept] = c;
              if (!split) drawn[kept] = drawn[i];
            }
            slot[k] = ++kept;
            break;
          }
          const Frag& u = chords[slot[k] - 1];
          if (lo(u) == l && hi(u) == h) {
            c.chord = slot[k] - 1;
            dups.push_back(c);
            break;
          }
        }
      }
      chords.resize(kept);
      if (!split) drawn.resize(kept);
    }
    auto chord_seg = [&](std::uint32_t i) { return std::pair{chords[i].a, chords[i].b}; };
    cell = pick_cell(chords.size(), chord_seg);

    // 3. Hot pixels: chord end points and the pixels of proper crossings, from the chord pairs of
    //    different monotone chains (none within a chain can cross). The same pass finds the
    //    chords that may meet a hot pixel other than their own end pixels ("near"): a chord meets
    //    a pixel only within half a step of its box, so boxes grown by one step find every chord
    //    whose end pixel it may meet (each such end pixel is tested exactly) and every crossing
    //    pixel it may meet (both chords of a crossing, and below, every chord whose grown box
    //    holds a crossing pixel). The other chords need no hot-pixel query.
    const Chains& chains = chains_of.emplace(chords);
    near.assign(chords.size(), 0);
    grown_pairs.clear();
    st.crossings = 0;
    {
      LargeVector<IPoint> crossings;
      // Work limits, passed out of the pair enumeration by an exception that never leaves here.
      struct LimitHit {
        const char* what;
        std::size_t limit;
      };
      // Box pairs sharing a cell are tested in each cell they share (at most 64), so more tests
      // than 64 x the pair limit mean boxes piled on each other far beyond it (thousands of long
      // parallel strokes): refused before the enumeration rather than after most of it.
      const std::uint64_t test_cap = 64 * static_cast<std::uint64_t>(options.max_candidate_pairs);
      if (chains.pair_tests(test_cap + 1) > test_cap) return work_limit("chord pairs with overlapping boxes", options.max_candidate_pairs);
      // Is the vertex of grid point g (an end of chord j, not of i) on chord i as drawn? Such a g
      // lies within L-infinity distance 5/4 of the rounded chord (a quarter step as drawn, half a
      // step for rounding each of the two), which the grid tests first. The pair of i and j is
      // one of those enumerated here, or i and j are in one chain, where g can only lie by an end
      // of i and the chain joins the two (docs/planar_map.md, step 3).
      // o is orient(x.a, x.b, g) for chord x = chords[i].
      auto touch = [&](std::uint32_t i, std::uint32_t j, IPoint g, i128 o) {
        const Frag& x = chords[i];
        if (4 * (o < 0 ? -o : o) > 5 * static_cast<i128>(std::abs(x.b.x - x.a.x) + std::abs(x.b.y - x.a.y))) return;
        if (g == x.a || g == x.b || !IBox::around(x.a, x.b, 1).contains(g)) return;
        const Point v = drawn[j][g == chords[j].a ? 0 : 1];
        if (squared_distance_to_segment(v, drawn[i][0], drawn[i][1]) > touch_within * touch_within) return;
        contacts.push_back({i, g, o == 0 && detail::dot(x.a, x.b, g) > 0 && detail::dot(x.b, x.a, g) > 0});
      };
      try {
        chains.pairs([&](std::uint32_t i, std::uint32_t j) {
          if (grown_pairs.size() == options.max_candidate_pairs)
            throw LimitHit{"chord pairs with overlapping boxes", options.max_candidate_pairs};
          grown_pairs.emplace_back(i, j);
          const Frag &x = chords[i], &y = chords[j];
          IPoint xf, yf;  // far end points of two chords sharing one
          if (x.a == y.a) xf = x.b, yf = y.b;
          else if (x.a == y.b) xf = x.b, yf = y.a;
          else if (x.b == y.a) xf = x.a, yf = y.b;
          else if (x.b == y.b) xf = x.a, yf = y.a;
          else {
            const i128 o1 = detail::orient(x.a, x.b, y.a), o2 = detail::orient(x.a, x.b, y.b);
            const i128 o3 = detail::orient(y.a, y.b, x.a), o4 = detail::orient(y.a, y.b, x.b);
            // Each is near if it meets one of the other's end pixels (exact); a crossing pixel it
            // may meet is found below.
            if (!near[i] && (detail::segment_meets_pixel(x.a, x.b, y.a) || detail::segment_meets_pixel(x.a, x.b, y.b))) near[i] = 1;
            if (!near[j] && (detail::segment_meets_pixel(y.a, y.b, x.a) || detail::segment_meets_pixel(y.a, y.b, x.b))) near[j] = 1;
            if (!split) touch(i, j, y.a, o1), touch(i, j, y.b, o2), touch(j, i, x.a, o3), touch(j, i, x.b, o4);
            if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) {  // a proper crossing
              if (crossings.size() == options.max_crossings) throw LimitHit{"crossings", options.max_crossings};
              crossings.push_back(detail::crossing_pixel(x.a, x.b, y.a, y.b));
              ++st.crossings;
              near[i] = near[j] = 1;  // both pass through the crossing's pixel
            }
            return;
          }
          if (detail::segment_meets_pixel(x.a, x.b, yf)) near[i] = 1;
          if (detail::segment_meets_pixel(y.a, y.b, xf)) near[j] = 1;
          // Met or not: a chord split at some contacts must be split at all of them.
          if (!split) touch(i, j, yf, detail::orient(x.a, x.b, yf)), touch(j, i, xf, detail::orient(y.a, y.b, xf));
        });
      } catch (const LimitHit& hit) {
        return work_limit(hit.what, hit.limit);
      }
      if (!split && !contacts.empty()) {
        std::sort(contacts.begin(), contacts.end(), [](const Contact& u, const Contact& w) { return u.chord < w.chord || (u.chord == w.chord && u.at < w.at); });
        contacts.erase(std::unique(contacts.begin(), contacts.end(), [](const Contact& u, const Contact& w) { return u.chord == w.chord && u.at == w.at; }), contacts.end());
        st.contacts = contacts.size();
        // A chord whose contacts all lie exactly on it (rounded), between its ends, is left whole:
        // its pieces would be the same point set, snap rounding routes it through them, and every
        // chord ending at one meets it there. A chord with any other contact is split at all of
        // them (splitting it at some only would give its pieces other directions).
        {
          std::size_t kept = 0;
          for (std::size_t b = 0, e = 0; b < contacts.size(); b = e) {
            bool all_on = true;
            for (e = b; e < contacts.size() && contacts[e].chord == contacts[b].chord; ++e) all_on &= contacts[e].on;
            if (!all_on)
              for (std::size_t k = b; k < e; ++k) contacts[kept++] = contacts[k];
          }
          contacts.resize(kept);
        }
      }
      if (!split && !contacts.empty()) {
        // Each chord with contacts becomes the path through their grid points, in order along it
        // (by projection, exact), and so does each of its duplicates (set aside above: a chord
        // with the same grid points), in its own direction and with its own parameters.
        LargeVector<Frag> pieces;
        pieces.reserve(chords.size() + dups.size() + 2 * contacts.size());
        LargeVector<IPoint> on;
        auto emit = [&](const Frag& f) {
          auto it = std::lower_bound(contacts.begin(), contacts.end(), f.chord, [](const Contact& u, std::uint32_t c) { return u.chord < c; });
          on.clear();
          for (; it != contacts.end() && it->chord == f.chord; ++it) on.push_back(it->at);
          std::sort(on.begin(), on.end(), [&](IPoint u, IPoint w) {
            const i128 du = detail::dot(f.a, f.b, u), dw = detail::dot(f.a, f.b, w);
            return du < dw || (du == dw && u < w);
          });
          IPoint from = f.a;
          double t = f.ta;
          for (const IPoint& g : on) {
            const double u = lerp_param(f.ta, f.tb, f.a, f.b, g);
            pieces.push_back({from, g, f.curve, t, u, 0, f.connector});
            from = g, t = u;
          }
          pieces.push_back({from, f.b, f.curve, t, f.tb, 0, f.connector});
        };
        for (const Frag& c : chords) emit(c);
        for (const Frag& d : dups) emit(d);
        chords = std::move(pieces);
        drawn.clear();
        continue;
      }
      st.candidate_pairs = grown_pairs.size();
      // Chords whose grown box holds a crossing pixel are near: walk the crossings' cells, or,
      // when the crossings outnumber the chords not yet near (dense crossings, as in many lines
      // through one point), look up those chords' boxes among the crossings instead.
      LargeVector<std::uint32_t> undecided(chords.size());
      {
        std::size_t nu = 0;
        for (std::uint32_t i = 0; i < chords.size(); ++i)
          if (!near[i]) undecided[nu++] = i;
        undecided.resize(nu);
      }
      if (crossings.size() <= undecided.size()) {
        for (const IPoint& h : crossings) chains.overlapping({h.x, h.y, h.x, h.y}, [&](std::uint32_t i) { near[i] = 1; });
      } else if (!undecided.empty()) {
        CellGrid xg(cell);
        xg.reserve(crossings.size(), crossings.size());
        for (std::uint32_t k = 0; k < crossings.size(); ++k) xg.add(k, crossings[k].x, crossings[k].y, crossings[k].x, crossings[k].y);
        for (std::uint32_t i : undecided) {
          const IBox b = chains.grown(i);
          xg.for_box(b.x0, b.y0, b.x1, b.y1, [&](std::uint64_t key) {
            xg.items(key, [&](std::uint32_t k) {
              if (b.contains(crossings[k])) near[i] = 1;
            });
          });
        }
      }
      extra = std::move(crossings);
    }
    break;
  }
  const Chains& chains = *chains_of;

  // Every hot pixel (chord end points, then crossing pixels), sorted and distinct.
  auto all_hot_pixels = [&] {
    LargeVector<IPoint> v;
    v.reserve(chords.size() + extra.size() + 1);
    for (std::size_t i = 0; i < chords.size(); ++i) {
      if (i == 0 || !(chords[i - 1].b == chords[i].a)) v.push_back(chords[i].a);
      v.push_back(chords[i].b);
    }
    v.insert(v.end(), extra.begin(), extra.end());
    sort_unique_points(v);
    return v;
  };
  IBox drawing = IBox::none();  // where hot-pixel queries go
  {
    std::int64_t x0 = INT64_MAX, y0 = INT64_MAX, x1 = INT64_MIN, y1 = INT64_MIN;
    for (const Frag& c : chords) {
      x0 = std::min({x0, c.a.x, c.b.x}), x1 = std::max({x1, c.a.x, c.b.x});
      y0 = std::min({y0, c.a.y, c.b.y}), y1 = std::max({y1, c.a.y, c.b.y});
    }
    if (!chords.empty()) drawing = {x0, y0, x1, y1};
  }
  // The final fragments of rerouted chords; a chord that is not rerouted is its own fragment
  // and stays where it is (most chords: copying them would double the memory traffic).
  LargeVector<Frag> frags;
  LargeVector<std::uint8_t> rerouted_chord(chords.size(), 0);
  LargeVector<IPoint> pixels;  // every hot pixel, sorted, when the last round indexed them all
  FragmentMemo memo(frags);
  bool pixels_current = false;
  bool redone = false;  // the check added pixels and the rounding was redone
  for (int round = 0;; ++round) {
    sort_unique_points(extra);
    // Few queries (the first round with few near chords): end points through the chains, no
    // index of them. Otherwise every hot pixel goes into the index.
    const bool few = round == 0 && 20 * std::count(near.begin(), near.end(), 1) <= static_cast<std::ptrdiff_t>(chords.size());
    pixels.clear();
    pixels_current = !few;
    if (!few) pixels = all_hot_pixels();
    const LargeVector<IPoint>& indexed = few ? extra : pixels;
    // Cells for the indexed pixels: a few pixels each where pixels spread evenly; queries walk
    // along segments, so a fine grid costs nothing for long chords.
    // The area is the drawing's (where queries go), not the indexed pixels': a few crossing
    // pixels close together must not make cells tiny for queries elsewhere.
    std::int64_t hot_cell = cell;
    if (!indexed.empty() && !chords.empty()) {
      const double area = (static_cast<double>(drawing.x1 - drawing.x0) + 1) * (static_cast<double>(drawing.y1 - drawing.y0) + 1);
      hot_cell = std::clamp<std::int64_t>(static_cast<std::int64_t>(2 * std::sqrt(area / static_cast<double>(indexed.size()))), 16, cell);
    }
    HotIndex index(few ? &chains : nullptr, chords, indexed, hot_cell);
    LargeVector<IPoint> chain;
    // 4. Snap rounding: every chord becomes the path through the centres of the hot pixels it
    //    meets, in order along it. In the first round a chord that is not near meets only its
    //    own end pixels; later rounds (after the check below added pixels) query every chord.
    frags.clear();
    memo.clear();
    LargeVector<Frag> pending;  // fragments that meet more hot pixels: to be rerouted in turn
    // For each rerouted chord, the hot pixels close to it, sorted along it when first needed:
    // its fragments (and theirs) meet only those while they stay within kTube - 1 of the chord,
    // so a fragment's query needs no index, only the stretch of the list it spans (a chord along
    // a dense run of pixels, as many near-collinear chords make, has hundreds). A list is kept
    // when it is not much longer than the chord's own pixels (its fragments), so the lists take
    // memory in proportion to the fragments.
    LargeVector<IPoint> close;
    LargeVector<std::pair<std::uint32_t, std::uint32_t>> close_of(chords.size());
    LargeVector<std::uint8_t> close_sorted(chords.size(), 0);
    LargeVector<std::uint32_t> index_queries(chords.size(), 0);  // a chord's fragments asked the index while its list is unsorted
    LargeVector<IPoint> met;
    // The memo's answer for fragment f: kFinal, or the pixels it meets (its own two included).
    auto meets = [&](const Frag& f) -> std::uint32_t {
      if (const std::optional<std::uint32_t> known = memo.find(f.a, f.b)) return *known;
      const Frag& c = chords[f.chord];
      constexpr std::int64_t reach = HotIndex::kTube - 1;
      auto& [cb, ce] = close_of[f.chord];
      // An unsorted list is sorted once its chord has asked the index about as many times as
      // sorting the list would cost (a query walks a cell or two; most fragments are answered by
      // the memo, so most lists are never sorted).
      const bool use_list = ce != UINT32_MAX && (close_sorted[f.chord] || ++index_queries[f.chord] > (ce - cb) / 4 + 8);
      if (use_list && detail::segment_meets_square(c.a, c.b, f.a, reach) && detail::segment_meets_square(c.a, c.b, f.b, reach)) {
        if (!close_sorted[f.chord]) {
          std::size_t kept_close = 0;
          HotIndex::sort_by_projection(c.a, c.b, std::span<IPoint>(close).subspan(cb, ce - cb), kept_close);
          ce = cb + static_cast<std::uint32_t>(kept_close);
          close_sorted[f.chord] = 1;
        }
        HotIndex::along_among(f.a, f.b, HotIndex::projection_range(c.a, c.b, std::span<const IPoint>(close).subspan(cb, ce - cb), f.a, f.b), met);
      } else {
        index.along(f.a, f.b, met);
      }
      return memo.add(f.a, f.b, met);
    };
    // f becomes final, or its pieces through the further pixels it meets go to `out`.
    auto reroute = [&](const Frag& f, LargeVector<Frag>& out) -> bool {
      const std::uint32_t m = meets(f);
      if (m == FragmentMemo::kFinal) {
        frags.push_back(f);
        return true;
      }
      const std::span<const IPoint> sub = memo.pixels(m);
      st.fragments += sub.size() - 1;
      if (st.fragments > max_fragments) return false;
      double t = lerp_param(f.ta, f.tb, f.a, f.b, sub[0]);
      for (std::size_t k = 1; k < sub.size(); ++k) {
        const double u = lerp_param(f.ta, f.tb, f.a, f.b, sub[k]);
        out.push_back({sub[k - 1], sub[k], f.curve, t, u, f.chord, f.connector});
        t = u;
      }
      return true;
    };
    for (std::uint32_t ci = 0; ci < chords.size(); ++ci) {
      const Frag& c = chords[ci];
      rerouted_chord[ci] = 0;
      if (round == 0 && !near[ci]) continue;
      const auto begin = static_cast<std::uint32_t>(close.size());
      index.along_and_close(c.a, c.b, chain, close);
      if (chain.size() <= 2) {
        close.resize(begin);
        continue;  // meets only its own end pixels: final as it is
      }
      // The pixels near the chord but not on it, then those on it (the chain, sorted along it
      // the same way): only a list with some of the former needs sorting.
      close_sorted[ci] = close.size() == begin;
      if (close.size() - begin <= 3 * chain.size() + 64) {
        close.insert(close.end(), chain.begin(), chain.end());
        close_of[ci] = {begin, static_cast<std::uint32_t>(close.size())};
      } else {  // far more pixels near it than on it: not kept (memory), its fragments use the index
        close.resize(begin);
        close_of[ci] = {begin, UINT32_MAX};
      }
      rerouted_chord[ci] = 1;
      st.fragments += chain.size() - 1;
      if (st.fragments > max_fragments) return work_limit("snap-rounded fragments", max_fragments);
      // 5. Iterated snap rounding: a fragment that meets another hot pixel is rerouted through
      //    it, until no fragment meets a hot pixel other than its own two. Only new fragments can.
      double t = lerp_param(c.ta, c.tb, c.a, c.b, chain[0]);
      for (std::size_t k = 1; k < chain.size(); ++k) {
        const double u = lerp_param(c.ta, c.tb, c.a, c.b, chain[k]);
        if (!reroute({chain[k - 1], chain[k], c.curve, t, u, c.chord, c.connector}, pending))
          return work_limit("snap-rounded fragments", max_fragments);
        t = u;
      }
    }
    if (std::find(rerouted_chord.begin(), rerouted_chord.end(), 1) != rerouted_chord.end()) ++st.snap_rounds;  // the first generation, above
    while (!pending.empty()) {
      ++st.snap_rounds;
      LargeVector<Frag> next;
      for (const Frag& f : pending)
        if (!reroute(f, next)) return work_limit("snap-rounded fragments", max_fragments);
      pending = std::move(next);
    }
    // 6. Check: fragments must not cross. Snap rounding guarantees it; a crossing found here
    //    becomes one more hot pixel and the rounding is redone. Two unrerouted chords cannot
    //    cross (step 3 tested every pair, and a crossing pixel reroutes both chords unless it is
    //    an end pixel of both, i.e. they share an end point). So the rerouted fragments are
    //    tested against each other and against every unrerouted chord whose grown box overlaps
    //    one of them: pair by pair where the fragments stay in their chords' grown boxes, else
    //    by a sweep of the distinct fragments and those chords, with cells sized to them.
    std::size_t added = 0;
    auto check = [&](IPoint a, IPoint b, IPoint c, IPoint d) {
      if (detail::properly_cross(a, b, c, d)) {
        extra.push_back(detail::crossing_pixel(a, b, c, d));
        ++added;
      }
    };
    if (!frags.empty()) {
      // The box of each rerouted chord's final fragments (iterated rerouting may drift beyond
      // the chord's own box), one per rerouted chord (few of all, as a rule).
      LargeVector<std::uint32_t> reach_of(chords.size(), UINT32_MAX);
      LargeVector<IBox> reach;
      LargeVector<std::uint32_t> chord_of, from(1, 0);  // group k: chord_of[k]'s fragments, [from[k], from[k + 1]) of by_chord below
      for (const Frag& f : frags) {
        std::uint32_t& k = reach_of[f.chord];
        if (k == UINT32_MAX) k = static_cast<std::uint32_t>(reach.size()), reach.push_back(IBox::none()), chord_of.push_back(f.chord), from.push_back(0);
        reach[k].add(f.a);
        reach[k].add(f.b);
        ++from[k + 1];
      }
      // Where every rerouted chord's fragments stay within its grown box, two segments that
      // cross come from chords whose grown boxes overlap: the same chord, a pair of step 3, or
      // neighbours in one chain. Testing those pairs' fragments is then complete, and far
      // cheaper than sorting all fragments, unless a crowd makes the products large.
      const auto groups = static_cast<std::uint32_t>(reach.size());
      bool local = true;
      for (std::uint32_t k = 0; k < groups && local; ++k) local = chains.grown(chord_of[k]).contains(reach[k]);
      if (local) {
        for (std::uint32_t k = 0; k < groups; ++k) from[k + 1] += from[k];
        const auto count = [&](std::uint32_t c) -> std::uint64_t {
          const std::uint32_t k = reach_of[c];
          return k == UINT32_MAX ? 1 : from[k + 1] - from[k];
        };
        const std::uint64_t budget = 16 * static_cast<std::uint64_t>(frags.size()) + 4096;
        std::uint64_t tests = 0;
        for (std::uint32_t k = 0; k < groups && tests <= budget; ++k) {
          const std::uint32_t c = chord_of[k];
          tests += count(c) * (count(c) - 1) / 2;
          chains.chain_neighbours(c, [&](std::uint32_t d) { tests += count(c) * count(d); });
        }
        for (std::size_t p = 0; p < grown_pairs.size() && tests <= budget; ++p) {
          const auto [i, j] = grown_pairs[p];
          if (rerouted_chord[i] | rerouted_chord[j]) tests += count(i) * count(j);
        }
        local = tests <= budget;
      }
      if (local) {
        LargeVector<std::pair<IPoint, IPoint>> by_chord(frags.size());
        {
          LargeVector<std::uint32_t> at(from.begin(), from.end() - 1);
          for (const Frag& f : frags) by_chord[at[reach_of[f.chord]]++] = {f.a, f.b};
        }
        auto test = [&](std::uint32_t c, std::uint32_t d) {  // c rerouted
          const std::pair<IPoint, IPoint> plain{chords[d].a, chords[d].b};
          const std::uint32_t kc = reach_of[c], kd = reach_of[d];
          const std::pair<IPoint, IPoint>* const ys = kd == UINT32_MAX ? &plain : &by_chord[from[kd]];
          const std::uint32_t ny = kd == UINT32_MAX ? 1 : from[kd + 1] - from[kd];
          for (std::uint32_t k = from[kc]; k < from[kc + 1]; ++k) {
            const auto& [a, b] = by_chord[k];
            const IBox bx = IBox::around(a, b);
            for (std::uint32_t l = 0; l < ny; ++l)
              if (bx.overlaps(IBox::around(ys[l].first, ys[l].second))) check(a, b, ys[l].first, ys[l].second);
          }
        };
        for (const auto& [i, j] : grown_pairs) {
          if (rerouted_chord[i]) test(i, j);
          else if (rerouted_chord[j]) test(j, i);
        }
        for (std::uint32_t g = 0; g < groups; ++g) {
          const std::uint32_t c = chord_of[g];
          for (std::uint32_t k = from[g]; k < from[g + 1]; ++k)
            for (std::uint32_t l = k + 1; l < from[g + 1]; ++l) check(by_chord[k].first, by_chord[k].second, by_chord[l].first, by_chord[l].second);
          chains.chain_neighbours(c, [&](std::uint32_t d) {
            if (!rerouted_chord[d] || d > c) test(c, d);
          });
        }
      } else {
        // The distinct fragments are the memo's final answers (every fragment went through it).
        LargeVector<std::pair<IPoint, IPoint>> uniq;
        uniq.reserve(memo.finals());
        memo.for_each_final([&](const Frag& f) { uniq.push_back(f.b < f.a ? std::pair{f.b, f.a} : std::pair{f.a, f.b}); });
        const auto by_ends = [](const auto& x, const auto& y) { return x.first < y.first || (x.first == y.first && x.second < y.second); };
        std::sort(uniq.begin(), uniq.end(), by_ends);
        uniq.erase(std::unique(uniq.begin(), uniq.end()), uniq.end());
        // An unrerouted chord can only cross a fragment whose box its own meets. Where a rerouted
        // chord's fragments stay within its grown box, those chords are among its pairs from
        // step 3; otherwise the grid is asked.
        LargeVector<std::uint8_t> involved(chords.size(), 0), drifted(chords.size(), 0);
        for (std::uint32_t c = 0; c < chords.size(); ++c) {
          if (!rerouted_chord[c]) continue;
          const IBox r = reach_of[c] == UINT32_MAX ? IBox::none() : reach[reach_of[c]];
          if (chains.grown(c).contains(r)) {
            chains.chain_neighbours(c, [&](std::uint32_t i) { involved[i] |= !rerouted_chord[i]; });
            continue;
          }
          drifted[c] = 1;
          chains.overlapping(r, [&](std::uint32_t i) { involved[i] |= !rerouted_chord[i]; });
        }
        for (const auto& [i, j] : grown_pairs) {
          if (rerouted_chord[i] && !drifted[i] && !rerouted_chord[j]) involved[j] = 1;
          if (rerouted_chord[j] && !drifted[j] && !rerouted_chord[i]) involved[i] = 1;
        }
        const auto fragments_end = static_cast<std::ptrdiff_t>(uniq.size());
        uniq.reserve(uniq.size() + static_cast<std::size_t>(std::count(involved.begin(), involved.end(), 1)));
        for (std::uint32_t i = 0; i < chords.size(); ++i)
          if (involved[i]) uniq.push_back(chords[i].b < chords[i].a ? std::pair{chords[i].b, chords[i].a} : std::pair{chords[i].a, chords[i].b});
        // All sorted by lower end point, hence by the boxes' left sides: the sweep below then
        // finds its input in order and does not sort it again.
        std::sort(uniq.begin() + fragments_end, uniq.end(), by_ends);
        std::inplace_merge(uniq.begin(), uniq.begin() + fragments_end, uniq.end(), by_ends);
        auto useg = [&](std::uint32_t i) { return uniq[i]; };
        for_overlapping_pairs(uniq.size(), useg, [&](std::uint32_t i, std::uint32_t j) {
          const auto &x = uniq[i], &y = uniq[j];
          check(x.first, x.second, y.first, y.second);
        });
      }
    }
    if (added == 0) break;
    redone = true;
    if (round >= 8)
      return Error{ErrorKind::InvalidInput, "snap rounding did not converge (please report this input)", {}};
  }
  // Every hot pixel, sorted: the vertices.
  const LargeVector<IPoint> hot = pixels_current ? std::move(pixels) : all_hot_pixels();
  st.hot_pixels = hot.size();

  // Every fragment in a fixed order: the chords that were not rerouted, then the fragments
  // (the order only matters for determinism).
  std::size_t plain = 0;
  for (std::uint8_t r : rerouted_chord) plain += !r;
  auto for_each_fragment = [&](std::size_t n_frags, auto&& f) {
    for (std::size_t ci = 0; ci < chords.size(); ++ci)
      if (!rerouted_chord[ci]) f(chords[ci]);
    for (std::size_t i = 0; i < n_frags; ++i) f(frags[i]);
  };
  // 7. Duplicated chords follow their representative's fragments, with their own parameters.
  if (!dups.empty()) {
    LargeVector<std::uint32_t> first(chords.size() + 1, 0);
    for (const Frag& d : dups) ++first[d.chord + 1];
    for (std::size_t i = 0; i < chords.size(); ++i) first[i + 1] += first[i];
    {  // grouped by chord (a counting sort, stable)
      LargeVector<Frag> by_chord(dups.size());
      LargeVector<std::uint32_t> at(first.begin(), first.end() - 1);
      for (const Frag& d : dups) by_chord[at[d.chord]++] = d;
      dups = std::move(by_chord);
    }
    const std::size_t n = frags.size();
    frags.reserve(n + dups.size());
    for_each_fragment(n, [&](const Frag& fr) {
      const Frag f = fr;  // frags may reallocate
      for (std::uint32_t k = first[f.chord]; k < first[f.chord + 1]; ++k) {
        const Frag& d = dups[k];
        frags.push_back({f.a, f.b, d.curve, lerp_param(d.ta, d.tb, d.a, d.b, f.a), lerp_param(d.ta, d.tb, d.a, d.b, f.b), f.chord,
                         d.connector});
      }
    });
  }
  //    Coincident fragments merge; each undirected grid segment becomes one edge. Fragment end
  //    points are hot pixels and `hot` is sorted and unique, so vertex indices follow the point
  //    order: edges sort by (lower vertex, upper vertex), their sources by (curve, t).
  PlanarMap map;
  map.quantum_mm = q;
  map.vertices.resize(hot.size());
  for (std::size_t i = 0; i < hot.size(); ++i) map.vertices[i] = {static_cast<double>(hot[i].x) * q, static_cast<double>(hot[i].y) * q};
  {
    const PointIndex vertex(hot);
    struct Key {  // everything the edges need, so the sorted pass reads no fragment again
      std::uint64_t vv;
      double ta, tb;
      std::uint32_t curve;
      bool connector;
    };
    // Consecutive fragments mostly share an end point (polylines): the previous fragment's two
    // vertices are tried before the hash table.
    IPoint last[2] = {{INT64_MIN, INT64_MIN}, {INT64_MIN, INT64_MIN}};
    std::uint32_t last_v[2] = {0, 0};
    auto vertex_of = [&](IPoint p) {
      if (p == last[0]) return last_v[0];
      if (p == last[1]) return last_v[1];
      return vertex(p);
    };
    // Each fragment's vertex pair (lower, upper), in fragment order.
    LargeVector<std::uint64_t> pair_of(plain + frags.size());
    std::size_t nk = 0;
    for_each_fragment(frags.size(), [&](const Frag& f) {
      const bool flip = f.b < f.a;
      const IPoint a = flip ? f.b : f.a, b = flip ? f.a : f.b;
      const std::uint32_t va = vertex_of(a), vb = vertex_of(b);
      last[0] = a, last[1] = b, last_v[0] = va, last_v[1] = vb;
      pair_of[nk++] = static_cast<std::uint64_t>(va) << 32 | vb;
    });
    auto key_of = [](const Frag& f, std::uint64_t vv) {
      const bool flip = f.b < f.a;
      return Key{vv, flip ? f.tb : f.ta, flip ? f.ta : f.tb, f.curve, f.connector};
    };
    // By vertex pair, then each run of equal pairs by (curve, t). Large sets: a counting sort by
    // the lower vertex (the keys written straight to their place, in a second pass over the
    // fragments), then the few keys of each vertex by the upper one; stable, like the std::sort
    // path's order up to the ties sorted next.
    auto by_pair = [](const Key& x, const Key& y) { return x.vv < y.vv; };
    LargeVector<Key> keys(nk);
    if (nk < 256) {  // below this std::sort is as quick
      std::size_t i = 0;
      for_each_fragment(frags.size(), [&](const Frag& f) { keys[i] = key_of(f, pair_of[i]), ++i; });
      std::sort(keys.begin(), keys.end(), by_pair);
    } else {
      LargeVector<std::uint32_t> first(hot.size() + 1, 0);
      for (std::uint64_t vv : pair_of) ++first[(vv >> 32) + 1];
      for (std::size_t v = 0; v < hot.size(); ++v) first[v + 1] += first[v];
      std::size_t k = 0;
      for_each_fragment(frags.size(), [&](const Frag& f) {  // first[v] becomes v's end
        const std::uint64_t vv = pair_of[k++];
        keys[first[vv >> 32]++] = key_of(f, vv);
      });
      std::uint32_t begin = 0;
      for (std::size_t v = 0; v < hot.size(); ++v) {
        const std::uint32_t end = first[v];
        if (end - begin > 32) {
          std::stable_sort(keys.begin() + begin, keys.begin() + end, by_pair);
        } else {
          for (std::uint32_t i = begin + 1; i < end; ++i)  // insertion sort
            for (std::uint32_t j = i; j > begin && by_pair(keys[j], keys[j - 1]); --j) std::swap(keys[j], keys[j - 1]);
        }
        begin = end;
      }
    }
    for (std::size_t i = 0; i < keys.size();) {
      std::size_t j = i + 1;
      while (j < keys.size() && keys[j].vv == keys[i].vv) ++j;
      if (j - i > 1)
        std::sort(keys.begin() + static_cast<std::ptrdiff_t>(i), keys.begin() + static_cast<std::ptrdiff_t>(j), [](const Key& x, const Key& y) {
          if (x.curve != y.curve) return x.curve < y.curve;
          return x.ta < y.ta;
        });
      i = j;
    }
    // Written in place (at most one edge and one source per key), then trimmed.
    map.edges.resize(keys.size());
    map.sources.resize(keys.size());
    std::size_t ne = 0, ns = 0;
    for (std::size_t i = 0; i < keys.size();) {
      MapEdge& e = map.edges[ne++];
      e.v0 = static_cast<std::uint32_t>(keys[i].vv >> 32);
      e.v1 = static_cast<std::uint32_t>(keys[i].vv & 0xffffffffu);
      e.source_begin = static_cast<std::uint32_t>(ns);
      std::size_t j = i;
      for (; j < keys.size() && keys[j].vv == keys[i].vv; ++j) {
        const EdgeSource s{keys[j].ta, keys[j].tb, keys[j].curve, keys[j].connector};
        if (ns == e.source_begin || !(map.sources[ns - 1] == s)) map.sources[ns++] = s;
      }
      e.source_count = static_cast<std::uint32_t>(ns - e.source_begin);
      i = j;
    }
    map.edges.resize(ne);
    map.sources.resize(ns);
  }
  // 8. Faces. In the first round every hot pixel is an end point of some fragment (a crossing
  //    pixel is met by both chords that cross in it), so every vertex is used. A pixel the check
  //    added may end up on no fragment once the rounding is redone: then unused vertices go.
  if (redone) rebuild_topology(map);
  else build_topology(map, hot);
  if (stats) *stats = st;
  return map;
}

}  // namespace kerf
