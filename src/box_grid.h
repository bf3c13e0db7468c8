// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Broad-phase grids over integer grid coordinates for the planar map: a uniform cell grid of
// items, integer boxes, and a hierarchy of cell grids for boxes of any sizes. Private to src/.

#include "exact.h"
#include "large_alloc.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace kerf::detail {

// Uniform grid of square cells over integer coordinates, for broad-phase queries. Items are
// registered in every cell their bounding box overlaps. Cells live in an open-addressing table,
// each holding a singly linked list of its entries: building is linear, with no sorting.
class CellGrid {
 public:
  // The cell side is the power of two nearest to `cell` (at least 1), so a cell index is a shift.
  explicit CellGrid(std::int64_t cell) : shift_(shift_for(cell)) {}
  // Cells of side exactly 2^shift.
  static CellGrid with_shift(int shift) {
    CellGrid g(1);
    g.shift_ = shift;
    return g;
  }
  int shift() const { return shift_; }
  // 2^k nearest to `cell` (on a log scale, about), at least 1.
  static int shift_for(std::int64_t cell) {
    int k = 0;
    while (k < 62 && (std::int64_t{3} << k) < 2 * cell) ++k;
    return k;
  }
  // Entries registered (each box counts once per cell it overlaps).
  std::size_t entries() const { return item_.size(); }

  std::int64_t cell_size() const { return std::int64_t{1} << shift_; }
  std::int64_t cell_of(std::int64_t v) const { return v >> shift_; }  // arithmetic: floor(v / size)
  static std::uint64_t key(std::int64_t cx, std::int64_t cy) {
    return (static_cast<std::uint64_t>(cx) << 32) ^ (static_cast<std::uint64_t>(cy) & 0xffffffffu);
  }

  // Calls f(key) for each cell overlapping the box [x0, x1] x [y0, y1].
  template <class F>
  void for_box(std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1, F&& f) const {
    const std::int64_t cx1 = cell_of(x1), cy0 = cell_of(y0), cy1 = cell_of(y1);
    for (std::int64_t cx = cell_of(x0); cx <= cx1; ++cx)
      for (std::int64_t cy = cy0; cy <= cy1; ++cy) f(key(cx, cy));
  }

  // Reserve for about n entries in about `cells` distinct cells before adding (the table of
  // cells grows when it fills up).
  void reserve(std::size_t n, std::size_t cells) {
    std::size_t cap = 64;
    while (cap < 2 * cells) cap *= 2;
    slots_.assign(cap, Slot{});
    mask_ = cap - 1;
    item_.reserve(n);
    next_.reserve(n);
  }
  void add(std::uint32_t item, std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1) {
    for_box(x0, y0, x1, y1, [&](std::uint64_t k) {
      if (2 * (used_ + 1) > slots_.size()) grow();
      Slot& s = slot_for(k);
      item_.push_back(item);
      next_.push_back(s.head);
      s.head = static_cast<std::uint32_t>(item_.size());  // 1-based: 0 ends a list
      ++s.count;
    });
  }

  // Calls f(item) for every entry of cell k.
  template <class F>
  void items(std::uint64_t k, F&& f) const {
    for (std::size_t h = hash(k) & mask_;; h = (h + 1) & mask_) {
      const Slot& s = slots_[h];
      if (s.head == 0) return;
      if (s.key == k) {
        for (std::uint32_t e = s.head; e != 0; e = next_[e - 1]) f(item_[e - 1]);
        return;
      }
    }
  }
  // Calls f(key, first entry) for every non-empty cell; entries continue with next_entry().
  template <class F>
  void cells(F&& f) const {
    for (const Slot& s : slots_)
      if (s.head != 0) f(s.key, s.head);
  }
  // Calls f(key, first entry) for every cell with more than `n` entries.
  template <class F>
  void cells_above(std::uint32_t n, F&& f) const {
    for (const Slot& s : slots_)
      if (s.count > n) f(s.key, s.head);
  }
  std::uint32_t entry_item(std::uint32_t e) const { return item_[e - 1]; }
  std::uint32_t next_entry(std::uint32_t e) const { return next_[e - 1]; }

 private:
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t head = 0;   // 0: empty slot
    std::uint32_t count = 0;  // entries
  };
  static std::size_t hash(std::uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdull;
    k ^= k >> 33;
    return static_cast<std::size_t>(k);
  }
  Slot& slot_for(std::uint64_t k) {
    for (std::size_t h = hash(k) & mask_;; h = (h + 1) & mask_) {
      Slot& s = slots_[h];
      if (s.head == 0) {
        s.key = k;
        ++used_;
        return s;
      }
      if (s.key == k) return s;
    }
  }
  void grow() {
    LargeVector<Slot> old = std::move(slots_);
    slots_.assign(std::max<std::size_t>(64, 2 * old.size()), Slot{});
    mask_ = slots_.size() - 1;
    used_ = 0;
    for (const Slot& s : old)
      if (s.head != 0) {
        Slot& t = slot_for(s.key);
        t.head = s.head;
        t.count = s.count;
      }
  }

  int shift_;
  LargeVector<Slot> slots_;
  std::size_t mask_ = 0, used_ = 0;
  LargeVector<std::uint32_t> item_, next_;
};

struct IBox {
  std::int64_t x0, y0, x1, y1;
  static constexpr IBox none() { return {INT64_MAX, INT64_MAX, INT64_MIN, INT64_MIN}; }
  // The box of segment ab, grown by `pad` grid steps.
  static IBox around(IPoint a, IPoint b, std::int64_t pad = 0) {
    return {std::min(a.x, b.x) - pad, std::min(a.y, b.y) - pad, std::max(a.x, b.x) + pad, std::max(a.y, b.y) + pad};
  }
  void add(IPoint p) { x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y); }
  bool overlaps(const IBox& o) const { return x0 <= o.x1 && o.x0 <= x1 && y0 <= o.y1 && o.y0 <= y1; }
  bool contains(IPoint p) const { return x0 <= p.x && p.x <= x1 && y0 <= p.y && p.y <= y1; }
  bool contains(const IBox& o) const { return x0 <= o.x0 && o.x1 <= x1 && y0 <= o.y0 && o.y1 <= y1; }
};

// The bounding boxes of n segments, each grown by `pad` grid steps, in a hierarchy of uniform
// cell grids: the broad phase for pair enumeration and for point and box queries. Level k has
// cells 2^k times the base cell; a box goes to the finest level where it spans at most kSpan
// cells in x and in y, so it is registered in at most kSpan² cells however large it is against
// the others (one long diagonal chord among thousands of short ones, a chain around a whole
// circle, the outer ring of a map with thousands of small faces): building and memory stay
// linear in n. Boxes of ordinary size stay on the base level, where the grid works as a single
// uniform grid would.
class BoxGrid {
 public:
  static constexpr std::int64_t kSpan = 8;

  template <class GetSeg>
  BoxGrid(std::size_t n, std::int64_t cell, std::int64_t pad, GetSeg&& seg) : box_(n) {
    const int base = CellGrid::shift_for(cell);
    LargeVector<std::uint8_t> level(n);
    std::array<std::uint32_t, 64> count{};
    for (std::uint32_t i = 0; i < n; ++i) {
      const auto [a, b] = seg(i);
      const IBox bx = IBox::around(a, b, pad);
      box_[i] = bx;
      int k = 0;
      while (base + k < 62 && ((bx.x1 >> (base + k)) - (bx.x0 >> (base + k)) >= kSpan || (bx.y1 >> (base + k)) - (bx.y0 >> (base + k)) >= kSpan)) ++k;
      level[i] = static_cast<std::uint8_t>(k);
      ++count[static_cast<std::size_t>(k)];
    }
    std::array<std::uint32_t, 64> index{};
    for (int k = 0; k < 64; ++k) {
      if (count[static_cast<std::size_t>(k)] == 0) continue;
      index[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(levels_.size());
      levels_.push_back(Level{CellGrid::with_shift(base + k), {}});
      levels_.back().grid.reserve(2 * count[static_cast<std::size_t>(k)], 2 * count[static_cast<std::size_t>(k)]);
      levels_.back().members.reserve(count[static_cast<std::size_t>(k)]);
    }
    for (std::uint32_t i = 0; i < n; ++i) {
      Level& l = levels_[index[level[i]]];
      l.grid.add(i, box_[i].x0, box_[i].y0, box_[i].x1, box_[i].y1);
      l.members.push_back(i);
    }
  }
  const IBox& box(std::uint32_t i) const { return box_[i]; }
  std::size_t levels() const { return levels_.size(); }
  std::size_t entries() const {
    std::size_t e = 0;
    for (const Level& l : levels_) e += l.grid.entries();
    return e;
  }

  // Calls f(i, j) (i < j) once for every pair of overlapping boxes. Two boxes of one level
  // are visited only in the cell holding the lower-left corner of their intersection; a box
  // and a box of a coarser level, from the finer box, in the coarser level's cell holding that
  // corner (the finer box overlaps few of them).
  template <class F>
  void pairs(F&& f) const {
    LargeVector<std::uint32_t> members;
    for (const Level& l : levels_) {
      const CellGrid& g = l.grid;
      g.cells([&](std::uint64_t key, std::uint32_t head) {
        members.clear();
        for (std::uint32_t e = head; e != 0; e = g.next_entry(e)) members.push_back(g.entry_item(e));
        for (std::size_t p = 0; p < members.size(); ++p)
          for (std::size_t q = p + 1; q < members.size(); ++q) {
            const std::uint32_t i = members[p], j = members[q];
            const IBox &u = box_[i], &v = box_[j];
            if (!u.overlaps(v)) continue;
            const std::int64_t x0 = std::max(u.x0, v.x0), y0 = std::max(u.y0, v.y0);
            if (CellGrid::key(g.cell_of(x0), g.cell_of(y0)) != key) continue;  // visited in another cell
            f(std::min(i, j), std::max(i, j));
          }
      });
    }
    for (std::size_t fine = 0; fine < levels_.size(); ++fine)
      for (std::size_t coarse = fine + 1; coarse < levels_.size(); ++coarse) {
        const CellGrid& g = levels_[coarse].grid;
        for (std::uint32_t i : levels_[fine].members) {
          const IBox& u = box_[i];
          g.for_box(u.x0, u.y0, u.x1, u.y1, [&](std::uint64_t key) {
            g.items(key, [&](std::uint32_t j) {
              const IBox& v = box_[j];
              if (!u.overlaps(v)) return;
              if (CellGrid::key(g.cell_of(std::max(u.x0, v.x0)), g.cell_of(std::max(u.y0, v.y0))) != key) return;
              f(std::min(i, j), std::max(i, j));
            });
          });
        }
      }
  }
  // The box pairs `pairs` tests within cells (the sum of k (k - 1) / 2 over the cells of k
  // boxes), counted up to `cap`: the enumeration's work, known before it starts. (Pairs across
  // levels come from each finer box's few cells and are not counted.)
  std::uint64_t cell_pair_tests(std::uint64_t cap) const {
    std::uint64_t tests = 0;
    for (const Level& l : levels_) {
      const CellGrid& g = l.grid;
      g.cells([&](std::uint64_t, std::uint32_t head) {
        std::uint64_t k = 0;
        for (std::uint32_t e = head; e != 0; e = g.next_entry(e)) ++k;
        tests = std::min(cap, tests + k * (k - 1) / 2);
      });
    }
    return tests;
  }

  // Calls f(i) for every box containing p.
  template <class F>
  void containing(IPoint p, F&& f) const {
    for (const Level& l : levels_)
      l.grid.items(CellGrid::key(l.grid.cell_of(p.x), l.grid.cell_of(p.y)), [&](std::uint32_t i) {
        if (box_[i].contains(p)) f(i);
      });
  }
  // Calls f(i) for every box overlapping b; a box spanning several cells may be reported more
  // than once. A query box spanning more cells of a level than the level has boxes tests them
  // directly instead.
  template <class F>
  void overlapping(const IBox& b, F&& f) const {
    for (const Level& l : levels_) {
      const CellGrid& g = l.grid;
      const double cells = (static_cast<double>(g.cell_of(b.x1) - g.cell_of(b.x0)) + 1) * (static_cast<double>(g.cell_of(b.y1) - g.cell_of(b.y0)) + 1);
      if (cells > static_cast<double>(l.members.size())) {
        for (std::uint32_t i : l.members)
          if (box_[i].overlaps(b)) f(i);
        continue;
      }
      g.for_box(b.x0, b.y0, b.x1, b.y1, [&](std::uint64_t k) {
        g.items(k, [&](std::uint32_t i) {
          if (box_[i].overlaps(b)) f(i);
        });
      });
    }
  }

 private:
  struct Level {
    CellGrid grid;
    LargeVector<std::uint32_t> members;  // the boxes of this level, in index order
  };
  LargeVector<IBox> box_;
  std::vector<Level> levels_;  // finest first; only levels that hold boxes
};

}  // namespace kerf::detail
