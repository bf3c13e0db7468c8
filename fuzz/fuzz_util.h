// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Oracle shared by the fuzz targets: a violated invariant aborts, which libFuzzer and the replay
// test both report as a failure.

#include <cstdio>
#include <cstdlib>

#define KERF_FUZZ_CHECK(cond)                                                     \
  do {                                                                            \
    if (!(cond)) {                                                                \
      std::fprintf(stderr, "fuzz invariant failed: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                               \
    }                                                                             \
  } while (0)

#include <string_view>

namespace kerf::fuzz {

// Whether text is well-formed UTF-8 with no raw control character but tab, newline and carriage
// return (and, for XML, no U+FFFE/U+FFFF): decoded code point by code point, independently of
// the writers' own src/utf8.h.
inline bool valid_text(std::string_view s, bool xml) {
  for (std::size_t i = 0; i < s.size();) {
    const unsigned c = static_cast<unsigned char>(s[i]);
    const std::size_t n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (n == 0 || i + n > s.size()) return false;
    unsigned cp = n == 1 ? c : c & (0x7F >> n);
    for (std::size_t k = 1; k < n; ++k) {
      const unsigned b = static_cast<unsigned char>(s[i + k]);
      if ((b >> 6) != 2) return false;
      cp = cp << 6 | (b & 0x3F);
    }
    static constexpr unsigned least[] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < least[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;  // overlong, too large, surrogate
    if (cp < 0x20 && cp != '\t' && cp != '\n' && cp != '\r') return false;
    if (xml && (cp == 0xFFFE || cp == 0xFFFF)) return false;
    i += n;
  }
  return true;
}

}  // namespace kerf::fuzz
