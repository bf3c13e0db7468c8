// SPDX-License-Identifier: GPL-3.0-or-later
// kerf command-line tool: parses options, calls the library, prints. No geometry here.

#include <kerf/file.h>
#include <kerf/flatten.h>
#include <kerf/preview.h>
#include <kerf/report.h>
#include <kerf/svg.h>
#include <kerf/tolerance.h>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>

namespace {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;

int fail(const std::string& message) {
  std::cerr << "kerf: error: " << message << "\n";
  return kExitBadInput;
}

void print_warnings(const kerf::Art& art, std::size_t max_shown = 8) {
  std::size_t shown = 0;
  for (const auto& w : art.warnings) {
    if (shown++ == max_shown) {
      std::cerr << "kerf: ... " << (art.warnings.size() - max_shown) << " more warnings in the report\n";
      break;
    }
    std::cerr << "kerf: " << kerf::describe(w) << "\n";
  }
}

struct FlattenArgs {
  std::string input;
  std::string output;
  std::string preview;
  double tolerance = kerf::kDefaultFlattenToleranceMm;
  double arc_tolerance = kerf::kDefaultArcToleranceMm;
};

int run_flatten(const FlattenArgs& a) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  kerf::SvgOptions opt;
  opt.arc_tolerance_mm = a.arc_tolerance;
  auto art = kerf::read_svg_file(a.input, opt);
  if (!art) return fail(a.input + ": " + art.error().describe());
  print_warnings(*art);
  auto lines = kerf::flatten(*art, a.tolerance);
  if (!lines) return fail(lines.error().describe());
  const auto t1 = Clock::now();
  const std::vector<std::string> inputs{a.input};
  if (auto s = kerf::write_file_atomic(a.output, kerf::flatten_report_json(*art, *lines), inputs); !s)
    return fail(s.error().describe());
  if (!a.preview.empty()) {
    if (auto s = kerf::write_file_atomic(a.preview, kerf::flatten_preview_svg(*art, *lines), inputs); !s)
      return fail(s.error().describe());
  }
  const double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  std::printf("kerf flatten: %s: %zu curves, %zu segments -> %zu vertices (tolerance %g mm), %zu warnings, %.1f ms\n",
              a.input.c_str(), art->curves.size(), art->segment_count(), lines->vertex_count(), a.tolerance,
              art->warnings.size(), ms);
  std::printf("  wrote %s%s%s\n", a.output.c_str(), a.preview.empty() ? "" : " and ", a.preview.c_str());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "kerf turns vector art (SVG) into pieces a CNC machine can cut.\n"
      "All lengths are millimetres. Exit status: 0 success, 2 bad input or usage (one line on stderr).",
      "kerf"};
  app.set_version_flag("--version", std::string("kerf ") + "0.1.0");
  app.require_subcommand(1);

  FlattenArgs fa;
  CLI::App* flat = app.add_subcommand(
      "flatten",
      "Read an SVG and flatten every curve into a polyline within a guaranteed distance.\n"
      "Writes a JSON report with, per curve: id, paint, Bézier segments (control points in mm),\n"
      "the polyline and each vertex's provenance [segment index, t].");
  flat->add_option("input", fa.input, "SVG file to read")->required()->check(CLI::ExistingFile);
  flat->add_option("-o,--output", fa.output, "JSON report to write (atomically; never over the input)")->required();
  flat->add_option("--tolerance", fa.tolerance,
                   "Maximum Hausdorff distance between each curve and its polyline, mm")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  flat->add_option("--arc-tolerance", fa.arc_tolerance,
                   "Maximum distance between SVG arcs and the cubics that replace them, mm")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  flat->add_option("--svg", fa.preview, "Also write an SVG preview of curves and polylines");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "kerf: error: " << e.what() << " (see kerf --help)\n";
    return kExitBadInput;
  }
  if (*flat) return run_flatten(fa);
  return kExitBadInput;
}
