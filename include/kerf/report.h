// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file report.h
/// Machine-readable JSON reports. Coordinates are in mm; doubles are written in their shortest
/// round-trip form, so reading a report back gives the very numbers kerf computed. Output is
/// deterministic: the same input gives byte-identical JSON.

#include <kerf/art.h>
#include <kerf/fabricate.h>
#include <kerf/file.h>
#include <kerf/flatten.h>

#include <string>

namespace kerf {

/// The `kerf flatten` report:
/// `{"units":"mm","tolerance":T,"width":W,"height":H,"curves":[{"id","shape","closed","stroke",
/// "fill","fill_rule","stroke_width","segments":[{"kind":"line|quad|cubic","points":[[x,y],..]}],
/// "polyline":[[x,y],..],"provenance":[[segment,t],..]}],"warnings":[{"code","message","line",
/// "column","element"}],"stats":{..}}`. Colours are "#rrggbb[aa]" or null for none.
std::string flatten_report_json(const Art& art, const Linework& lines);

/// The `kerf fab` report: `{"units":"mm","pieces":[{"id","area","fill","curves":[ids],
/// "outer":[[x,y],..],"holes":[[[x,y],..]],"runs":[{"ring","curve","t0","t1"}],
/// "cuts":[{"outer","holes","area"}] (with fit offsets)}],
/// "removed":[{"kind","at","size","width","merged","curves"}],
/// "junctions":[{"id","kind","curves","at","to","distance"}],"snap_borderline":[[x,y],..],
/// "issues":[{"kind","severity","piece","at","measured","limit"}],"warnings":[..],
/// "stats":{"curves","segments","vertices","edges","faces","pieces","crossings","timings_ms":{..}}}`.
/// Curves are named by their ids; t0/t1 are normalised curve parameters (see EdgeSource).
std::string fab_report_json(const FabResult& fab);
/// The same report sent to `sink` a piece at a time as it is made (about a megabyte each, between
/// pieces): the whole text is never in memory. Byte-identical to the string.
void fab_report_json(const FabResult& fab, const TextSink& sink);

/// A warning as a one-line message: "warning[code]: message (line L, column C)".
std::string describe(const Warning& w);

}  // namespace kerf
