// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// SVG/CSS number lexing shared by the path-data and document parsers. Private to src/.

#include <charconv>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string_view>

namespace kerf::detail {

inline bool is_svg_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f'; }

/// s without the SVG/CSS white space at either end.
inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_svg_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_svg_space(s.back())) s.remove_suffix(1);
  return s;
}
inline bool is_digit(char c) { return c >= '0' && c <= '9'; }

/// Lexes one number at s[i] (SVG's grammar: sign? (digits ("." digits?)? | "." digits) exponent?)
/// and advances i past it. An 'e' is an exponent only when digits follow it, so "2em" lexes as 2.
/// Returns nullopt, leaving i unchanged, when there is no number or it overflows a double.
inline std::optional<double> parse_number(std::string_view s, std::size_t& i) {
  std::size_t j = i;
  const std::size_t n = s.size();
  std::size_t start = j;
  if (j < n && (s[j] == '+' || s[j] == '-')) {
    if (s[j] == '+') start = j + 1;  // from_chars accepts no '+'
    ++j;
  }
  std::size_t digits = 0;
  while (j < n && is_digit(s[j])) ++j, ++digits;
  if (j < n && s[j] == '.') {
    ++j;
    while (j < n && is_digit(s[j])) ++j, ++digits;
  }
  if (digits == 0) return std::nullopt;
  if (j < n && (s[j] == 'e' || s[j] == 'E')) {
    std::size_t k = j + 1;
    if (k < n && (s[k] == '+' || s[k] == '-')) ++k;
    if (k < n && is_digit(s[k])) {
      while (k < n && is_digit(s[k])) ++k;
      j = k;
    }
  }
  double v = 0;
  const auto r = std::from_chars(s.data() + start, s.data() + j, v);
  if (r.ec == std::errc::result_out_of_range) {
    // Underflow to zero is harmless; overflow is not a finite coordinate.
    const std::string_view lex = s.substr(start, j - start);
    const auto e = lex.find_first_of("eE");
    if (e != std::string_view::npos && e + 1 < lex.size() && lex[e + 1] == '-') {
      v = 0;
    } else {
      return std::nullopt;
    }
  } else if (r.ec != std::errc() || r.ptr != s.data() + j) {
    return std::nullopt;
  }
  if (!std::isfinite(v)) return std::nullopt;
  i = j;
  return v;
}

}  // namespace kerf::detail
