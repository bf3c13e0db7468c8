// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file preview.h
/// SVG previews for people: what kerf read and what it made of it, drawn in mm.

#include <kerf/art.h>
#include <kerf/fabricate.h>
#include <kerf/file.h>
#include <kerf/flatten.h>

#include <string>

namespace kerf {

/// An SVG document (width/height in mm, viewBox in mm) with one layer showing the art's Bézier
/// curves in their stroke colour and one showing the flattened polylines, with their vertices
/// marked when there are few enough to see. Layers are `<g>` with `id` and inkscape layer
/// attributes so editors show them as layers.
std::string flatten_preview_svg(const Art& art, const Linework& lines);

/// The drawing as kerf read it, as plain SVG: the art's viewport in mm (width/height in mm and
/// viewBox "0 0 w h"), one path per shape in paint order with its exact Béziers in mm (transforms,
/// units, <use> and style sheets resolved), its fill with fill-opacity and fill-rule, its stroke
/// with stroke-opacity and width, and `data-shape` naming it. An implied closing line is left out,
/// as SVG draws it (the fill closes the subpath; the stroke does not). Rendered, it looks as the
/// input does wherever kerf read it fully: tests/render_test.cpp checks that against librsvg.
std::string art_svg(const Art& art);

/// The fabrication sheet: one path per piece (attributes `id="piece-N"`, `data-piece`,
/// `data-curves` with the bounding art curve ids), filled with the piece's colour (light grey
/// when unfilled), holes as even-odd subpaths; with `curves`, rings are written as trimmed
/// Béziers (`piece_curves`) instead of polygons. A second layer draws what sanitize removed,
/// then come the cuts (`id="cut-K"` for `fab.cuts[K]`), findings (each mark with `data-issue`,
/// its index in the report's `issues`: the offsets' first, then the checks'), junctions. The
/// page is the art's (its viewport from the origin and its control bounds, with everything
/// drawn), its origin (0, 0) or on the output grid below it, so that read back in mm the
/// polygons of pieces and cuts are the very doubles of the result (moved by whole grid steps
/// where the origin is not (0, 0)).
std::string fab_svg(const FabResult& fab, bool curves);
/// The same document sent to `sink` a piece at a time as it is made (about a megabyte each, at
/// element boundaries): the whole text is never in memory. Byte-identical to the string.
void fab_svg(const FabResult& fab, bool curves, const TextSink& sink);

/// The artist's drawing annotated with the machinability findings: every art curve, and over
/// it each issue's responsible curve stretches (`data-issue` as in fab_svg, `data-kind`,
/// `data-piece`, `data-curve`, `data-t0`, `data-t1`, coloured by severity, with a <title>
/// describing the finding) and a marker at the issue's location.
std::string art_issues_svg(const FabResult& fab);
/// The same, to `sink` a piece at a time (as fab_svg's).
void art_issues_svg(const FabResult& fab, const TextSink& sink);

}  // namespace kerf
