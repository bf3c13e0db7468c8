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
  std::vector<Vec2> q;  ///< counter-clockwise
  double offset;        ///< vertex k of q is at angle 2π (k + offset) / |q|
  double area;
};

/// The regions' own rings as cycles (winding 1 inside each region), or reversed (-1).
void add_ring_cycles(const std::vector<Region>& regions, bool reversed, std::vector<std::vector<Point>>& out);

/// Cycles whose winding number is >= 1 exactly on regions ⊕ q (and >= 0 everywhere); with
/// `reversed`, <= -1 there and <= 0 everywhere.
void add_dilation_cycles(const std::vector<Region>& regions, const DiskCycles& disk, bool reversed, std::vector<std::vector<Point>>& out);

/// Cycles whose winding number is 1 exactly on regions ⊖ q and <= 0 elsewhere.
void add_erosion_cycles(const std::vector<Region>& regions, const DiskCycles& disk, std::vector<std::vector<Point>>& out);

}  // namespace kerf::detail
