// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file morphology.h
/// Exact-topology morphology of polygonal regions by a round tool: dilation, erosion, closing,
/// opening and difference. The disk is replaced by a regular polygon that either lies inside it
/// or contains it, chosen per operation so that every result errs on a stated side; the
/// topology (which pieces touch, split or vanish) is then decided exactly by the planar map.
/// docs/machining.md has the method and the error bounds.

#include <kerf/error.h>
#include <kerf/geometry.h>

#include <vector>

namespace kerf {

/// A polygon with holes on the grid (valid as doubles): `outer` counter-clockwise (positive
/// area), holes clockwise, rings simple and without a repeated first vertex.
struct Region {
  std::vector<Point> outer;
  std::vector<std::vector<Point>> holes;
  double area = 0;  ///< mm², outer minus holes
};

/// Which polygon stands in for the disk of radius r.
enum class DiskBound {
  Inside,   ///< a regular polygon inscribed in the disk (the result is never larger than with the disk)
  Outside,  ///< a regular polygon circumscribing the disk (never smaller)
};

/// The regular polygon used for a disk of `radius` with `tolerance` (mm): its vertex count is a
/// multiple of 4 such that it differs from the disk by at most `tolerance` in Hausdorff
/// distance; vertices are centred on the axes for Inside and edges for Outside, so offsets of
/// axis-parallel edges are exactly `radius` either way. At most 4096 vertices.
std::vector<Vec2> disk_polygon(double radius, double tolerance, DiskBound bound);

/// Minkowski sum of the regions (taken together, overlaps allowed) with the disk polygon.
/// With Outside the result contains the true dilation and lies within `tolerance` of it; with
/// Inside it is contained in it, within `tolerance`. InvalidArgument for a radius or tolerance
/// that is not positive and finite.
Expected<std::vector<Region>> dilate(const std::vector<Region>& regions, double radius, double tolerance, DiskBound bound);

/// Minkowski difference (points whose disk lies inside the regions). With Inside the result
/// contains the true erosion; with Outside it is contained in it; within `tolerance` either way.
Expected<std::vector<Region>> erode(const std::vector<Region>& regions, double radius, double tolerance, DiskBound bound);

/// What a round end mill of `radius` leaves when it profiles outside the regions: erode(dilate).
/// Conservative for machinability: contains the true closing (and the regions) and lies inside
/// the closing by a disk 2 × tolerance larger, so material the tool cannot remove is never
/// missed. Where a gap is within 2 × tolerance of the tool's width the two closings, and so the
/// result and the true one, can differ by much more than 2 × tolerance (the fill of a slot the
/// tool just fits). Spikes and needle regions thinner than 2 × tolerance that the polygonal
/// second step leaves along convex stretches are cut (docs/machining.md).
Expected<std::vector<Region>> closing(const std::vector<Region>& regions, double radius, double tolerance);

/// The parts of the regions that a disk of `radius` can sweep while staying inside: dilate(erode).
/// Conservative for fragility checks: contained in the true opening and containing the opening
/// by a disk 2 × tolerance larger (the same caveat at parts within 2 × tolerance of the disk's
/// width), so thin parts are never missed; spikes thinner than 2 × tolerance are cut.
Expected<std::vector<Region>> opening(const std::vector<Region>& regions, double radius, double tolerance);

/// Points in `a` and not in `b`, exact on the grid. The regions of `a` must not overlap each
/// other (those of `b` may).
Expected<std::vector<Region>> difference(const std::vector<Region>& a, const std::vector<Region>& b);

/// Points in both `a` and `b`, exact on the grid; the regions within each must not overlap.
Expected<std::vector<Region>> intersection(const std::vector<Region>& a, const std::vector<Region>& b);

/// Largest disk inside the region (pole of inaccessibility), found by a best-first quadtree
/// search that stops when no unexplored cell can beat the best found by more than `precision`.
struct InscribedCircle {
  Point centre;
  double radius = 0;
};
InscribedCircle largest_inscribed_circle(const Region& region, double precision);

/// Distance from `p` to the nearest boundary point of the region (any ring).
double distance_to_boundary(const Region& region, Point p);

/// True when `p` lies in the region's interior or on its boundary.
bool contains(const Region& region, Point p);

}  // namespace kerf
