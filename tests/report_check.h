// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The fab job's JSON report read back with an independent, strict parser (nlohmann-json): it
// must parse, and give every piece's id, area and rings and every cut's rings and area as the
// very doubles of the result. Used by tests/report_test.cpp and fuzz/fab_fuzz.cpp.

#include <kerf/fabricate.h>

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace kerf::test {

namespace report_check_detail {

inline bool same_ring(const nlohmann::json& j, const std::vector<Point>& ring) {
  if (!j.is_array() || j.size() != ring.size()) return false;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const auto& p = j[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) return false;
    if (p[0].get<double>() != ring[i].x || p[1].get<double>() != ring[i].y) return false;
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

/// Problems found reading `json` (fab_report_json(f)) back; empty when it gives f's pieces and
/// cuts exactly (cuts are listed under their piece, in the order of f.cuts).
inline std::vector<std::string> check_report_reads_back(const FabResult& f, const std::string& json, const std::string& what = "") {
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
    if (!jp["area"].is_number() || jp["area"].get<double>() != p.area) problems.push_back(at + ": area");
    if (!same_rings(jp["outer"], jp["holes"], p.outer, p.holes)) problems.push_back(at + ": rings read back other than written");
    if (jp.contains("cuts")) {
      for (const auto& jc : jp["cuts"]) {
        if (cut >= f.cuts.size() || f.cuts[cut].piece != p.id) {
          problems.push_back(at + ": a cut the result does not have");
          return problems;
        }
        const Cut& c = f.cuts[cut++];
        if (!same_rings(jc["outer"], jc["holes"], c.outer, c.holes) || !jc["area"].is_number() || jc["area"].get<double>() != c.area)
          problems.push_back(at + ": cut " + std::to_string(cut - 1) + " reads back other than written");
      }
    }
    if (!jp.contains("cuts") && !f.cuts.empty()) problems.push_back(at + ": no cuts listed");
  }
  if (cut != f.cuts.size()) problems.push_back(what + ": " + std::to_string(cut) + " of " + std::to_string(f.cuts.size()) + " cuts listed");
  return problems;
}

}  // namespace kerf::test
