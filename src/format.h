// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Number formatting shared by the writers. Private to src/.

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

}  // namespace kerf::detail
