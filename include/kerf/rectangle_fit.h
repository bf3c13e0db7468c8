// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file rectangle_fit.h
/// Does a shape fit a W × H rectangle in some rotation, and how tightly? The least scale over
/// all rotations, found exactly over the convex hull's support intervals (rotating calipers),
/// not by sampling angles: the stock check of `check_machinability` and its split suggestion,
/// and later the nesting of pieces onto sheets. docs/machining.md ("oversize").

#include <kerf/geometry.h>

#include <span>
#include <vector>

namespace kerf {

/// The convex hull of the points, counter-clockwise from the lowest-left point, without
/// collinear or repeated vertices (Andrew's monotone chain). Fewer than 3 points come back
/// when all points are collinear (the two ends) or equal (one).
std::vector<Point> convex_hull(std::vector<Point> points);

/// How a shape fits a W × H rectangle in its best rotation.
struct RectangleFit {
  /// min over rotations θ of max(w(θ) / W, h(θ) / H), where w(θ) and h(θ) are the shape's
  /// extents along u = (cos θ, sin θ) and v = (−sin θ, cos θ): the shape fits exactly when
  /// scale ≤ 1, and scale × (W, H) is the smallest rectangle of these proportions it fits.
  double scale = 0;
  double angle = 0;  ///< a rotation θ in [0, π) attaining `scale` (the W side along u)
  bool fits() const { return scale <= 1; }
};

/// The best rotation of the convex hull `hull` (as `convex_hull` returns it) in a W × H
/// rectangle, W and H positive. Exact up to rounding: between two consecutive angles at which a
/// support vertex changes (an edge's normal meets u or v), each extent is a sinusoid, positive,
/// hence concave, so max(w/W, h/H) is least at an interval's end or where the two cross; every
/// such angle is evaluated. O(k log k) for k hull vertices.
RectangleFit fit_rectangle(std::span<const Point> hull, double W, double H);

/// fit_rectangle(hull, W, H).fits(), answered without the rotating calipers where a bound
/// settles it: the hull fits when its axis-aligned box does (θ = 0, which fit_rectangle always
/// evaluates), and not when its area exceeds W × H or its extent along an axis or a diagonal
/// exceeds the rectangle's diagonal (with margins far above rounding).
bool fits_rectangle(std::span<const Point> hull, double W, double H);

}  // namespace kerf
