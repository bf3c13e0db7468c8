// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Convolution cycles of dilations and erosions, so callers can combine several morphology
// operations in one positive-winding planar map (see morphology.cpp). Private to src/.

#include <kerf/morphology.h>

#include <vector>

namespace kerf::detail {

/// The polygon standing in for a disk, with what the cycle builders need.
struct DiskCycles {
  DiskCycles(double radius, double tolerance, DiskBound bound);
  explicit DiskCycles(std::vector<Vec2> polygon);  ///< vertex k at angle 2πk/|polygon|
  DiskCycles() = default;
  std::vector<Vec2> q;  ///< counter-clockwise
  double offset = 0;    ///< vertex k of q is at angle 2π (k + offset) / |q|
  double area = 0;
};

/// Three polygons on the output grid with the same vertex angles (vertex k at 2πk/m), for
/// closings and openings whose two steps cancel exactly along the boundary: `inner` lies
/// inside the disk, `outer = inner + grow` (vertexwise, hence a Minkowski sum) contains it,
/// and `grow` is the small polygon left over. Translating an edge by outer[k] and back by
/// inner[k] moves it by grow[k] exactly, so where the boundary is reachable the second map
/// only sees its own edges again instead of folds around every convex corner.
struct MatchedDisks {
  MatchedDisks(double radius, double tolerance);
  DiskCycles inner, grow, outer;
  double grow_radius = 0;  ///< circumradius of `grow`: the strip the pair leaves along the boundary
};

/// The first step of a matched closing (dilation by `outer`) or opening (erosion by `outer`),
/// cleaned for the second step (slivers and spikes thinner than the grid, morphology.cpp): the one place the closing, the
/// opening and the checks that combine the second step with another map take it from.
Expected<std::vector<Region>> closing_first_step(const std::vector<Region>& regions, const MatchedDisks& disks);
Expected<std::vector<Region>> opening_first_step(const std::vector<Region>& regions, const MatchedDisks& disks);

/// The regions' own rings as cycles (winding 1 inside each region), or reversed (-1).
void add_ring_cycles(const std::vector<Region>& regions, bool reversed, std::vector<std::vector<Point>>& out);

/// Cycles whose winding number is >= 1 exactly on regions ⊕ q (and >= 0 everywhere); with
/// `reversed`, <= -1 there and <= 0 everywhere.
void add_dilation_cycles(const std::vector<Region>& regions, const DiskCycles& disk, bool reversed, std::vector<std::vector<Point>>& out);

/// Cycles whose winding number is 1 exactly on regions ⊖ q and <= 0 elsewhere.
void add_erosion_cycles(const std::vector<Region>& regions, const DiskCycles& disk, std::vector<std::vector<Point>>& out);

/// Removes every vertex where the closed chain goes out and comes back within `eps` of where it
/// left (the vertex's neighbours closer than eps), repeatedly: the spikes an erosion walks out
/// and back along convex stretches (docs/machining.md). The winding number changes only on
/// triangles thinner than eps.
void cut_returns(std::vector<Point>& ring, double eps);

/// Removes from the regions' rings every vertex where the ring turns back and a neighbour lies
/// within `width` of the other edge, repeatedly (spikes thinner than `width`, however many
/// vertices they have on the way out); rings left with fewer than 3 vertices go, and with
/// `drop_thin` so do rings thinner than `width` (twice the area over the perimeter; a region
/// whose outer ring goes goes with its holes); the areas are recomputed. With `shrink_only` the
/// set only loses points: only tips of spikes out of it are cut (a crack's tip, cut, would fill
/// the crack) and thin holes stay. A second step's spike whose way out has a vertex the way
/// back does not (a crossing rounded onto it) passes `cut_returns`, and snap rounding can leave
/// one as a region of its own.
void cut_region_spikes(std::vector<Region>& regions, double width, bool drop_thin, bool shrink_only);

/// Whether the ring is thinner than `width`: twice its area over its perimeter.
bool thinner_than(const std::vector<Point>& ring, double width);

}  // namespace kerf::detail
