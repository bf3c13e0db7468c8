// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The fab job's JSON report read back with an independent, strict parser (nlohmann-json): it
// must parse, and give every piece's id, area and rings, every cut's rings and area, every
// issue's numbers and curve stretches and the compensated cuts as the very doubles of the
// result. Used by tests/report_test.cpp and fuzz/fab_fuzz.cpp.

#include <kerf/fabricate.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace kerf::test {

namespace report_check_detail {

// A number read back: the same double, or null for a value that is not finite.
inline bool same_number(const nlohmann::json& j, double v) {
  if (!std::isfinite(v)) return j.is_null();
  return j.is_number() && j.get<double>() == v;
}

inline bool same_ring(const nlohmann::json& j, const std::vector<Point>& ring) {
  if (!j.is_array() || j.size() != ring.size()) return false;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const auto& p = j[i];
    if (!p.is_array() || p.size() != 2 || !same_number(p[0], ring[i].x) || !same_number(p[1], ring[i].y)) return false;
  }
  return true;
}

inline bool same_rings(const nlohmann::json& outer, const nlohmann::json& holes, const std::vector<Point>& o,
                       const std::vector<std::vector<Point>>& h) {
  if (!same_ring(outer, o) || !holes.is_array() || holes.size() != h.size()) return false;
  for (std::size_t k = 0; k < h.size(); ++k)
    if (!same_ring(holes[k], h[k])) return false;
  return true;
}

}  // namespace report_check_detail

/// Problems found reading `json` (fab_report_json(f)) back; empty when it gives f's pieces,
/// cuts (listed under their piece, in the order of f.cuts), issues and compensated cuts exactly.
inline std::vector<std::string> check_report_reads_back(const FabResult& f, const std::string& json, const std::string& what = "") {
  using report_check_detail::same_number;
  using report_check_detail::same_rings;
  std::vector<std::string> problems;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json);  // strict: throws on invalid UTF-8 or syntax
  } catch (const std::exception& e) {
    problems.push_back(what + ": the report does not parse: " + e.what());
    return problems;
  }
  const auto& pieces = j["pieces"];
  if (!pieces.is_array() || pieces.size() != f.pieces.size()) {
    problems.push_back(what + ": the report lists other pieces than the result");
    return problems;
  }
  std::size_t cut = 0;
  for (std::size_t k = 0; k < f.pieces.size(); ++k) {
    const Piece& p = f.pieces[k];
    const auto& jp = pieces[k];
    const std::string at = what + ": piece " + std::to_string(p.id);
    if (!jp["id"].is_number_unsigned() || jp["id"].get<std::uint64_t>() != p.id) problems.push_back(at + ": id");
    if (!same_number(jp["area"], p.area)) problems.push_back(at + ": area");
    if (!same_rings(jp["outer"], jp["holes"], p.outer, p.holes)) problems.push_back(at + ": rings read back other than written");
    if (jp.contains("cuts")) {
      for (const auto& jc : jp["cuts"]) {
        if (cut >= f.cuts.size() || f.cuts[cut].piece != p.id) {
          problems.push_back(at + ": a cut the result does not have");
          return problems;
        }
        const Cut& c = f.cuts[cut++];
        if (!same_rings(jc["outer"], jc["holes"], c.outer, c.holes) || !same_number(jc["area"], c.area))
          problems.push_back(at + ": cut " + std::to_string(cut - 1) + " reads back other than written");
      }
    }
    if (!jp.contains("cuts") && !f.cuts.empty()) problems.push_back(at + ": no cuts listed");
  }
  if (cut != f.cuts.size()) problems.push_back(what + ": " + std::to_string(cut) + " of " + std::to_string(f.cuts.size()) + " cuts listed");
  // Issues: the offsets' then the checks', each with its kind, piece, place and numbers, and
  // every responsible curve stretch by id and parameters.
  const auto& issues = j["issues"];
  if (!issues.is_array() || issues.size() != f.issues.size() + f.machining.issues.size()) {
    problems.push_back(what + ": the report lists other issues than the result");
    return problems;
  }
  auto same_issue = [&](const nlohmann::json& ji, const std::string& kind, std::uint32_t piece, Point at, double measured, double limit) {
    return ji["kind"] == kind && ji["piece"].is_number_unsigned() && ji["piece"].get<std::uint64_t>() == piece && ji["at"].is_array() &&
           ji["at"].size() == 2 && same_number(ji["at"][0], at.x) && same_number(ji["at"][1], at.y) &&
           same_number(ji["measured"], measured) && same_number(ji["limit"], limit);
  };
  for (std::size_t k = 0; k < f.issues.size(); ++k) {
    const OffsetIssue& is = f.issues[k];
    if (!same_issue(issues[k], is.kind, is.piece, is.at, is.measured, is.limit)) problems.push_back(what + ": offset issue " + std::to_string(k) + " reads back other than written");
  }
  for (std::size_t k = 0; k < f.machining.issues.size(); ++k) {
    const MachiningIssue& is = f.machining.issues[k];
    const auto& ji = issues[f.issues.size() + k];
    bool same = same_issue(ji, is.kind, is.piece, is.at, is.measured, is.limit) && ji["curves"].is_array() && ji["curves"].size() == is.curves.size();
    for (std::size_t c = 0; same && c < is.curves.size(); ++c) {
      const auto& jc = ji["curves"][c];
      same = jc["curve"] == f.art.curves[is.curves[c].curve].id && same_number(jc["t0"], is.curves[c].t0) && same_number(jc["t1"], is.curves[c].t1);
    }
    if (!same) problems.push_back(what + ": machining issue " + std::to_string(k) + " (" + is.kind + ") reads back other than written");
  }
  // Compensated cuts, written when some compensation was reported.
  if (j.contains("machining") && !j["machining"]["compensated_cuts"].empty()) {
    const auto& jc = j["machining"]["compensated_cuts"];
    bool same = jc.is_array() && jc.size() == f.machining.compensated.size();
    for (std::size_t k = 0; same && k < jc.size(); ++k) {
      const Cut& c = f.machining.compensated[k];
      same = same_rings(jc[k]["outer"], jc[k]["holes"], c.outer, c.holes) && same_number(jc[k]["area"], c.area) &&
             jc[k]["piece"].is_number_unsigned() && jc[k]["piece"].get<std::uint64_t>() == c.piece;
    }
    if (!same) problems.push_back(what + ": the compensated cuts read back other than written");
  }
  return problems;
}

}  // namespace kerf::test
