// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Number formatting and buffer sizing shared by the writers. Private to src/.

#include <kerf/fabricate.h>

#include <charconv>
#include <string>

namespace kerf::detail {

/// Appends the shortest decimal that reads back as exactly `v` ("-0" is written as "0").
inline void append_number(std::string& out, double v) {
  if (v == 0) v = 0;  // normalises -0
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

inline std::string number(double v) {
  std::string s;
  append_number(s, v);
  return s;
}

/// Bytes to reserve for a writer's output about the job's rings (pieces and cuts), which are
/// nearly all of it: 64 a point (the report uses about 42, at most ~52; the fab SVG about 45).
/// Reserving spares the regrowth of strings of tens of MB, which touches every page twice; the
/// reserved pages never written are never faulted in.
inline std::size_t ring_output_bytes(const FabResult& fab) {
  std::size_t points = 0;
  auto count = [&](const std::vector<Point>& outer, const std::vector<std::vector<Point>>& holes) {
    points += outer.size();
    for (const auto& h : holes) points += h.size();
  };
  for (const Piece& p : fab.pieces) count(p.outer, p.holes);
  for (const Cut& c : fab.cuts) count(c.outer, c.holes);
  return 64 * points + 4096;
}

}  // namespace kerf::detail
