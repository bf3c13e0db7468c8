// SPDX-License-Identifier: GPL-3.0-or-later
// kerf command-line tool: parses options, calls the library, prints. No geometry here.

#include <kerf/fabricate.h>
#include <kerf/file.h>
#include <kerf/flatten.h>
#include <kerf/preview.h>
#include <kerf/report.h>
#include <kerf/svg.h>
#include <kerf/tolerance.h>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <map>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <iostream>
#include <new>
#include <string>

namespace {

// "1 curve", "2 curves": the count and the noun, singular or plural.
std::string count(std::size_t n, const char* one, const char* many) { return std::to_string(n) + " " + (n == 1 ? one : many); }

constexpr int kExitOk = 0;
constexpr int kExitStrict = 1;  // --strict and an error-severity machinability issue
constexpr int kExitBadInput = 2;
constexpr int kExitResources = 3;  // out of memory (the library bounds its input, but not the machine)

// A number of mm (or a ratio) from lo (excluded where `open`) up to hi: CLI11's PositiveNumber, NonNegativeNumber and Range let
// NaN through (every comparison with it is false), after which `--bit nan` or `--fit nan` were
// taken for "off", and they answer inf with its range printed as a 309-digit number.
CLI::Validator number_from(double lo, bool open, const char* name, double hi = INFINITY) {
  return CLI::Validator(
      [lo, open, hi](std::string& text) -> std::string {
        double v = 0;
        std::size_t used = 0;
        try {
          v = std::stod(text, &used);
        } catch (...) {
          used = 0;
        }
        if (used == 0 || used != text.size()) return "wants a number, got '" + text + "'";
        if (!std::isfinite(v)) return "wants a finite number, got '" + text + "'";
        if (open ? !(v > lo) : !(v >= lo)) {
          char bound[32];
          std::snprintf(bound, sizeof bound, "%g", lo);
          return std::string("wants a number ") + (open ? "> " : ">= ") + bound + ", got '" + text + "'";
        }
        if (v > hi) {
          char bound[32];
          std::snprintf(bound, sizeof bound, "%g", hi);
          return std::string("wants a number <= ") + bound + ", got '" + text + "'";
        }
        return "";
      },
      name);
}
const CLI::Validator kPositive = number_from(0, true, "POSITIVE");
const CLI::Validator kNonNegative = number_from(0, false, "NONNEGATIVE");

int fail(const std::string& message) {
  std::cerr << "kerf: error: " << message << "\n";
  return kExitBadInput;
}

// The reader's warnings, then the job's stages' (when given), up to max_shown.
void print_warnings(const kerf::Art& art, const std::vector<kerf::Warning>* stages = nullptr, std::size_t max_shown = 8) {
  std::vector<const kerf::Warning*> all;
  for (const auto& w : art.warnings) all.push_back(&w);
  if (stages)
    for (const auto& w : *stages) all.push_back(&w);
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (i == max_shown) {
      std::cerr << "kerf: ... " << (all.size() - max_shown) << " more warnings in the report\n";
      break;
    }
    std::cerr << "kerf: " << kerf::describe(*all[i]) << "\n";
  }
}

struct FlattenArgs {
  std::string input;
  std::string output;
  std::string preview;
  std::string art;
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
  {
    kerf::OutputFiles out(inputs);  // replaced together, as in `fab`
    if (auto s = out.add(a.output, kerf::flatten_report_json(*art, *lines)); !s) return fail(s.error().describe());
    if (!a.preview.empty())
      if (auto s = out.add(a.preview, kerf::flatten_preview_svg(*art, *lines)); !s) return fail(s.error().describe());
    if (!a.art.empty())
      if (auto s = out.add(a.art, kerf::art_svg(*art)); !s) return fail(s.error().describe());
    if (auto s = out.commit(); !s) return fail(s.error().describe());
  }
  const double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  std::printf("kerf flatten: %s: %s, %s -> %s (tolerance %g mm), %s, %.1f ms\n", a.input.c_str(),
              count(art->curves.size(), "curve", "curves").c_str(), count(art->segment_count(), "segment", "segments").c_str(),
              count(lines->vertex_count(), "vertex", "vertices").c_str(), a.tolerance,
              count(art->warnings.size(), "warning", "warnings").c_str(), ms);
  std::printf("  wrote %s%s%s%s%s\n", a.output.c_str(), a.preview.empty() ? "" : " and ", a.preview.c_str(),
              a.art.empty() ? "" : " and ", a.art.c_str());
  return kExitOk;
}

struct FabArgs {
  std::string input;
  std::string outdir;
  double tolerance = kerf::kDefaultFlattenToleranceMm;
  double min_area = 0;
  double min_width = 0;
  double gap = kerf::kDefaultGapMm;
  double fit = 0;
  double miter_limit = 4;
  std::vector<std::string> veto;
  bool curves = false;
  bool filled_only = false;
  double bit = 0;
  double min_feature = 0;
  double max_deviation = 0.05;
  double min_piece_area = 0;
  std::string stock;
  bool compensate = false;
  bool strict = false;
  unsigned threads = 0;
};

// "WxH" or "WxHxT" in mm.
bool parse_stock(const std::string& text, kerf::Stock& stock) {
  double v[3] = {0, 0, 0};
  int n = 0;
  std::size_t pos = 0;
  while (n < 3) {
    std::size_t used = 0;
    try {
      v[n] = std::stod(text.substr(pos), &used);
    } catch (...) {
      return false;
    }
    if (!(v[n] > 0) || !std::isfinite(v[n])) return false;
    ++n;
    pos += used;
    if (pos == text.size()) break;
    if (text[pos] != 'x' && text[pos] != 'X') return false;
    ++pos;
  }
  if (n < 2 || pos != text.size()) return false;
  stock = {v[0], v[1], v[2]};
  return true;
}

int run_fab(const FabArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  kerf::FabOptions opt;
  opt.flatten_tolerance_mm = a.tolerance;
  opt.sanitize.min_area_mm2 = a.min_area;
  opt.sanitize.min_width_mm = a.min_width;
  opt.snap.gap_mm = a.gap;
  opt.snap.veto = a.veto;
  opt.fit = a.fit > 0;
  opt.offset.fit_mm = a.fit;
  opt.offset.miter_limit = a.miter_limit;
  opt.pieces.filled_only = a.filled_only;
  opt.check = a.bit > 0;
  opt.tool.diameter_mm = a.bit;
  opt.checks.min_feature_mm = a.min_feature;
  opt.checks.max_deviation_mm = a.max_deviation;
  opt.checks.arc_tolerance_mm = std::min(opt.checks.arc_tolerance_mm, a.max_deviation / 4);
  opt.checks.min_area_mm2 = a.min_piece_area;
  opt.checks.compensate = a.compensate;
  opt.checks.threads = a.threads;
  opt.offset.threads = a.threads;
  if (!a.stock.empty() && !parse_stock(a.stock, opt.stock)) return fail("--stock wants WxH or WxHxT in mm, got '" + a.stock + "'");
  if (!opt.check && (a.min_feature > 0 || !a.stock.empty() || a.compensate || a.strict || a.min_piece_area > 0))
    return fail("--min-feature, --stock, --min-piece-area, --compensate and --strict need --bit");
  if (a.compensate && !opt.fit) return fail("--compensate needs --fit (the gap it keeps is 2 x fit)");
  std::ifstream in(a.input, std::ios::binary);
  if (!in) return fail("cannot open " + a.input);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.size() > opt.svg.max_bytes) return fail(a.input + ": larger than the SVG size limit");
  auto fab = kerf::fabricate(text, opt);
  if (!fab) return fail(a.input + ": " + fab.error().describe());
  print_warnings(fab->art, &fab->warnings);
  std::error_code ec;
  std::filesystem::create_directories(a.outdir, ec);
  if (ec) return fail("cannot create " + a.outdir + ": " + ec.message());
  const std::string stem = std::filesystem::path(a.input).stem().string();
  const std::string svg_path = (std::filesystem::path(a.outdir) / (stem + ".fab.svg")).string();
  const std::string json_path = (std::filesystem::path(a.outdir) / (stem + ".report.json")).string();
  const std::vector<std::string> inputs{a.input};
  const std::string art_path = (std::filesystem::path(a.outdir) / (stem + ".art-issues.svg")).string();
  // Each output is written to a temporary file as it is rendered, a megabyte at a time (never
  // whole in memory); only when all are written are they renamed into place, so running out of
  // memory or disk on one leaves none of them replaced.
  {
    kerf::OutputFiles out(inputs);
    const auto& f = *fab;
    if (auto s = out.add(json_path, [&](const kerf::TextSink& sink) { kerf::fab_report_json(f, sink); }); !s)
      return fail(s.error().describe());
    if (auto s = out.add(svg_path, [&](const kerf::TextSink& sink) { kerf::fab_svg(f, a.curves, sink); }); !s)
      return fail(s.error().describe());
    if (opt.check)
      if (auto s = out.add(art_path, [&](const kerf::TextSink& sink) { kerf::art_issues_svg(f, sink); }); !s)
        return fail(s.error().describe());
    if (auto s = out.commit(); !s) return fail(s.error().describe());
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::size_t dangling = 0, merged = 0;
  for (const auto& r : fab->removed) (r.kind == "dangling-edges" ? dangling : merged)++;  // merged: small, thin, sliver
  std::printf("kerf fab: %s: %s -> %s; %s inferred; removed %s and %s; %s; %.1f ms\n", a.input.c_str(),
              count(fab->art.curves.size(), "curve", "curves").c_str(), count(fab->pieces.size(), "piece", "pieces").c_str(),
              count(fab->junctions.size(), "junction", "junctions").c_str(),
              count(dangling, "dangling edge group", "dangling edge groups").c_str(),
              count(merged, "small/thin/sliver piece", "small/thin/sliver pieces").c_str(),
              count(fab->art.warnings.size() + fab->warnings.size(), "warning", "warnings").c_str(), ms);
  if (opt.fit) {
    std::size_t errors = 0;
    for (const auto& is : fab->issues) errors += is.severity == "error";
    std::printf("  fit %g mm: %s, %s (%s)\n", a.fit, count(fab->cuts.size(), "cut", "cuts").c_str(),
                count(fab->issues.size(), "offset issue", "offset issues").c_str(), count(errors, "error", "errors").c_str());
  }
  std::size_t machining_errors = 0;
  if (opt.check) {
    std::map<std::string, std::size_t> kinds;
    for (const auto& is : fab->machining.issues) ++kinds[is.kind];
    machining_errors = fab->machining.count("error");
    std::printf("  bit %g mm: %s (%s)", a.bit, count(fab->machining.issues.size(), "machinability issue", "machinability issues").c_str(),
                count(machining_errors, "error", "errors").c_str());
    for (const auto& [k, n] : kinds) std::printf("%s %zu %s", k == kinds.begin()->first ? ":" : ",", n, k.c_str());
    std::printf("\n");
  }
  std::printf("  wrote %s and %s%s%s\n", svg_path.c_str(), json_path.c_str(), opt.check ? " and " : "", opt.check ? art_path.c_str() : "");
  if (a.strict && machining_errors > 0) {
    std::fprintf(stderr, "kerf: --strict: %zu error-severity machinability issues\n", machining_errors);
    return kExitStrict;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "kerf turns vector art (SVG) into pieces a CNC machine can cut.\n"
      "All lengths are millimetres. Exit status: 0 success, 1 machinability errors under --strict,\n"
      "2 bad input or usage (one line on stderr).",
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
      ->check(kPositive);
  flat->add_option("--arc-tolerance", fa.arc_tolerance,
                   "Maximum distance between SVG arcs and the cubics that replace them, mm")
      ->capture_default_str()
      ->check(kPositive);
  flat->add_option("--svg", fa.preview, "Also write an SVG preview of curves and polylines");
  flat->add_option("--art", fa.art,
                   "Also write the drawing as kerf read it: plain SVG in mm, one path per shape with its\n"
                   "resolved paint (style sheets, units, transforms and <use> applied)");

  FabArgs fb;
  CLI::App* fabc = app.add_subcommand(
      "fab",
      "The fabrication job: read an SVG, build the exact planar map of its curves, remove dangling\n"
      "edges and tiny pieces, and write OUTDIR/<stem>.fab.svg (one path per piece) and\n"
      "OUTDIR/<stem>.report.json (pieces with rings, fill and boundary runs; removed items; stats).");
  fabc->add_option("input", fb.input, "SVG file to read")->required()->check(CLI::ExistingFile);
  fabc->add_option("-o,--output", fb.outdir, "Directory for the outputs (created if missing)")->required();
  fabc->add_option("--tolerance", fb.tolerance, "Flattening tolerance (Hausdorff distance), mm")
      ->capture_default_str()
      ->check(kPositive);
  fabc->add_option("--min-area", fb.min_area, "Merge pieces smaller than this into a neighbour, mm²")
      ->capture_default_str()
      ->check(kNonNegative);
  fabc->add_option("--min-width", fb.min_width, "Merge pieces whose mean width 2·area/perimeter is below this, mm")
      ->capture_default_str()
      ->check(kNonNegative);
  fabc->add_option("--gap", fb.gap,
                   "Close gaps up to this between stroke ends and curves, and merge slivers thinner than it, mm (0: off)")
      ->capture_default_str()
      ->check(kNonNegative);
  fabc->add_option("--fit", fb.fit,
                   "Shrink every piece by this fit tolerance (mm) with sharp corners, so neighbours are 2x apart; "
                   "adds cuts to the report and a cuts layer to the SVG (0: off)")
      ->capture_default_str()
      ->check(kNonNegative);
  fabc->add_option("--miter-limit", fb.miter_limit,
                   "Cap reflex corners of cuts whose miter would lie farther than this many fits from the corner")
      ->capture_default_str()
      ->check(number_from(1.4143, false, "FLOAT in [1.4143 - 1e+06]", 1e6));
  fabc->add_option("--veto", fb.veto, "Junction id (from a report) not to apply; repeatable");
  fabc->add_flag("--curves", fb.curves, "Write piece outlines as trimmed original Béziers instead of polygons");
  fabc->add_flag("--filled-only", fb.filled_only, "Keep only pieces covered by a filled shape");
  fabc->add_option("--bit", fb.bit,
                   "Check machinability for a flat end mill of this diameter (mm): unreachable corners and slots, "
                   "concave curvature, size; adds issues to the report, a layer to the SVG and <stem>.art-issues.svg")
      ->check(kPositive);
  fabc->add_option("--max-deviation", fb.max_deviation, "Report material the bit leaves deeper than this, mm")
      ->capture_default_str()
      ->check(kPositive);
  fabc->add_option("--min-feature", fb.min_feature, "Report stretches of pieces narrower than this as fragile, mm (0: off)")
      ->capture_default_str()
      ->check(kNonNegative);
  fabc->add_option("--stock", fb.stock, "Report pieces that fit this sheet in no rotation: WxH or WxHxT, mm");
  fabc->add_option("--min-piece-area", fb.min_piece_area, "Report pieces smaller than this as too small to handle, mm² (0: off)")
      ->capture_default_str()
      ->check(kNonNegative);
  fabc->add_flag("--compensate", fb.compensate,
                 "Round each piece where a neighbour's bit-rounded corner would close the 2x fit gap (needs --fit)");
  fabc->add_flag("--strict", fb.strict, "Exit with status 1 when any error-severity machinability issue exists");
  fabc->add_option("--threads", fb.threads, "Threads for fit offsets, their validation and the machinability checks (0: one per hardware thread); the output does not depend on it")
      ->capture_default_str()
      ->check(CLI::Range(0u, 256u));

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
  // The library reports bad input as an Error; what remains is the machine running out of
  // memory, which gets one line and its own status rather than an abort.
  try {
    if (*flat) return run_flatten(fa);
    if (*fabc) return run_fab(fb);
  } catch (const std::bad_alloc&) {
    std::cerr << "kerf: error: out of memory\n";
    return kExitResources;
  }
  return kExitBadInput;
}
