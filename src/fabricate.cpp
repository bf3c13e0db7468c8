// SPDX-License-Identifier: GPL-3.0-or-later
#include <kerf/fabricate.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace kerf {
namespace {

class Stopwatch {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

Expected<FabResult> run(Art art, const FabOptions& o, Stopwatch& sw, FabResult r) {
  // sanitize takes a threshold it cannot compare with (NaN) for none at all; the job refuses it.
  const SanitizeOptions& t = o.sanitize;
  for (const double v : {t.min_area_mm2, t.min_width_mm, t.sliver_width_mm})
    if (!(v >= 0) || !std::isfinite(v))
      return Error{ErrorKind::InvalidArgument, "the sanitize thresholds (minimum area, width and sliver width) must be finite and not negative", {}};
  r.art = std::move(art);
  auto lines = flatten(r.art, o.flatten_tolerance_mm);
  if (!lines) return lines.error();
  r.timings_ms.emplace_back("flatten", sw.lap());
  // A vetoed id that blocked nothing is most likely a typo or an id from another drawing: said.
  // Junction v was vetoed exactly when the run without v in the list infers it (snap is
  // deterministic, and up to v both runs are the same), so each veto costs one more snap.
  std::vector<std::string> unmatched;
  if (!o.snap.veto.empty()) {
    std::vector<std::string> ids = o.snap.veto;
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    for (const std::string& v : ids) {
      SnapOptions without = o.snap;
      std::erase(without.veto, v);
      auto trial = snap(*lines, without);
      if (!trial) return trial.error();
      if (std::none_of(trial->junctions.begin(), trial->junctions.end(), [&](const Junction& j) { return j.id == v; }))
        unmatched.push_back(v);
    }
  }
  auto snapped = snap(std::move(*lines), o.snap);
  if (!snapped) return snapped.error();
  for (const std::string& v : unmatched)
    r.warnings.push_back({"veto-unmatched", "vetoed junction '" + v + "' is not one this drawing infers at this gap, so it blocked nothing (ids are "
                                            "the kind and the open end's position in mm, as a report's junctions list them)", {}});
  r.lines = std::move(snapped->lines);
  r.junctions = std::move(snapped->junctions);
  r.snap_borderline = std::move(snapped->borderline);
  if (!r.snap_borderline.empty()) {
    const Point p = r.snap_borderline.front();
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "%zu open end%s measured within a grid step (1 nm) of the snapping gap (%g mm), the first at (%.3f, %.3f) mm: "
                  "rounding decides whether %s joined, so the drawing turned, moved or rescaled can give other pieces; "
                  "the drawing has gaps exactly this wide: a gap clearly below or above them settles it",
                  r.snap_borderline.size(), r.snap_borderline.size() == 1 ? " was" : "s were", o.snap.gap_mm, p.x, p.y,
                  r.snap_borderline.size() == 1 ? "it is" : "they are");
    r.warnings.push_back({"snap-borderline", buf, {}});
  }
  r.timings_ms.emplace_back("snap", sw.lap());
  auto map = build_planar_map(r.lines, o.map, &r.map_stats);
  if (!map) return map.error();
  r.timings_ms.emplace_back("planar_map", sw.lap());
  SanitizeOptions so = o.sanitize;
  so.sliver_width_mm = std::max(so.sliver_width_mm, o.snap.gap_mm);
  Sanitized s = sanitize(std::move(map).value(), so);
  r.map = std::move(s.map);
  r.removed = std::move(s.removed);
  r.timings_ms.emplace_back("sanitize", sw.lap());
  r.pieces = extract_pieces(r.map, r.art, r.lines, o.pieces, r.removed);
  r.timings_ms.emplace_back("pieces", sw.lap());
  if (o.fit) {
    auto off = offset_pieces(r.pieces, o.offset);
    if (!off) return off.error();
    r.cuts = std::move(off->cuts);
    r.issues = std::move(off->issues);
    r.timings_ms.emplace_back("offset", sw.lap());
    // Every run validates its own output; what validation finds is reported, never hidden.
    const OffsetReport rep = validate_offsets(r.pieces, r.cuts, o.offset.fit_mm, o.offset.threads);
    r.issues.insert(r.issues.end(), rep.issues.begin(), rep.issues.end());
    r.timings_ms.emplace_back("validate", sw.lap());
  }
  if (o.check) {
    CheckOptions co = o.checks;
    if (o.fit) co.fit_mm = o.offset.fit_mm;
    // With a fit the machine cuts the offsets (none for a piece that vanished), else the pieces.
    auto rep = check_machinability(r.art, r.pieces, o.fit ? r.cuts : outline_cuts(r.pieces), o.tool, o.stock, co);
    if (!rep) return rep.error();
    r.machining = std::move(rep).value();
    r.timings_ms.emplace_back("checks", sw.lap());
  }
  return r;
}

}  // namespace

Expected<FabResult> fabricate(std::string_view svg_text, const FabOptions& options) {
  Stopwatch sw;
  auto art = read_svg(svg_text, options.svg);
  if (!art) return art.error();
  FabResult r;
  r.timings_ms.emplace_back("read", sw.lap());
  return run(std::move(art).value(), options, sw, std::move(r));
}

Expected<FabResult> fabricate(Art art, const FabOptions& options) {
  Stopwatch sw;
  return run(std::move(art), options, sw, FabResult{});
}

}  // namespace kerf
