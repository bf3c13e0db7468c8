// SPDX-License-Identifier: GPL-3.0-or-later
// Morphology by a polygonal disk: convolution cycles arranged in the exact planar map, positive
// winding kept (see morphology.h and docs/machining.md).

#include <kerf/morphology.h>
#include <kerf/pieces.h>

#include "morphology_cycles.h"
#include "large_alloc.h"
#include "segment_grid.h"
#include "winding.h"

#include <algorithm>
#include <cmath>
#include <queue>

namespace kerf {
namespace {

constexpr double kPi = 3.14159265358979323846;

int disk_vertex_count(double radius, double tolerance) {
  // Circumscribed polygon error: radius (1 / cos(pi/m) - 1) <= tolerance (the inscribed one's
  // radius (1 - cos(pi/m)) is smaller), so one count serves both bounds.
  const double half = std::acos(1 / (1 + tolerance / radius));
  double m = half > 0 ? std::ceil(kPi / half) : 4096;
  m = std::clamp(m, 8.0, 4096.0);
  return static_cast<int>(std::ceil(m / 4) * 4);
}

// The convolution cycle of a ring (its interior on the left) with the convex polygon q
// (counter-clockwise, vertex k at angle 2 pi (k + offset) / m): every edge translated by the
// vertex of q that supports the edge's outward normal, and at every ring vertex the walk along
// q's vertices from one support to the next, forward at left turns and backward at right turns.
// Its winding number is positive exactly on ring ⊕ q (Guibas, Ramshaw & Stolfi's convolution).
std::vector<Point> convolve(const std::vector<Point>& in, const std::vector<Vec2>& q, double offset) {
  std::vector<Point> ring;
  ring.reserve(in.size());
  for (const Point& p : in)
    if (ring.empty() || !(p == ring.back())) ring.push_back(p);
  while (ring.size() > 1 && ring.front() == ring.back()) ring.pop_back();
  const std::size_t n = ring.size();
  if (n < 2) return {};
  const auto m = static_cast<long long>(q.size());
  std::vector<Vec2> dir(n);
  std::vector<long long> sup(n);
  // Near a tie (an edge parallel to one of q's, such as the arcs a dilation by q leaves) the
  // lower vertex, always, so that a dilation's arcs meet the same choice in the erosion that
  // follows and fan out instead of crossing each other. The window is small enough that the
  // vertex chosen lies within two grid steps of the extreme one along the edge's normal.
  double side = 0;  // the longest edge (a grid-rounded small polygon may repeat vertices)
  for (long long k = 0; k < m; ++k) side = std::max(side, length(q[(k + 1) % m] - q[k]));
  const double step = 2 * kPi / static_cast<double>(m);
  const double window = std::min(0.25, 2 * kGridQuantumMm / (step * side));
  for (std::size_t i = 0; i < n; ++i) {
    dir[i] = ring[(i + 1) % n] - ring[i];
    const double phi = std::atan2(-dir[i].x, dir[i].y);  // the right normal (d.y, -d.x)
    const double x = phi / step - offset;                 // the nearest vertex direction, lower near a tie
    const long long k = std::abs(x - std::floor(x) - 0.5) < window ? static_cast<long long>(std::floor(x)) : std::llround(x);
    sup[i] = ((k % m) + m) % m;
  }
  std::vector<Point> out;
  out.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    const Point start = ring[i] + q[sup[i]];
    if (out.empty() || !(out.back() == start)) out.push_back(start);
    out.push_back(ring[j] + q[sup[i]]);
    const long long p = ((sup[j] - sup[i]) % m + m) % m;
    long long steps = 0;
    if (p != 0) {
      if (2 * p < m - 2) {
        steps = p;
      } else if (2 * p > m + 2) {
        steps = p - m;
      } else {  // about a half turn: the turn's own sign decides
        const double turn = cross(dir[i], dir[j]);
        steps = turn > 0 || (turn == 0 && dot(dir[i], dir[j]) < 0) ? p : p - m;
      }
    }
    const long long sign = steps > 0 ? 1 : -1;
    for (long long k = 1; k < std::llabs(steps); ++k) out.push_back(ring[j] + q[((sup[i] + sign * k) % m + m) % m]);
  }
  while (out.size() > 1 && out.back() == out.front()) out.pop_back();
  return out;
}

double polygon_area(const std::vector<Vec2>& q) {
  double a = 0;
  for (std::size_t i = 0, n = q.size(); i < n; ++i) a += cross(q[i], q[(i + 1) % n]);
  return 0.5 * a;
}

Status check_disk(double radius, double tolerance) {
  if (!(radius > 0) || !std::isfinite(radius) || !(tolerance > 0) || !std::isfinite(tolerance))
    return Error{ErrorKind::InvalidArgument, "a morphology radius and tolerance must be positive finite mm", {}};
  return Done{};
}

}  // namespace

namespace detail {

bool thinner_than(const std::vector<Point>& ring, double width) {
  double p = 0;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) p += distance(ring[i], ring[(i + 1) % n]);
  return 2 * std::abs(ring_area(ring)) < width * p;
}

namespace {
// Each region's area from its rings, after they changed.
void set_areas(std::vector<Region>& regions) {
  for (Region& r : regions) {
    r.area = ring_area(r.outer);
    for (const auto& h : r.holes) r.area += ring_area(h);
  }
}

// Removes the tips of spikes narrower than `width`: a vertex where the ring turns back on
// itself and the next (previous) vertex lies within `width` of the edge that came in (goes
// out). Such a spike encloses almost no area, but a dilation would grow it to the disk's size.
// With `inside` +1 (-1), only tips whose turn is to the left (right), the side the region lies
// on along every one of its rings: spikes out of the set go, cracks into it stay (cutting a
// crack's tip fills it); with 0, every tip.
void cut_spikes(std::vector<Point>& ring, double width, double inside = 0) {
  for (bool again = true; again && ring.size() > 3;) {
    again = false;
    for (std::size_t i = 0; i < ring.size() && ring.size() > 3;) {
      const std::size_t n = ring.size();
      const Point a = ring[(i + n - 1) % n], b = ring[i], c = ring[(i + 1) % n];
      const bool back = dot(b - a, c - b) < 0 && !(inside * cross(b - a, c - b) < 0);
      if (back && (distance_to_segment(c, a, b) < width || distance_to_segment(a, b, c) < width)) {
        ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i));
        again = true;
      } else {
        ++i;
      }
    }
  }
}

// Snap rounding can leave slivers thinner than a few grid steps where nearly parallel cycle
// edges meet (a convolution folds an edge back along a parallel edge of the disk polygon):
// whole regions or holes (twice the area over the perimeter below 4 grid steps), and spikes or
// cracks on a ring (a vertex where the ring turns back within 4 grid steps of itself). Harmless
// in a result, they are not between two steps: the next dilation would blow a spike or sliver
// up to the disk's size, the next erosion would bite the disk out around a crack or sliver
// hole. Cutting spikes and cracks, dropping sliver regions (before a dilation) and filling
// sliver holes (before an erosion) each move the set by less than the grid on the safe side
// or not at all for the step that follows.
void drop_slivers(std::vector<Region>& regions, bool drop_regions, bool fill_holes) {
  const double width = 4 * kGridQuantumMm;
  auto sliver = [&](const std::vector<Point>& ring) { return thinner_than(ring, width); };
  for (Region& r : regions) {
    cut_spikes(r.outer, width);
    for (auto& h : r.holes) cut_spikes(h, width);
  }
  if (drop_regions) std::erase_if(regions, [&](const Region& r) { return sliver(r.outer); });
  if (fill_holes)
    for (Region& r : regions)
      std::erase_if(r.holes, [&](const std::vector<Point>& h) { return sliver(h); });
  set_areas(regions);  // the areas after the cuts
}
}  // namespace


void cut_region_spikes(std::vector<Region>& regions, double width, bool drop_thin, bool shrink_only) {
  for (Region& r : regions) {
    // Outer rings wind one way and holes the other, so the region lies on the same side of all.
    const double inside = shrink_only ? (ring_area(r.outer) > 0 ? 1.0 : -1.0) : 0.0;
    cut_spikes(r.outer, width, inside);
    for (auto& h : r.holes) cut_spikes(h, width, inside);
    // A thin hole dropped is filled: not when the set may only shrink.
    std::erase_if(r.holes, [&](const std::vector<Point>& h) { return h.size() < 3 || (drop_thin && !shrink_only && thinner_than(h, width)); });
  }
  std::erase_if(regions, [&](const Region& r) { return r.outer.size() < 3 || (drop_thin && thinner_than(r.outer, width)); });
  set_areas(regions);
}

Expected<std::vector<Region>> closing_first_step(const std::vector<Region>& regions, const MatchedDisks& disks) {
  std::vector<std::vector<Point>> cycles;
  add_dilation_cycles(regions, disks.outer, false, cycles);
  auto grown = positive_regions(cycles);
  if (grown) drop_slivers(*grown, false, true);
  return grown;
}

Expected<std::vector<Region>> opening_first_step(const std::vector<Region>& regions, const MatchedDisks& disks) {
  std::vector<std::vector<Point>> cycles;
  add_erosion_cycles(regions, disks.outer, cycles);
  auto shrunk = positive_regions(cycles);
  if (shrunk) drop_slivers(*shrunk, true, false);
  return shrunk;
}

void add_ring_cycles(const std::vector<Region>& regions, bool reversed, std::vector<std::vector<Point>>& out) {
  auto add = [&](const std::vector<Point>& ring) {
    if (reversed) out.emplace_back(ring.rbegin(), ring.rend());
    else out.push_back(ring);
  };
  for (const Region& r : regions) {
    add(r.outer);
    for (const auto& h : r.holes) add(h);
  }
}

DiskCycles::DiskCycles(double radius, double tolerance, DiskBound bound)
    : q(disk_polygon(radius, tolerance, bound)), offset(bound == DiskBound::Inside ? 0.0 : 0.5), area(polygon_area(q)) {}
DiskCycles::DiskCycles(std::vector<Vec2> polygon) : q(std::move(polygon)), offset(0), area(polygon_area(q)) {}

namespace {
// A centrally symmetric m-gon with vertex k at angle 2πk/m and radius `radius`, its vertices
// rounded to the output grid (half of them mirrored, so rounding keeps the symmetry).
std::vector<Vec2> grid_polygon(int m, double radius) {
  std::vector<Vec2> q(m);
  auto g = [](double v) { return std::round(v / kGridQuantumMm) * kGridQuantumMm; };
  for (int k = 0; k < m / 2; ++k) {
    const double a = 2 * kPi * k / m;
    q[k] = {g(radius * std::cos(a)), g(radius * std::sin(a))};
    q[k + m / 2] = {-q[k].x, -q[k].y};
  }
  return q;
}
// For every k, the vertex of q's convex hull extreme in the direction of angle 2πk/m (the
// first one counter-clockwise among equals).
std::vector<Vec2> hull_supports(const std::vector<Vec2>& q) {
  const std::size_t m = q.size();
  std::vector<Vec2> out(m);
  for (std::size_t k = 0; k < m; ++k) {
    const double a = 2 * kPi * static_cast<double>(k) / static_cast<double>(m);
    const Vec2 u{std::cos(a), std::sin(a)};
    std::size_t best = 0;
    for (std::size_t i = 1; i < m; ++i)
      if (dot(q[i], u) > dot(q[best], u)) best = i;
    out[k] = q[best];
  }
  return out;
}
// Radius of the largest disk about the origin inside the convex polygon.
double inradius(const std::vector<Vec2>& q) {
  double d = INFINITY;
  for (std::size_t i = 0, n = q.size(); i < n; ++i) {
    const Vec2 e = q[(i + 1) % n] - q[i];
    if (length(e) > 0) d = std::min(d, cross(e, Vec2{0, 0} - q[i]) / length(e));
  }
  return d;
}
double circumradius(const std::vector<Vec2>& q) {
  double d = 0;
  for (const Vec2& v : q) d = std::max(d, length(v));
  return d;
}
std::vector<Vec2> sum(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  std::vector<Vec2> s(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) s[k] = a[k] + b[k];
  return s;
}
}  // namespace

MatchedDisks::MatchedDisks(double radius, double tolerance) {
  const int m = disk_vertex_count(radius, tolerance);
  // Inscribed, shrunk by two grid steps so rounding keeps it inside the disk.
  std::vector<Vec2> in = grid_polygon(m, radius - 2 * kGridQuantumMm), g, out;
  // The growth that makes inner + grow contain the disk: a vertex-centred m-gon contains the
  // disk once its inradius reaches the radius. On the grid a small m-gon turns digital (not
  // convex), so grow[k] is the point of the rounded polygon's convex hull extreme in the
  // direction of vertex k: consecutive points may repeat, every edge keeps its normal between
  // its ends' directions, and the vertexwise sum is the Minkowski sum. Grown further only if
  // the rounded sum does not verifiably contain the disk (with two grid steps for the tie
  // window in the convolution).
  double size = (radius + 4 * kGridQuantumMm) / std::cos(kPi / m) - (radius - 2 * kGridQuantumMm);
  for (int i = 0; i < 16; ++i, size *= 1.5) {
    g = hull_supports(grid_polygon(m, size));
    out = sum(in, g);
    if (inradius(out) >= radius + 2 * kGridQuantumMm) break;
  }
  grow_radius = circumradius(g);
  inner = DiskCycles(std::move(in));
  grow = DiskCycles(std::move(g));
  outer = DiskCycles(std::move(out));
}

// Removes every vertex where a closed chain goes out and comes back within `eps` of where it
// left (the neighbours of the vertex closer than eps), until none is left.
void cut_returns(std::vector<Point>& ring, double eps) {
  const double eps2 = eps * eps;
  auto close = [&](Point a, Point b) { return dot(a - b, a - b) <= eps2; };
  std::vector<Point> out;
  out.reserve(ring.size());
  for (const Point& p : ring) {
    while (out.size() >= 2 && close(out[out.size() - 2], p)) out.pop_back();
    out.push_back(p);
  }
  // Around the seam: the chain closes from out.back() to out.front().
  std::size_t b = 0;
  bool changed = true;
  while (changed && out.size() - b >= 4) {
    changed = false;
    if (close(out[out.size() - 2], out[b])) out.pop_back(), changed = true;            // spike at the last vertex
    else if (close(out.back(), out[b + 1])) ++b, changed = true;                      // spike at the first vertex
  }
  ring.assign(out.begin() + static_cast<std::ptrdiff_t>(b), out.end());
}

// P ⊕ Q = (outer ⊕ Q) minus, for every hole H, the points whose Q lies inside H. The
// convolution cycle of the outer ring winds positively exactly on outer ⊕ Q; that of a hole
// winds -1 exactly on H ⊖ Q, provided H cannot fit inside one copy of Q. A hole of smaller
// area than Q cannot hold a copy of Q either, so H ⊖ Q is empty and the hole simply fills:
// its cycle is left out (kept, it would wind -1 where Q swallows the whole hole).
void add_dilation_cycles(const std::vector<Region>& regions, const DiskCycles& disk, bool reversed, std::vector<std::vector<Point>>& out) {
  auto add = [&](const std::vector<Point>& ring) {
    std::vector<Point> c = convolve(ring, disk.q, disk.offset);
    if (reversed) std::reverse(c.begin(), c.end());
    if (c.size() >= 2) out.push_back(std::move(c));
  };
  for (const Region& r : regions) {
    if (r.outer.size() >= 3) add(r.outer);
    for (const auto& h : r.holes)
      if (h.size() >= 3 && -ring_area(h) >= disk.area) add(h);
  }
}

// Erosion is the complement of the dilation of the complement: the complement's boundary is
// every ring reversed, and a point is kept where the reversed convolution cycles wind at least
// once (docs/machining.md derives it with a bounding box around everything). That fails only
// where a copy of Q swallows a whole region; a region of smaller area than Q holds no copy of
// Q, so its erosion is empty and it is left out. The cycles wind at most once anywhere.
void add_erosion_cycles(const std::vector<Region>& regions, const DiskCycles& disk, std::vector<std::vector<Point>>& out) {
  for (const Region& r : regions) {
    double area = ring_area(r.outer);
    for (const auto& h : r.holes) area += ring_area(h);
    if (r.outer.size() < 3 || area < disk.area) continue;
    auto add = [&](const std::vector<Point>& ring) {
      if (ring.size() < 3) return;
      std::vector<Point> rev(ring.rbegin(), ring.rend());
      std::vector<Point> c = convolve(rev, disk.q, disk.offset);
      std::reverse(c.begin(), c.end());
      if (c.size() >= 2) out.push_back(std::move(c));
    };
    add(r.outer);
    for (const auto& h : r.holes) add(h);
  }
}

}  // namespace detail

std::vector<Vec2> disk_polygon(double radius, double tolerance, DiskBound bound) {
  const int m = disk_vertex_count(radius, tolerance);
  const double offset = bound == DiskBound::Inside ? 0.0 : 0.5;
  const double r = bound == DiskBound::Inside ? radius : radius / std::cos(kPi / m);
  std::vector<Vec2> q(m);
  for (int k = 0; k < m; ++k) {
    const double a = 2 * kPi * (k + offset) / m;
    q[k] = {r * std::cos(a), r * std::sin(a)};
    if (bound == DiskBound::Inside && k % (m / 4) == 0) {  // exactly on the axes
      const int quarter = k / (m / 4);
      q[k] = quarter == 0 ? Vec2{r, 0} : quarter == 1 ? Vec2{0, r} : quarter == 2 ? Vec2{-r, 0} : Vec2{0, -r};
    }
  }
  return q;
}

Expected<std::vector<Region>> dilate(const std::vector<Region>& regions, double radius, double tolerance, DiskBound bound) {
  const detail::CallScope arena;  // the call's medium-sized scratch (src/large_alloc.h)
  if (auto ok = check_disk(radius, tolerance); !ok) return ok.error();
  std::vector<std::vector<Point>> cycles;
  detail::add_dilation_cycles(regions, detail::DiskCycles(radius, tolerance, bound), false, cycles);
  return detail::positive_regions(cycles);
}

Expected<std::vector<Region>> erode(const std::vector<Region>& regions, double radius, double tolerance, DiskBound bound) {
  const detail::CallScope arena;  // the call's medium-sized scratch (src/large_alloc.h)
  if (auto ok = check_disk(radius, tolerance); !ok) return ok.error();
  std::vector<std::vector<Point>> cycles;
  detail::add_erosion_cycles(regions, detail::DiskCycles(radius, tolerance, bound), cycles);
  return detail::positive_regions(cycles);
}

// Both by the matched pair: the outer polygon first (containing the disk), the inner one second
// (inside it), so the closing contains the true closing and the opening lies inside the true
// opening; the pair shares vertex angles, so the second step cancels the first exactly along
// the boundary the tool reaches (morphology_cycles.h).
Expected<std::vector<Region>> closing(const std::vector<Region>& regions, double radius, double tolerance) {
  const detail::CallScope arena;  // the call's medium-sized scratch (src/large_alloc.h)
  if (auto ok = check_disk(radius, tolerance); !ok) return ok.error();
  const detail::MatchedDisks disks(radius, tolerance);
  auto grown = detail::closing_first_step(regions, disks);
  if (!grown) return grown.error();
  std::vector<std::vector<Point>> cycles;
  detail::add_erosion_cycles(*grown, disks.inner, cycles);
  // Along convex stretches the erosion goes out along each arc edge and back along an edge of
  // the inner polygon: a spike as long as a disk edge and thinner than `grow`, which snap
  // rounding can leave in the result as a needle on a ring or a region of its own (0.09 mm
  // outside a convex corner with a 1 mm bit until 2026-12-25). Cut, as the checks cut them.
  for (auto& c : cycles) detail::cut_returns(c, disks.grow_radius);
  auto closed = detail::positive_regions(cycles);
  if (!closed) return closed.error();
  // Spikes a crossing was rounded onto on their way out pass cut_returns, and snap rounding can
  // leave one as a needle region of its own (up to 2.1 um wide at its base with tol 2 um): cut
  // and dropped below 2 tol; the regions themselves joined back, so that what the cut takes
  // from a thin part of the input (fuzzed inputs have them) comes back and the closing still
  // contains them.
  detail::cut_region_spikes(*closed, 2 * tolerance, true, false);
  cycles.clear();
  detail::add_ring_cycles(*closed, false, cycles);
  detail::add_ring_cycles(regions, false, cycles);
  return detail::positive_regions(cycles);
}

Expected<std::vector<Region>> opening(const std::vector<Region>& regions, double radius, double tolerance) {
  const detail::CallScope arena;  // the call's medium-sized scratch (src/large_alloc.h)
  if (auto ok = check_disk(radius, tolerance); !ok) return ok.error();
  const detail::MatchedDisks disks(radius, tolerance);
  auto shrunk = detail::opening_first_step(regions, disks);
  if (!shrunk) return shrunk.error();
  std::vector<std::vector<Point>> cycles;
  detail::add_dilation_cycles(*shrunk, disks.inner, false, cycles);
  // The mirror image: the dilation goes out and back along concave stretches.
  for (auto& c : cycles) detail::cut_returns(c, disks.grow_radius);
  auto opened = detail::positive_regions(cycles);
  // As for the closing, but only what sticks out goes (spike tips, thin regions): the opening
  // stays inside its regions. Until 2026-12-25's offset_checks_fuzz finding, cutting the tip of
  // a crack the opening shares with a cut filled it, outside the cut.
  if (opened) detail::cut_region_spikes(*opened, 2 * tolerance, true, true);
  return opened;
}

Expected<std::vector<Region>> difference(const std::vector<Region>& a, const std::vector<Region>& b) {
  const detail::CallScope arena;  // the call's medium-sized scratch (src/large_alloc.h)
  std::vector<std::vector<Point>> cycles;
  detail::add_ring_cycles(a, false, cycles);
  detail::add_ring_cycles(b, true, cycles);
  return detail::positive_regions(cycles);
}

Expected<std::vector<Region>> intersection(const std::vector<Region>& a, const std::vector<Region>& b) {
  const detail::CallScope arena;  // the call's medium-sized scratch (src/large_alloc.h)
  std::vector<std::vector<Point>> cycles;
  detail::add_ring_cycles(a, false, cycles);
  detail::add_ring_cycles(b, false, cycles);
  return detail::positive_regions(cycles, 2);
}

double distance_to_boundary(const Region& region, Point p) {
  double d2 = INFINITY;  // squared: one square root, not one per edge
  auto ring_distance = [&](const std::vector<Point>& ring) {
    for (std::size_t i = 0, n = ring.size(); i < n; ++i) d2 = std::min(d2, squared_distance_to_segment(p, ring[i], ring[(i + 1) % n]));
  };
  ring_distance(region.outer);
  for (const auto& h : region.holes) ring_distance(h);
  return std::sqrt(d2);
}

bool contains(const Region& region, Point p) { return detail::inside_region(region, p) || distance_to_boundary(region, p) == 0; }

InscribedCircle largest_inscribed_circle(const Region& region, double precision) {
  Box box;
  for (const Point& p : region.outer) box.add(p);
  if (box.empty()) return {};
  // The distance d to the boundary, signed by the side p is on (as contains() decides it).
  auto with_side = [&](Point p, double d) { return detail::inside_region(region, p) || d == 0 ? d : -d; };
  // A child cell's centre lies `o` from its parent's, so its distance to the boundary is at most
  // |d_parent| + o: only edges that close can be nearest (the same minimum, found through a
  // grid of the edges), and when |d_parent| > o the centre is on the parent's side.
  struct Edge {
    Point a, b;
  };
  detail::LargeVector<Edge> edges;
  double length = 0;
  auto add_ring = [&](const std::vector<Point>& ring) {
    for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
      edges.push_back({ring[i], ring[(i + 1) % n]});
      length += distance(ring[i], ring[(i + 1) % n]);
    }
  };
  add_ring(region.outer);
  for (const auto& h : region.holes) add_ring(h);
  const double mean = edges.empty() ? 0 : length / static_cast<double>(edges.size());
  const double cell = std::max({2 * mean, std::sqrt(std::abs(ring_area(region.outer))) / 4, 1e-6});
  const detail::SegmentGrid<Edge> grid(std::move(edges), cell);
  auto child_distance = [&](Point p, double parent_d, double offset) {
    const double reach = (std::abs(parent_d) + offset) * (1 + 1e-12) + 1e-12;
    double d;
    if (reach / cell > 16) {  // a wide query: every edge is as quick
      d = distance_to_boundary(region, p);
    } else {
      double d2 = INFINITY;
      grid.near(p, p, reach, [&](std::uint32_t k) { d2 = std::min(d2, squared_distance_to_segment(p, grid.segs()[k].a, grid.segs()[k].b)); });
      d = std::sqrt(d2);
    }
    if (std::abs(parent_d) > offset * (1 + 1e-9) + 1e-12) return parent_d > 0 ? d : -d;
    return with_side(p, d);
  };
  struct Cell {
    Point c;
    double half, d, potential;
  };
  auto cell_at = [](Point c, double half, double d) { return Cell{c, half, d, d + half * 1.4142135623730951}; };
  auto make = [&](Point c, double half) { return cell_at(c, half, with_side(c, distance_to_boundary(region, c))); };
  auto less = [](const Cell& a, const Cell& b) { return a.potential < b.potential; };
  std::priority_queue<Cell, std::vector<Cell>, decltype(less)> todo(less);
  const double size = std::max(std::min(box.width(), box.height()), 1e-9);
  for (double x = box.min_x; x < box.max_x + 1e-12; x += size)
    for (double y = box.min_y; y < box.max_y + 1e-12; y += size) todo.push(make({x + size / 2, y + size / 2}, size / 2));
  // Start from the centroid of the outer ring's vertices, and the best first-level cell.
  Point centroid{0, 0};
  for (const Point& p : region.outer) centroid = centroid + (1.0 / static_cast<double>(region.outer.size())) * (p - Point{0, 0});
  Cell best = make(centroid, 0);
  for (int budget = 20000; !todo.empty() && budget > 0; --budget) {
    const Cell c = todo.top();
    todo.pop();
    if (c.d > best.d) best = c;
    if (c.potential - best.d <= precision) break;  // nothing left can beat the best by more
    const double h = c.half / 2;
    for (int dx = -1; dx <= 1; dx += 2)
      for (int dy = -1; dy <= 1; dy += 2) {
        const Point q{c.c.x + dx * h, c.c.y + dy * h};
        todo.push(cell_at(q, h, child_distance(q, c.d, distance(q, c.c))));
      }
  }
  return {best.c, std::max(best.d, 0.0)};
}

}  // namespace kerf
