// SPDX-License-Identifier: GPL-3.0-or-later
// Reads an SVG with the installed kerf and flattens it; exit 0 when the result makes sense.
#include <kerf/flatten.h>
#include <kerf/svg.h>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  auto art = kerf::read_svg_file(argv[1]);
  if (!art) {
    std::fprintf(stderr, "%s\n", art.error().describe().c_str());
    return 1;
  }
  auto lines = kerf::flatten(*art, 0.01);
  if (!lines || lines->polylines.empty()) return 1;
  std::printf("consumer: %zu curves, %zu vertices\n", art->curves.size(), lines->vertex_count());
  return 0;
}
