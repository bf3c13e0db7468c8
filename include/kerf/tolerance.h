// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file tolerance.h
/// Every default tolerance and input limit in kerf, in one place, with its meaning.
/// All lengths are millimetres. See docs/robustness.md for where each one applies.

#include <cstddef>

namespace kerf {

/// Default flattening tolerance: the Hausdorff distance between each curve and its polyline is at
/// most this (docs/flatten.md). 1 µm is a twentieth of a good CNC router's repeatability.
inline constexpr double kDefaultFlattenToleranceMm = 0.001;

/// Smallest flattening tolerance accepted, relative to the drawing's largest coordinate:
/// below it double rounding in the flattener itself could exceed the tolerance.
inline constexpr double kMinRelativeFlattenTolerance = 1e-12;

/// Default bound on the distance between an SVG elliptical arc and the cubic Béziers that
/// replace it when it is read (docs/svg.md). 0.1 µm: negligible next to flattening.
inline constexpr double kDefaultArcToleranceMm = 1e-4;

/// Largest |coordinate| of any point of the art, in mm (about 1 km). Beyond it a document is
/// rejected as InvalidInput: coordinates must fit the exact stages' bit budget
/// (docs/robustness.md).
inline constexpr double kMaxCoordinateMm = 1048576.0;  // 2^20

/// Default gap closed by snapping (mm): ends of strokes that stop this short of another stroke
/// are joined, and slivers narrower than this are merged. A tenth of a millimetre is below what a
/// 1/8" end mill resolves and well above the flattening tolerance (flatten < gap / 2).
inline constexpr double kDefaultGapMm = 0.1;

/// Grid step of the planar map, in mm (2^-20 mm, about 1 nm). Polyline vertices and crossings
/// are snap-rounded to it, moving them by at most ~0.7 nm (edges ~1.6 nm); on this grid every
/// coordinate within kMaxCoordinateMm is an integer below 2^40, so exact predicates fit in 128-bit
/// integers (docs/planar_map.md).
inline constexpr double kGridQuantumMm = 1.0 / 1048576.0;

/// Input limits for the SVG reader; each is a LimitExceeded error when passed.
inline constexpr std::size_t kMaxSvgBytes = 64u << 20;        ///< 64 MiB of SVG text
inline constexpr std::size_t kMaxSvgElements = 1'000'000;     ///< XML elements in the document
inline constexpr std::size_t kMaxArtSegments = 10'000'000;    ///< Bézier segments after <use>
inline constexpr int kMaxSvgDepth = 256;                      ///< element nesting, <use> included

/// Polyline vertices `flatten` may make (LimitExceeded past it): a few huge circles at a fine
/// tolerance would otherwise ask for hundreds of millions (10,000 circles of radius up to 500 m
/// at 1 µm: ~5 GB before running out of memory). The corpus's most is 441,627.
inline constexpr std::size_t kMaxPolylineVertices = 10'000'000;

/// Work limits of the planar map (PlanarMapOptions), each a LimitExceeded error when passed: what
/// keeps a soup of long crossing segments (n² crossings) from taking unbounded time and memory
/// (about 0.5 kB and 6 µs per crossing on the test machine). Real drawings stay far below:
/// the corpus's most is documented in docs/planar_map.md ("Limits").
inline constexpr std::size_t kMaxMapCrossings = 2'000'000;         ///< proper crossings between chords
inline constexpr std::size_t kMaxMapCandidatePairs = 20'000'000;   ///< chord pairs with overlapping boxes
inline constexpr std::size_t kMaxMapFragments = 20'000'000;        ///< fragments made by (iterated) snap rounding

}  // namespace kerf
