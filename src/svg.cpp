// SPDX-License-Identifier: GPL-3.0-or-later
// SVG document reader: XML via pugixml (no DTD entity expansion, non-recursive parser), then a
// bounded traversal that resolves units, transforms, paint inheritance and <use>.

#include <kerf/path_data.h>
#include <kerf/svg.h>

#include "css.h"
#include "named_colors.h"
#include "number.h"
#include "utf8.h"

#include <pugixml.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

namespace kerf {

const char* to_string(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::Io: return "io";
    case ErrorKind::Parse: return "parse";
    case ErrorKind::InvalidInput: return "invalid-input";
    case ErrorKind::LimitExceeded: return "limit-exceeded";
    case ErrorKind::InvalidArgument: return "invalid-argument";
  }
  return "error";
}

std::string Error::describe() const {
  std::string s = std::string(to_string(kind)) + ": " + message;
  if (where.line > 0 || !where.element.empty()) {
    s += " (";
    if (where.line > 0) s += "line " + std::to_string(where.line) + ", column " + std::to_string(where.column);
    if (!where.element.empty()) s += (where.line > 0 ? ", element " : "element ") + where.element;
    s += ")";
  }
  return s;
}

std::string Color::hex() const {
  static const char* d = "0123456789abcdef";
  std::string s = "#";
  auto put = [&](std::uint8_t v) {
    s += d[v >> 4];
    s += d[v & 15];
  };
  put(r), put(g), put(b);
  if (a != 255) put(a);
  return s;
}

std::size_t Art::segment_count() const {
  std::size_t n = 0;
  for (const auto& c : curves) n += c.segments.size();
  return n;
}

Box Art::control_bounds() const {
  Box b;
  for (const auto& c : curves)
    for (const auto& s : c.segments) b.add(kerf::control_bounds(s));
  return b;
}

namespace {

constexpr const char* kSvgNs = "http://www.w3.org/2000/svg";
constexpr double kPxPerMm = 96.0 / 25.4;

using detail::trim;

// True when every control point of the chain lies on the line through its first point and the
// farthest control point from it (decided in doubles: exact for the axis-parallel and
// small-integer coordinates such degenerate fills come with).
bool collinear(const std::vector<Segment>& segs) {
  const Point o = segs.front().start();
  Point far = o;
  for (const Segment& s : segs)
    for (int i = 0; i <= s.degree(); ++i)
      if (distance(s.p[i], o) > distance(far, o)) far = s.p[i];
  for (const Segment& s : segs)
    for (int i = 0; i <= s.degree(); ++i)
      if (cross(far - o, s.p[i] - o) != 0) return false;
  return true;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

// ---------------------------------------------------------------------------------------------
// Paint

struct Paint {
  enum Kind { Unset, None, Rgb, Current, Inherit, Invalid } kind = Unset;
  Color color;
};

std::optional<Color> parse_color_value(std::string_view v) {
  v = trim(v);
  if (v.empty()) return std::nullopt;
  if (v[0] == '#') {
    auto hexv = [](char c) -> int {
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'a' && c <= 'f') return c - 'a' + 10;
      if (c >= 'A' && c <= 'F') return c - 'A' + 10;
      return -1;
    };
    const std::string_view h = v.substr(1);
    int vals[8];
    for (std::size_t i = 0; i < h.size() && i < 8; ++i)
      if ((vals[i] = hexv(h[i])) < 0) return std::nullopt;
    if (h.size() == 3 || h.size() == 4) {
      Color c{static_cast<std::uint8_t>(vals[0] * 17), static_cast<std::uint8_t>(vals[1] * 17),
              static_cast<std::uint8_t>(vals[2] * 17), 255};
      if (h.size() == 4) c.a = static_cast<std::uint8_t>(vals[3] * 17);
      return c;
    }
    if (h.size() == 6 || h.size() == 8) {
      Color c{static_cast<std::uint8_t>(vals[0] * 16 + vals[1]),
              static_cast<std::uint8_t>(vals[2] * 16 + vals[3]),
              static_cast<std::uint8_t>(vals[4] * 16 + vals[5]), 255};
      if (h.size() == 8) c.a = static_cast<std::uint8_t>(vals[6] * 16 + vals[7]);
      return c;
    }
    return std::nullopt;
  }
  if (v.size() > 4 && (iequals(v.substr(0, 4), "rgb(") || iequals(v.substr(0, 5), "rgba("))) {
    const std::size_t open = v.find('(');
    if (v.back() != ')') return std::nullopt;
    std::string_view args = v.substr(open + 1, v.size() - open - 2);
    double ch[4] = {0, 0, 0, 1};
    int n = 0;
    std::size_t i = 0;
    while (n < 4) {
      while (i < args.size() && (detail::is_svg_space(args[i]) || args[i] == ',' || args[i] == '/')) ++i;
      if (i >= args.size()) break;
      auto num = detail::parse_number(args, i);
      if (!num) return std::nullopt;
      double x = *num;
      if (i < args.size() && args[i] == '%') {
        x = n < 3 ? x * 2.55 : x / 100;
        ++i;
      }
      ch[n++] = x;
    }
    if (n < 3) return std::nullopt;
    auto clamp8 = [](double x) {
      return static_cast<std::uint8_t>(std::lround(std::clamp(x, 0.0, 255.0)));
    };
    return Color{clamp8(ch[0]), clamp8(ch[1]), clamp8(ch[2]), clamp8(ch[3] * 255)};
  }
  std::string lower(v);
  for (auto& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == "transparent") return Color{0, 0, 0, 0};
  const auto* end = std::end(detail::kNamedColors);
  const auto* it = std::lower_bound(std::begin(detail::kNamedColors), end, lower,
                                    [](const detail::NamedColor& a, const std::string& b) { return a.name < b; });
  if (it != end && it->name == lower)
    return Color{static_cast<std::uint8_t>(it->rgb >> 16), static_cast<std::uint8_t>((it->rgb >> 8) & 255),
                 static_cast<std::uint8_t>(it->rgb & 255), 255};
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// Reader state

struct Inherited {
  Paint fill{Paint::Rgb, Color{}};
  Paint stroke{Paint::None, {}};
  Color color{};
  double stroke_width = 1;  // user units of the element where it was set, scaled at use
  double stroke_scale = 1;  // mm per user unit where stroke-width was specified
  FillRule fill_rule = FillRule::NonZero;
  double fill_opacity = 1, stroke_opacity = 1;
  bool visible = true;
};

// What relative lengths refer to.
struct Viewport {
  double w = 100, h = 100;  // user units, for percentages
  double em = 16;           // the font size in user units, for em (and ex, taken as em / 2)
};

struct Ctx {
  Affine ctm;  // user units -> mm
  Inherited style;
  Viewport vp;
  std::string path;       // document path of the element
  std::string id_prefix;  // "" or "useid>" for instances through <use>
  int depth = 0;
};

struct WarnKey {
  std::string code, what;
  bool operator<(const WarnKey& o) const { return std::tie(code, what) < std::tie(o.code, o.what); }
};
struct WarnAgg {
  std::string message;
  Location first;
  std::size_t count = 0;
};

// Elements that draw nothing where they stand (their content, if any, only through references).
bool not_rendered(const std::string& name) {
  static const std::unordered_set<std::string> kNotRendered = {
      "defs", "symbol", "clipPath", "mask", "marker", "pattern", "linearGradient", "radialGradient",
      "filter", "title", "desc", "metadata", "style", "script", "font", "font-face", "cursor", "view",
      "animate", "animateTransform", "animateMotion", "set", "stop", "glyph", "missing-glyph"};
  return kNotRendered.count(name) > 0;
}

// The document tree as CSS matching sees it: elements by local name, their attributes, parents.
struct CssAccess {
  static std::string_view name(const pugi::xml_node& n) {
    const std::string_view q = n.name();
    const auto colon = q.find(':');
    return colon == std::string_view::npos ? q : q.substr(colon + 1);
  }
  static std::optional<std::string_view> attribute(const pugi::xml_node& n, const std::string& a) {
    const pugi::xml_attribute at = n.attribute(a.c_str());
    if (!at) return std::nullopt;
    return std::string_view(at.value());
  }
  static pugi::xml_node parent(const pugi::xml_node& n) {
    const pugi::xml_node p = n.parent();
    return p.type() == pugi::node_element ? p : pugi::xml_node{};
  }
};

// Compound tests a document's selector matching may make in all: 2^25 plus 256 per element (a
// sheet of many descendant selectors over a deep tree is the worst case); beyond it reading fails
// with LimitExceeded.
constexpr std::uint64_t kCssMatchBudget = std::uint64_t{1} << 25, kCssMatchPerElement = 256;

class Reader {
 public:
  Reader(std::string_view text, const SvgOptions& opt) : text_(text), opt_(opt) {}

  Expected<Art> run();

 private:
  // -- helpers ------------------------------------------------------------------------------
  Location loc(const pugi::xml_node& n, std::string element = {}) const {
    Location l;
    const auto off = static_cast<std::size_t>(n.offset_debug());
    if (off < text_.size() && n.offset_debug() >= 0) line_col(off, l.line, l.column);
    l.element = std::move(element);
    return l;
  }
  void line_col(std::size_t off, int& line, int& col) const {
    // Binary search in the precomputed line starts.
    auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), off);
    line = static_cast<int>(it - line_starts_.begin());
    col = static_cast<int>(off - *(it - 1)) + 1;
  }
  void warn(std::string code, std::string what, std::string message, Location where) {
    auto& a = warnings_[{code, what}];
    if (a.count++ == 0) {
      a.message = std::move(message);
      a.first = std::move(where);
    }
  }

  std::string local_name(const pugi::xml_node& n, bool& is_svg) const;
  std::string_view attr(const pugi::xml_node& n, const char* name) const;
  bool resolve_style(const pugi::xml_node& n, const Ctx& parent, Ctx& ctx);
  void read_style_sheets(const std::vector<pugi::xml_node>& styles);
  std::optional<Error> resolve_references();
  bool conditions_pass(const pugi::xml_node& n) const;
  std::optional<double> length(std::string_view v, int axis, const Viewport& vp, bool& ok) const;
  std::optional<double> font_size(std::string_view v, double parent_em) const;
  double length_attr(const pugi::xml_node& n, const char* name, int axis, const Viewport& vp,
                     double fallback, const std::string& id);
  std::optional<Affine> parse_transform(std::string_view v) const;
  std::optional<std::array<double, 4>> viewbox(const pugi::xml_node& n, bool report);
  Affine viewbox_transform(const pugi::xml_node& n, double w, double h, bool& has_vb, Viewport& vp);

  bool visit(const pugi::xml_node& n, const Ctx& parent, int sibling_index, const std::string& name);
  void visit_children(const pugi::xml_node& n, const Ctx& ctx);
  bool emit(const pugi::xml_node& n, const Ctx& ctx, const std::string& element,
            std::vector<Subpath> subpaths, const std::optional<PathDataError>& perr);
  bool use(const pugi::xml_node& n, const Ctx& ctx);
  std::uint64_t expansion(const pugi::xml_node& n, int depth, std::unordered_map<const void*, std::uint64_t>& memo,
                          std::vector<const void*>& open);
  bool shape(const pugi::xml_node& n, const Ctx& ctx, const std::string& element);
  std::string shape_id(const pugi::xml_node& n, const Ctx& ctx);

  std::string_view text_;
  const SvgOptions& opt_;
  std::vector<std::size_t> line_starts_;
  pugi::xml_document doc_;
  std::unordered_map<std::string, pugi::xml_node> ids_;
  std::unordered_set<std::string> duplicate_ids_;
  std::unordered_set<std::string> used_shape_ids_;
  std::vector<const void*> use_stack_;
  std::map<WarnKey, WarnAgg> warnings_;
  std::optional<Error> error_;
  std::size_t visited_ = 0;
  std::size_t segments_ = 0;
  std::size_t dropped_dots_ = 0;
  detail::Stylesheet css_;
  std::uint64_t css_budget_ = kCssMatchBudget;
  CssAccess css_access_;
  std::optional<detail::CssMatcher<pugi::xml_node, CssAccess>> css_match_;
  Art art_;
};

std::string Reader::local_name(const pugi::xml_node& n, bool& is_svg) const {
  const std::string_view q = n.name();
  const auto colon = q.find(':');
  const std::string prefix(colon == std::string_view::npos ? std::string_view{} : q.substr(0, colon));
  const std::string local(colon == std::string_view::npos ? q : q.substr(colon + 1));
  const std::string decl = prefix.empty() ? "xmlns" : "xmlns:" + prefix;
  for (pugi::xml_node a = n; a; a = a.parent()) {
    if (a.type() != pugi::node_element) break;
    if (pugi::xml_attribute at = a.attribute(decl.c_str())) {
      is_svg = std::strcmp(at.value(), kSvgNs) == 0;
      return local;
    }
  }
  // No declaration in scope: unprefixed elements are taken as SVG (common in hand-written files).
  is_svg = prefix.empty();
  return local;
}

std::string_view Reader::attr(const pugi::xml_node& n, const char* name) const {
  const pugi::xml_attribute a = n.attribute(name);
  return a ? std::string_view(a.value()) : std::string_view{};
}

std::optional<double> Reader::length(std::string_view v, int axis, const Viewport& vp, bool& ok) const {
  v = trim(v);
  std::size_t i = 0;
  const auto num = detail::parse_number(v, i);
  if (!num) {
    ok = false;
    return std::nullopt;
  }
  const std::string_view unit = trim(v.substr(i));
  double f = 1;
  if (unit.empty() || unit == "px") f = 1;
  else if (unit == "mm") f = kPxPerMm;
  else if (unit == "cm") f = 10 * kPxPerMm;
  else if (unit == "in") f = 96;
  else if (unit == "pt") f = 96.0 / 72.0;
  else if (unit == "pc") f = 16;
  else if (unit == "Q") f = kPxPerMm / 4;
  else if (unit == "em") f = vp.em;
  else if (unit == "ex") f = vp.em / 2;
  else if (unit == "%") {
    const double ref = axis == 0 ? vp.w : axis == 1 ? vp.h : std::sqrt((vp.w * vp.w + vp.h * vp.h) / 2);
    return *num / 100 * ref;
  } else {
    ok = false;
    return std::nullopt;
  }
  return *num * f;
}

// A font-size value in user units: a length (em, ex and % of the parent's), or a keyword (CSS's
// absolute sizes from medium = 16 px, larger / smaller by 1.2). nullopt when invalid.
std::optional<double> Reader::font_size(std::string_view v, double parent_em) const {
  v = trim(v);
  static constexpr std::pair<std::string_view, double> kSizes[] = {
      {"xx-small", 9}, {"x-small", 10}, {"small", 13}, {"medium", 16}, {"large", 18}, {"x-large", 24}, {"xx-large", 32}};
  for (const auto& [k, px] : kSizes)
    if (v == k) return px;
  if (v == "larger") return parent_em * 1.2;
  if (v == "smaller") return parent_em / 1.2;
  Viewport vp;
  vp.em = parent_em;
  bool ok = true;
  std::optional<double> r;
  if (!v.empty() && v.back() == '%') {
    std::size_t i = 0;
    const auto num = detail::parse_number(v, i);
    if (num && trim(v.substr(i)) == "%") r = *num / 100 * parent_em;
  } else {
    r = length(v, 2, vp, ok);
  }
  if (!ok || !r || !(*r >= 0) || !std::isfinite(*r)) return std::nullopt;
  return r;
}

double Reader::length_attr(const pugi::xml_node& n, const char* name, int axis, const Viewport& vp,
                           double fallback, const std::string& id) {
  const std::string_view v = attr(n, name);
  if (v.empty()) return fallback;
  bool ok = true;
  const auto r = length(v, axis, vp, ok);
  if (!ok) {
    warn("invalid-attribute", name, std::string("invalid length in attribute ") + name + "=\"" + std::string(v) + "\"; default used",
         loc(n, id));
    return fallback;
  }
  return *r;
}

std::optional<Affine> Reader::parse_transform(std::string_view v) const {
  Affine m;
  std::size_t i = 0;
  auto skip = [&] {
    while (i < v.size() && (detail::is_svg_space(v[i]) || v[i] == ',')) ++i;
  };
  while (true) {
    skip();
    if (i >= v.size()) break;
    std::size_t j = i;
    while (j < v.size() && std::isalpha(static_cast<unsigned char>(v[j]))) ++j;
    const std::string_view fn = v.substr(i, j - i);
    i = j;
    while (i < v.size() && detail::is_svg_space(v[i])) ++i;
    if (i >= v.size() || v[i] != '(') return std::nullopt;
    ++i;
    double a[6];
    int n = 0;
    while (true) {
      skip();
      if (i < v.size() && v[i] == ')') {
        ++i;
        break;
      }
      if (n == 6) return std::nullopt;
      const auto num = detail::parse_number(v, i);
      if (!num) return std::nullopt;
      a[n++] = *num;
    }
    Affine t;
    if (fn == "matrix" && n == 6) t = {a[0], a[1], a[2], a[3], a[4], a[5]};
    else if (fn == "translate" && (n == 1 || n == 2)) t = Affine::translate(a[0], n == 2 ? a[1] : 0);
    else if (fn == "scale" && (n == 1 || n == 2)) t = Affine::scale(a[0], n == 2 ? a[1] : a[0]);
    else if (fn == "rotate" && n == 1) t = Affine::rotate(a[0]);
    else if (fn == "rotate" && n == 3)
      t = Affine::translate(a[1], a[2]) * Affine::rotate(a[0]) * Affine::translate(-a[1], -a[2]);
    else if (fn == "skewX" && n == 1) t = Affine::skew_x(a[0]);
    else if (fn == "skewY" && n == 1) t = Affine::skew_y(a[0]);
    else return std::nullopt;
    m = m * t;
  }
  return m;
}

// The element's viewBox (x, y, width, height), when present and valid; an invalid one is
// reported (when `report`) and ignored.
std::optional<std::array<double, 4>> Reader::viewbox(const pugi::xml_node& n, bool report) {
  const std::string_view vb = attr(n, "viewBox");
  if (vb.empty()) return std::nullopt;
  std::array<double, 4> v{};
  std::size_t i = 0;
  for (int k = 0; k < 4; ++k) {
    while (i < vb.size() && (detail::is_svg_space(vb[i]) || vb[i] == ',')) ++i;
    const auto num = detail::parse_number(vb, i);
    if (!num) {
      if (report) warn("invalid-attribute", "viewBox", "invalid viewBox=\"" + std::string(vb) + "\"; ignored", loc(n));
      return std::nullopt;
    }
    v[static_cast<std::size_t>(k)] = *num;
  }
  if (v[2] <= 0 || v[3] <= 0) {
    if (report) warn("invalid-attribute", "viewBox", "viewBox with non-positive size; ignored", loc(n));
    return std::nullopt;
  }
  return v;
}

// Maps a viewBox onto a viewport of w x h (in the parent's units) per preserveAspectRatio.
Affine Reader::viewbox_transform(const pugi::xml_node& n, double w, double h, bool& has_vb, Viewport& vp) {
  has_vb = false;
  vp = Viewport{w, h};
  const auto vbox = viewbox(n, true);
  if (!vbox) return {};
  const std::array<double, 4>& v = *vbox;
  has_vb = true;
  vp = Viewport{v[2], v[3]};
  double sx = w / v[2], sy = h / v[3];
  std::string par(trim(attr(n, "preserveAspectRatio")));
  if (par.rfind("defer", 0) == 0) par = std::string(trim(std::string_view(par).substr(5)));
  if (par == "none") return Affine{sx, 0, 0, sy, -v[0] * sx, -v[1] * sy};
  const bool slice = par.find("slice") != std::string::npos;
  const double s = slice ? std::max(sx, sy) : std::min(sx, sy);
  std::string align = par.substr(0, par.find(' '));
  if (align.empty()) align = "xMidYMid";
  const double ex = w - v[2] * s, ey = h - v[3] * s;
  double tx = -v[0] * s, ty = -v[1] * s;
  if (align.find("xMid") != std::string::npos) tx += ex / 2;
  if (align.find("xMax") != std::string::npos) tx += ex;
  if (align.find("YMid") != std::string::npos) ty += ey / 2;
  if (align.find("YMax") != std::string::npos) ty += ey;
  return Affine{s, 0, 0, s, tx, ty};
}

// Applies presentation attributes and the style attribute of n on top of the parent's style.
// Returns false when the element is not rendered (display:none).
bool Reader::resolve_style(const pugi::xml_node& n, const Ctx& parent, Ctx& ctx) {
  ctx.style = parent.style;
  ctx.style.visible = parent.style.visible;
  // Collect declarations in the cascade's order, the last of a property winning: presentation
  // attributes, style sheet rules (by specificity, then document order), the style attribute,
  // then the !important declarations of the rules and of the style attribute.
  std::vector<std::pair<std::string, std::string>> decls;
  static const char* kProps[] = {"fill", "stroke", "stroke-width", "fill-rule", "color", "display",
                                 "visibility", "fill-opacity", "stroke-opacity", "font-size"};
  for (const char* p : kProps)
    if (pugi::xml_attribute a = n.attribute(p)) decls.emplace_back(p, a.value());
  const std::vector<detail::CssDeclaration> style_decls = detail::css_parse_declarations(attr(n, "style"));
  std::vector<const detail::CssRule*> rules;
  if (css_match_) {
    rules = css_match_->matching(n);
    if (css_match_->exhausted() && !error_)
      error_ = Error{ErrorKind::LimitExceeded,
                     "matching the style sheet's selectors exceeds the work limit (" + std::to_string(css_budget_) +
                         " tests)",
                     loc(n)};
  }
  // Properties CSS may set that kerf takes from attributes only, or does not apply at all.
  static const std::unordered_set<std::string_view> kNotApplied = {
      "transform", "x", "y", "width", "height", "r", "rx", "ry", "cx", "cy", "d", "clip-path", "mask",
      "filter", "marker", "marker-start", "marker-mid", "marker-end"};
  auto take = [&](const detail::CssDeclaration& d) {
    if (kNotApplied.count(d.property) && d.value != "none")
      warn("ignored-property", d.property,
           "the CSS property " + d.property + " (in a style sheet or style=) is not applied", loc(n));
    decls.emplace_back(d.property, d.value);
  };
  for (const bool important : {false, true}) {
    for (const detail::CssRule* r : rules)
      for (const detail::CssDeclaration& d : *r->declarations)
        if (d.important == important) take(d);
    for (const detail::CssDeclaration& d : style_decls)
      if (d.important == important) take(d);
  }
  // font-size first: the element's own em and ex lengths (stroke-width among them) use it.
  for (auto it = decls.rbegin(); it != decls.rend(); ++it) {
    if (it->first != "font-size") continue;
    if (const auto fs = font_size(it->second, parent.vp.em)) ctx.vp.em = *fs;
    break;
  }
  std::optional<std::string> fill_v, stroke_v;
  for (auto& [k, v] : decls) {
    if (v == "inherit") continue;  // the inherited value is already in place
    if (k == "fill") fill_v = v;
    else if (k == "stroke") stroke_v = v;
    else if (k == "color") {
      if (auto c = parse_color_value(v)) ctx.style.color = *c;
    } else if (k == "fill-rule") {
      if (v == "evenodd") ctx.style.fill_rule = FillRule::EvenOdd;
      else if (v == "nonzero") ctx.style.fill_rule = FillRule::NonZero;
    } else if (k == "stroke-width") {
      bool ok = true;
      if (auto w = length(v, 2, ctx.vp, ok); ok && *w >= 0) {
        ctx.style.stroke_width = *w;
        ctx.style.stroke_scale = ctx.ctm.max_scale();
      }
    } else if (k == "display") {
      if (trim(v) == "none") return false;
    } else if (k == "visibility") {
      ctx.style.visible = !(v == "hidden" || v == "collapse");
    } else if (k == "fill-opacity" || k == "stroke-opacity") {
      std::size_t j = 0;
      if (auto o = detail::parse_number(v, j)) {
        double x = *o;
        if (j < v.size() && v[j] == '%') x /= 100;
        (k == "fill-opacity" ? ctx.style.fill_opacity : ctx.style.stroke_opacity) = std::clamp(x, 0.0, 1.0);
      }
    }
  }
  auto paint = [&](const std::string& v, Paint& out, const char* prop) {
    const std::string_view s = trim(v);
    if (s == "none") {
      out = {Paint::None, {}};
    } else if (s == "currentColor") {
      out = {Paint::Current, {}};
    } else if (s.rfind("url(", 0) == 0) {
      // Gradients and patterns: take the fallback colour if given, else the first stop colour.
      const auto close = s.find(')');
      const std::string_view rest = close == std::string_view::npos ? "" : trim(s.substr(close + 1));
      std::string ref(close == std::string_view::npos ? "" : trim(s.substr(4, close - 4)));
      if (!ref.empty() && (ref.front() == '\'' || ref.front() == '"')) ref = ref.substr(1, ref.size() - 2);
      if (!rest.empty()) {
        if (rest == "none") out = {Paint::None, {}};
        else if (auto c = parse_color_value(rest)) out = {Paint::Rgb, *c};
        return;
      }
      std::optional<Color> stop;
      if (ref.size() > 1 && ref[0] == '#') {
        auto it = ids_.find(ref.substr(1));
        for (int hops = 0; it != ids_.end() && hops < 8 && !stop; ++hops) {
          for (pugi::xml_node c = it->second.child("stop"); c; c = c.next_sibling("stop")) {
            std::string sc(attr(c, "stop-color"));
            const std::string_view st = attr(c, "style");
            if (auto p = st.find("stop-color:"); p != std::string_view::npos) {
              sc = std::string(trim(st.substr(p + 11, st.find(';', p) - p - 11)));
            }
            stop = sc.empty() ? Color{} : parse_color_value(sc);
            break;
          }
          std::string_view href = attr(it->second, "href");
          if (href.empty()) href = attr(it->second, "xlink:href");
          if (href.size() < 2 || href[0] != '#') break;
          it = ids_.find(std::string(href.substr(1)));
        }
      }
      warn("paint-server", prop,
           std::string("gradient or pattern ") + prop + " approximated by a single colour", loc(n));
      out = stop ? Paint{Paint::Rgb, *stop} : Paint{Paint::None, {}};
    } else if (auto c = parse_color_value(s)) {
      out = {Paint::Rgb, *c};
    } else {
      warn("invalid-attribute", prop, std::string("invalid ") + prop + " \"" + v + "\"; inherited value used", loc(n));
    }
  };
  if (fill_v) paint(*fill_v, ctx.style.fill, "fill");
  if (stroke_v) paint(*stroke_v, ctx.style.stroke, "stroke");
  // currentColor is inherited as itself and resolved where it paints, against the color there
  // (CSS Color 4, as browsers do).
  return true;
}

// SVG's conditional processing: an element whose requiredExtensions, systemLanguage (or
// requiredFeatures, in SVG 1.1) do not hold is not rendered, and a <switch> renders its first
// child whose conditions hold. kerf implements no extension, so any requiredExtensions (even
// empty) fails (Illustrator's <switch> puts its own data first that way); systemLanguage holds
// when one of its tags is SvgOptions::language or starts with it and a '-'; requiredFeatures
// holds unless empty (SVG 2 dropped it; browsers treat it so).
bool Reader::conditions_pass(const pugi::xml_node& n) const {
  if (n.attribute("requiredExtensions")) return false;
  if (const pugi::xml_attribute f = n.attribute("requiredFeatures"); f && trim(f.value()).empty()) return false;
  if (const pugi::xml_attribute l = n.attribute("systemLanguage")) {
    const std::string_view v = l.value();
    const std::string_view want = opt_.language;
    bool any = false;
    std::size_t i = 0;
    while (i <= v.size() && !any) {
      std::size_t comma = v.find(',', i);
      if (comma == std::string_view::npos) comma = v.size();
      const std::string_view tag = trim(v.substr(i, comma - i));
      i = comma + 1;
      any = !want.empty() && (iequals(tag, want) ||
                              (tag.size() > want.size() && tag[want.size()] == '-' && iequals(tag.substr(0, want.size()), want)));
    }
    if (!any) return false;
  }
  return true;
}

// The DTD's internal entities whose replacement is plain text (no markup, no references), by name;
// `others` is set when it declares any other kind (external, parameter, or with markup or
// references), which kerf does not expand.
std::unordered_map<std::string, std::string> text_entities(std::string_view dtd, bool& others) {
  std::unordered_map<std::string, std::string> out;
  for (std::size_t i = dtd.find("<!ENTITY"); i != std::string_view::npos; i = dtd.find("<!ENTITY", i)) {
    i += 8;
    while (i < dtd.size() && detail::is_svg_space(dtd[i])) ++i;
    if (i < dtd.size() && dtd[i] == '%') {
      others = true;
      continue;
    }
    const std::size_t b = i;
    while (i < dtd.size() && !detail::is_svg_space(dtd[i]) && dtd[i] != '"' && dtd[i] != '\'' && dtd[i] != '>') ++i;
    const std::string name(dtd.substr(b, i - b));
    while (i < dtd.size() && detail::is_svg_space(dtd[i])) ++i;
    if (name.empty() || i >= dtd.size() || (dtd[i] != '"' && dtd[i] != '\'')) {
      others = true;  // SYSTEM or PUBLIC: external
      continue;
    }
    const char q = dtd[i];
    const std::size_t e = dtd.find(q, i + 1);
    if (e == std::string_view::npos) break;
    const std::string_view value = dtd.substr(i + 1, e - i - 1);
    i = e + 1;
    if (value.find_first_of("<&%") != std::string_view::npos) {
      others = true;
      continue;
    }
    out.emplace(name, std::string(value));  // the first declaration binds, as XML has it
  }
  return out;
}

// Appends a character reference's code point as UTF-8, U+FFFD for what XML does not allow.
void append_xml_char(std::string& o, std::uint32_t c) {
  const bool ok = (c == 0x9 || c == 0xA || c == 0xD || (c >= 0x20 && c < 0xD800) || (c >= 0xE000 && c < 0xFFFE) ||
                   (c >= 0x10000 && c <= 0x10FFFF));
  detail::append_code_point(o, ok ? c : 0xFFFD);
}

// Text with its references resolved as XML does: the five predefined entities, character
// references (&#n; &#xh;) and the document's plain-text entities; any other reference is left as
// written and counted in `unresolved`.
std::string resolve_text(std::string_view in, const std::unordered_map<std::string, std::string>& ents, std::size_t& unresolved) {
  std::string o;
  o.reserve(in.size());
  std::size_t i = 0;
  while (i < in.size()) {
    const std::size_t amp = in.find('&', i);
    o.append(in.substr(i, (amp == std::string_view::npos ? in.size() : amp) - i));
    if (amp == std::string_view::npos) break;
    const std::size_t semi = in.find(';', amp + 1);
    const std::string_view ref = semi == std::string_view::npos ? std::string_view{} : in.substr(amp + 1, semi - amp - 1);
    i = amp + 1;
    if (ref.empty() || ref.size() > 64) {
      o += '&', ++unresolved;
      continue;
    }
    i = semi + 1;
    if (ref[0] == '#') {
      const bool hex = ref.size() > 1 && (ref[1] == 'x');
      std::uint32_t c = 0;
      bool digits = ref.size() > (hex ? 2u : 1u);
      for (std::size_t k = hex ? 2 : 1; k < ref.size() && digits; ++k) {
        const char d = ref[k];
        const int v = d >= '0' && d <= '9' ? d - '0' : hex && d >= 'a' && d <= 'f' ? d - 'a' + 10 : hex && d >= 'A' && d <= 'F' ? d - 'A' + 10 : -1;
        if (v < 0) digits = false;
        else c = std::min<std::uint32_t>(c * (hex ? 16 : 10) + static_cast<std::uint32_t>(v), 0x110000);
      }
      if (digits) append_xml_char(o, c);
      else o.append(in.substr(amp, semi + 1 - amp)), ++unresolved;
      continue;
    }
    static const std::pair<std::string_view, char> kPredefined[] = {{"lt", '<'}, {"gt", '>'}, {"amp", '&'}, {"apos", '\''}, {"quot", '"'}};
    bool done = false;
    for (const auto& [n, c] : kPredefined)
      if (ref == n) o += c, done = true;
    if (done) continue;
    if (auto it = ents.find(std::string(ref)); it != ents.end()) {
      o += it->second;
    } else {
      o.append(in.substr(amp, semi + 1 - amp)), ++unresolved;
    }
  }
  return o;
}

// Resolves the references in every attribute value and text node (not CDATA) once, in place,
// after parsing: plain-text entities are what old Illustrator files declare their namespaces and
// styles with (xmlns="&ns_svg;", style="&st0;"). Expansion is linear: no replacement holds a
// reference, and the text may grow to the byte limit at most (beyond it, LimitExceeded).
std::optional<Error> Reader::resolve_references() {
  bool others = false;
  std::unordered_map<std::string, std::string> ents;
  for (pugi::xml_node c = doc_.first_child(); c; c = c.next_sibling())
    if (c.type() == pugi::node_doctype) ents = text_entities(c.value(), others);
  std::size_t unresolved = 0, total = 0;
  std::vector<pugi::xml_node> stack{doc_.document_element()};
  auto grow = [&](std::size_t before, std::size_t after) -> bool {
    total += after > before ? after - before : 0;
    return total <= opt_.max_bytes;
  };
  while (!stack.empty()) {
    const pugi::xml_node n = stack.back();
    stack.pop_back();
    if (!n) continue;
    for (pugi::xml_attribute a = n.first_attribute(); a; a = a.next_attribute()) {
      const std::string_view v = a.value();
      if (v.find('&') == std::string_view::npos) continue;
      const std::string t = resolve_text(v, ents, unresolved);
      if (!grow(v.size(), t.size())) return Error{ErrorKind::LimitExceeded, "entity references expand beyond the byte limit", loc(n)};
      a.set_value(t.c_str());
    }
    for (pugi::xml_node c = n.last_child(); c; c = c.previous_sibling()) {
      if (c.type() == pugi::node_element) {
        stack.push_back(c);
      } else if (c.type() == pugi::node_pcdata && std::string_view(c.value()).find('&') != std::string_view::npos) {
        const std::string_view v = c.value();
        const std::string t = resolve_text(v, ents, unresolved);
        if (!grow(v.size(), t.size())) return Error{ErrorKind::LimitExceeded, "entity references expand beyond the byte limit", loc(n)};
        c.set_value(t.c_str());
      }
    }
  }
  if (others || unresolved > 0) {
    pugi::xml_node where = doc_.document_element();
    for (pugi::xml_node c = doc_.first_child(); c; c = c.next_sibling())
      if (c.type() == pugi::node_doctype) where = c;
    warn("entities-not-expanded", "doctype",
         "DTD entities other than plain text (external, parameter, or holding markup or references) are not expanded "
         "(a safety measure); references to them stay as written",
         loc(where));
  }
  return std::nullopt;
}

// Every <style> sheet of the document (wherever it stands, as CSS applies), in document order,
// before anything is drawn; a sheet of another type than text/css is skipped with a warning.
// `styles` are the elements named style, in document order; those in the SVG namespace count.
void Reader::read_style_sheets(const std::vector<pugi::xml_node>& styles) {
  for (const pugi::xml_node& n : styles) {
    bool is_svg = false;
    if (local_name(n, is_svg) != "style" || !is_svg) continue;
    std::string type(trim(attr(n, "type")));
    for (char& c : type) c = detail::ascii_lower(c);
    if (!type.empty() && type != "text/css") {
      warn("skipped-element", "style-type", "<style type=\"" + type + "\"> is not CSS; skipped", loc(n));
      continue;
    }
    std::string text;
    pugi::xml_node first_text;
    for (pugi::xml_node c = n.first_child(); c; c = c.next_sibling())
      if (c.type() == pugi::node_pcdata || c.type() == pugi::node_cdata) {
        if (!first_text) first_text = c;
        text += c.value();
      }
    std::vector<detail::CssSkipped> skipped;
    css_.add(text, skipped);
    for (const detail::CssSkipped& k : skipped) {
      Location l = loc(n);
      // The position in the sheet when it is one text node (for CDATA, past "<![CDATA[").
      if (first_text && first_text.offset_debug() >= 0 && text == first_text.value()) {
        const std::size_t base = static_cast<std::size_t>(first_text.offset_debug()) +
                                 (first_text.type() == pugi::node_cdata ? 9 : 0);
        if (base + k.offset < text_.size()) line_col(base + k.offset, l.line, l.column);
      }
      warn("css-skipped", k.what.substr(0, k.what.find(" (")), k.what + " is not applied", l);
    }
  }
  if (!css_.empty()) css_match_.emplace(css_, css_access_, css_budget_);
}

std::string Reader::shape_id(const pugi::xml_node& n, const Ctx& ctx) {
  const std::string_view id = attr(n, "id");
  std::string base = !id.empty() && !duplicate_ids_.count(std::string(id)) ? std::string(id) : ctx.path;
  std::string full = ctx.id_prefix + base;
  // A second instance of the same element at the same prefix cannot happen (cycles are refused),
  // but keep ids unique whatever the document does.
  if (!used_shape_ids_.insert(full).second) {
    for (int k = 2;; ++k) {
      std::string alt = full + "~" + std::to_string(k);
      if (used_shape_ids_.insert(alt).second) return alt;
    }
  }
  return full;
}

bool Reader::emit(const pugi::xml_node& n, const Ctx& ctx, const std::string& element,
                  std::vector<Subpath> subpaths, const std::optional<PathDataError>& perr) {
  const std::string id = shape_id(n, ctx);
  if (perr) {
    Location l = loc(n, id);
    warn("path-data", id + std::to_string(l.line),
         "malformed path data at offset " + std::to_string(perr->offset) + ": " + perr->message +
             "; the path is drawn up to that point",
         l);
  }
  if (!ctx.style.visible) {
    warn("hidden", "visibility", "elements with visibility:hidden are not drawn", loc(n, id));
    return true;
  }
  ArtShape sh;
  sh.id = id;
  sh.element = element;
  sh.where = loc(n, id);
  auto resolve = [&](const Paint& p, double opacity) -> std::optional<Color> {
    if (p.kind != Paint::Rgb && p.kind != Paint::Current) return std::nullopt;
    Color c = p.kind == Paint::Current ? ctx.style.color : p.color;
    c.a = static_cast<std::uint8_t>(std::lround(c.a * opacity));
    return c;
  };
  sh.style.fill = resolve(ctx.style.fill, ctx.style.fill_opacity);
  sh.style.stroke = resolve(ctx.style.stroke, ctx.style.stroke_opacity);
  sh.style.fill_rule = ctx.style.fill_rule;
  sh.style.stroke_width_mm = ctx.style.stroke_width * ctx.style.stroke_scale;
  sh.first_curve = static_cast<std::uint32_t>(art_.curves.size());
  const auto shape_index = static_cast<std::uint32_t>(art_.shapes.size());
  const Affine& m = ctx.ctm;
  for (std::size_t k = 0; k < subpaths.size(); ++k) {
    Subpath& sp = subpaths[k];
    ArtCurve c;
    c.id = id + "#" + std::to_string(k);
    c.shape = shape_index;
    c.closed = sp.closed;
    c.segments.reserve(sp.segments.size());
    for (Segment s : sp.segments) {
      for (int i = 0; i <= s.degree(); ++i) {
        s.p[i] = m.apply(s.p[i]);
        if (!is_finite(s.p[i]) || std::abs(s.p[i].x) > opt_.max_coordinate_mm ||
            std::abs(s.p[i].y) > opt_.max_coordinate_mm) {
          error_ = Error{ErrorKind::InvalidInput,
                         "coordinate beyond the accepted range of ±" + std::to_string(opt_.max_coordinate_mm) +
                             " mm after transforms",
                         loc(n, id)};
          return false;
        }
      }
      for (int i = s.degree() + 1; i < 4; ++i) s.p[i] = s.p[s.degree()];
      // Transforms are applied point by point, so chained segments stay exactly chained; a
      // segment that collapsed (degenerate transform, or below double resolution) is dropped.
      if (s.is_point()) continue;
      c.segments.push_back(s);
    }
    if (c.segments.empty()) {
      ++dropped_dots_;
      continue;
    }
    // A closed curve ends exactly at its start, even after rounding in the transform.
    if (c.closed && !(c.segments.back().end() == c.segments.front().start())) {
      Segment& last = c.segments.back();
      last.p[last.degree()] = c.segments.front().start();
      for (int i = last.degree() + 1; i < 4; ++i) last.p[i] = last.p[last.degree()];
    }
    // SVG fills an open subpath as if a straight line joined its end to its start. That line
    // bounds the filled region, so it is a cut: it becomes the curve's last segment, marked
    // implied. Skipped where the subpath lies on one line (no area to fill, nothing to bound).
    if (!c.closed && sh.style.fill && sh.style.fill->a > 0 && !(c.segments.back().end() == c.segments.front().start()) &&
        !collinear(c.segments)) {
      c.segments.push_back(Segment::line(c.segments.back().end(), c.segments.front().start()));
      c.closed = true;
      c.implied_close = true;
      warn("implied-close", "fill",
           "open subpath(s) of filled shapes closed with the straight line SVG fills them with; each line is a cut",
           loc(n, id));
    }
    segments_ += c.segments.size();
    if (segments_ > opt_.max_segments) {
      error_ = Error{ErrorKind::LimitExceeded,
                     "the drawing has more than " + std::to_string(opt_.max_segments) + " segments", loc(n, id)};
      return false;
    }
    art_.curves.push_back(std::move(c));
  }
  sh.curve_count = static_cast<std::uint32_t>(art_.curves.size()) - sh.first_curve;
  if (sh.curve_count > 0) art_.shapes.push_back(std::move(sh));
  return true;
}

bool Reader::shape(const pugi::xml_node& n, const Ctx& ctx, const std::string& element) {
  const double s = ctx.ctm.max_scale();
  const double arc_tol = s > 0 ? opt_.arc_tolerance_mm / s : 1.0;
  PathDataOptions po;
  po.arc_tolerance = arc_tol;
  // One more than what remains, so that a path passing the limit is caught as LimitExceeded below.
  po.max_segments = opt_.max_segments - std::min(opt_.max_segments, segments_) + 1;
  const Viewport& vp = ctx.vp;
  std::vector<Subpath> sps;
  std::optional<PathDataError> perr;
  auto len = [&](const char* a, int axis, double fallback = 0) {
    return length_attr(n, a, axis, vp, fallback, ctx.path);
  };
  auto points_of = [&](bool closed) {
    const std::string_view v = attr(n, "points");
    std::vector<double> nums;
    std::size_t i = 0;
    while (true) {
      while (i < v.size() && (detail::is_svg_space(v[i]) || v[i] == ',')) ++i;
      if (i >= v.size()) break;
      const auto x = detail::parse_number(v, i);
      if (!x) {
        perr = PathDataError{i, "invalid number in points"};
        break;
      }
      nums.push_back(*x);
    }
    if (nums.size() % 2) {
      nums.pop_back();
      if (!perr) perr = PathDataError{v.size(), "odd number of coordinates in points; the last is ignored"};
    }
    Subpath sp;
    for (std::size_t k = 2; k + 1 < nums.size(); k += 2) {
      const Segment seg = Segment::line({nums[k - 2], nums[k - 1]}, {nums[k], nums[k + 1]});
      if (!seg.is_point()) sp.segments.push_back(seg);
    }
    if (closed && nums.size() >= 4) {
      const Point a{nums[nums.size() - 2], nums.back()}, b{nums[0], nums[1]};
      if (!(a == b)) sp.segments.push_back(Segment::line(a, b));
    }
    sp.closed = closed;
    if (!nums.empty()) sps.push_back(std::move(sp));
  };
  auto ellipse = [&](double cx, double cy, double rx, double ry) {
    Subpath sp;
    const Point p0{cx + rx, cy}, p1{cx, cy + ry}, p2{cx - rx, cy}, p3{cx, cy - ry};
    append_arc(p0, rx, ry, 0, false, true, p1, arc_tol, sp.segments);
    append_arc(p1, rx, ry, 0, false, true, p2, arc_tol, sp.segments);
    append_arc(p2, rx, ry, 0, false, true, p3, arc_tol, sp.segments);
    append_arc(p3, rx, ry, 0, false, true, p0, arc_tol, sp.segments);
    sp.closed = true;
    sps.push_back(std::move(sp));
  };
  auto bad_size = [&](const char* what) {
    warn("invalid-attribute", element + what, "<" + element + "> with a negative " + what + " is not drawn",
         loc(n, ctx.path));
  };
  // rx and ry of a rect or an ellipse: "auto" (or absent, or invalid, or negative: SVG 2 makes
  // those "auto", with a warning) takes the other's value.
  auto corner_radii = [&](double& rx, double& ry) {
    auto one = [&](const char* a, int axis) -> std::optional<double> {
      const std::string_view v = trim(attr(n, a));
      if (v.empty() || v == "auto") return std::nullopt;
      const double r = len(a, axis, -1);  // -1 when invalid (len warns): auto
      if (r < 0) {
        if (v.front() == '-')
          warn("invalid-attribute", element + a, "<" + element + "> with a negative " + a + ": taken as auto", loc(n, ctx.path));
        return std::nullopt;
      }
      return r;
    };
    const auto x = one("rx", 0), y = one("ry", 1);
    rx = x ? *x : y ? *y : 0;
    ry = y ? *y : x ? *x : 0;
  };
  if (element == "path") {
    PathData pd = parse_path_data(attr(n, "d"), po);
    sps = std::move(pd.subpaths);
    perr = pd.error;
  } else if (element == "line") {
    Subpath sp;
    const Segment seg = Segment::line({len("x1", 0), len("y1", 1)}, {len("x2", 0), len("y2", 1)});
    if (!seg.is_point()) sp.segments.push_back(seg);
    sps.push_back(std::move(sp));
  } else if (element == "polyline" || element == "polygon") {
    points_of(element == "polygon");
  } else if (element == "rect") {
    const double x = len("x", 0), y = len("y", 1), w = len("width", 0), h = len("height", 1);
    if (w < 0 || h < 0) {
      bad_size("width or height");
    } else if (w > 0 && h > 0) {
      double rx = 0, ry = 0;
      corner_radii(rx, ry);
      rx = std::clamp(rx, 0.0, w / 2);
      ry = std::clamp(ry, 0.0, h / 2);
      Subpath sp;
      sp.closed = true;
      auto& out = sp.segments;
      auto line = [&](Point a, Point b) {
        if (!(a == b)) out.push_back(Segment::line(a, b));
      };
      const bool round = rx > 0 && ry > 0;
      const Point a{x + (round ? rx : 0), y}, b{x + w - (round ? rx : 0), y};
      line(a, b);
      if (round) append_arc(b, rx, ry, 0, false, true, {x + w, y + ry}, arc_tol, out);
      const Point c{x + w, y + (round ? ry : 0)}, d{x + w, y + h - (round ? ry : 0)};
      line(c, d);
      if (round) append_arc(d, rx, ry, 0, false, true, {x + w - rx, y + h}, arc_tol, out);
      const Point e{x + w - (round ? rx : 0), y + h}, f{x + (round ? rx : 0), y + h};
      line(e, f);
      if (round) append_arc(f, rx, ry, 0, false, true, {x, y + h - ry}, arc_tol, out);
      const Point g{x, y + h - (round ? ry : 0)}, hh{x, y + (round ? ry : 0)};
      line(g, hh);
      if (round) append_arc(hh, rx, ry, 0, false, true, a, arc_tol, out);
      sps.push_back(std::move(sp));
    }
  } else if (element == "circle") {
    const double r = len("r", 2);
    if (r < 0) bad_size("r");
    else if (r > 0) ellipse(len("cx", 0), len("cy", 1), r, r);
  } else if (element == "ellipse") {
    double rx = 0, ry = 0;
    corner_radii(rx, ry);
    if (rx > 0 && ry > 0) ellipse(len("cx", 0), len("cy", 1), rx, ry);
  }
  return emit(n, ctx, element, std::move(sps), perr);
}

bool Reader::use(const pugi::xml_node& n, const Ctx& ctx) {
  std::string_view href = attr(n, "href");
  if (href.empty()) href = attr(n, "xlink:href");
  href = trim(href);
  if (href.size() < 2 || href[0] != '#') {
    warn("unsupported", "use-href", "<use> without a local #id reference is not drawn", loc(n, ctx.path));
    return true;
  }
  auto it = ids_.find(std::string(href.substr(1)));
  if (it == ids_.end()) {
    warn("missing-reference", "use", "<use> refers to a missing id " + std::string(href), loc(n, ctx.path));
    return true;
  }
  const pugi::xml_node target = it->second;
  // Refuse cycles: the target must not be an instance in progress nor an ancestor of the <use>.
  const void* key = target.internal_object();
  if (std::find(use_stack_.begin(), use_stack_.end(), key) != use_stack_.end()) {
    warn("use-cycle", "use", "<use> of " + std::string(href) + " refers to itself; not drawn", loc(n, ctx.path));
    return true;
  }
  for (pugi::xml_node a = n.parent(); a; a = a.parent())
    if (a == target) {
      warn("use-cycle", "use", "<use> of " + std::string(href) + " refers to its own ancestor; not drawn",
           loc(n, ctx.path));
      return true;
    }
  Ctx inst = ctx;
  const double x = length_attr(n, "x", 0, ctx.vp, 0, ctx.path), y = length_attr(n, "y", 1, ctx.vp, 0, ctx.path);
  inst.ctm = ctx.ctm * Affine::translate(x, y);
  const std::string_view uid = attr(n, "id");
  inst.id_prefix = ctx.id_prefix + (!uid.empty() && !duplicate_ids_.count(std::string(uid)) ? std::string(uid) : ctx.path) + ">";
  use_stack_.push_back(key);
  bool ok = true;
  bool is_svg = false;
  const std::string tname = local_name(target, is_svg);
  const std::string tpath = std::string(href.substr(1));
  if (tname == "symbol" || tname == "svg") {
    Ctx sym = inst;
    if (!resolve_style(target, inst, sym)) {
      use_stack_.pop_back();
      return true;
    }
    const double w = length_attr(n, "width", 0, ctx.vp, length_attr(target, "width", 0, ctx.vp, ctx.vp.w, ctx.path), ctx.path);
    const double h = length_attr(n, "height", 1, ctx.vp, length_attr(target, "height", 1, ctx.vp, ctx.vp.h, ctx.path), ctx.path);
    bool has_vb = false;
    Viewport vp;
    const Affine vbm = viewbox_transform(target, w, h, has_vb, vp);
    sym.ctm = inst.ctm * vbm;
    vp.em = sym.vp.em;
    sym.vp = vp;
    sym.path = tpath;
    sym.depth = ctx.depth + 1;
    visit_children(target, sym);
  } else {
    inst.path = tpath;
    ok = visit(target, inst, 1, tname);
  }
  use_stack_.pop_back();
  return ok && !error_;
}

// About how many elements visiting n draws, <use> instances expanded (saturating above 2^40):
// the guard that refuses a <use> bomb (each level instancing the one below twice: 2^40
// elements from 2 kB) before expanding it, where counting visits would first build a million
// shapes. An estimate, not the limit itself: it counts hidden and foreign-namespace elements
// (too many) and nothing deeper than the depth limit (too few); visit() counts exactly.
std::uint64_t Reader::expansion(const pugi::xml_node& n, int depth, std::unordered_map<const void*, std::uint64_t>& memo,
                                std::vector<const void*>& open) {
  constexpr std::uint64_t kSaturated = std::uint64_t{1} << 40;
  if (n.type() != pugi::node_element || depth > opt_.max_depth) return 0;
  const void* key = n.internal_object();
  if (auto it = memo.find(key); it != memo.end()) return it->second;
  if (std::find(open.begin(), open.end(), key) != open.end()) return 0;  // a cycle: visit() refuses it
  open.push_back(key);
  std::uint64_t total = 1;
  bool is_svg = false;
  const std::string name = local_name(n, is_svg);
  if (name == "use") {
    std::string_view href = attr(n, "href");
    if (href.empty()) href = attr(n, "xlink:href");
    href = trim(href);
    if (href.size() >= 2 && href[0] == '#')
      if (auto it = ids_.find(std::string(href.substr(1))); it != ids_.end()) {
        const pugi::xml_node t = it->second;
        const std::string tname = local_name(t, is_svg);
        if (tname == "symbol" || tname == "svg") {  // instanced as its children, as use() does
          for (pugi::xml_node c = t.first_child(); c && total < kSaturated; c = c.next_sibling())
            total += expansion(c, depth + 2, memo, open);
        } else {
          total += expansion(t, depth + 1, memo, open);
        }
      }
  } else if (!not_rendered(name)) {  // <defs> and the like draw their content only through a <use>
    for (pugi::xml_node c = n.first_child(); c && total < kSaturated; c = c.next_sibling())
      total += expansion(c, depth + 1, memo, open);
  }
  open.pop_back();
  total = std::min(total, kSaturated);
  memo.emplace(key, total);
  return total;
}

void Reader::visit_children(const pugi::xml_node& n, const Ctx& ctx) {
  std::map<std::string, int> counts;
  for (pugi::xml_node c = n.first_child(); c && !error_; c = c.next_sibling()) {
    if (c.type() != pugi::node_element) continue;
    bool is_svg = false;
    const std::string name = local_name(c, is_svg);
    const int idx = ++counts[std::string(c.name())];
    if (!is_svg) continue;  // foreign namespaces (editor metadata) are not drawing content
    if (!visit(c, ctx, idx, name)) return;
  }
}

bool Reader::visit(const pugi::xml_node& n, const Ctx& parent, int sibling_index, const std::string& name) {
  if (error_) return false;
  if (++visited_ > opt_.max_elements) {
    error_ = Error{ErrorKind::LimitExceeded,
                   "the document expands to more than " + std::to_string(opt_.max_elements) +
                       " elements (counting <use> instances)",
                   loc(n)};
    return false;
  }
  if (parent.depth + 1 > opt_.max_depth) {
    error_ = Error{ErrorKind::LimitExceeded,
                   "elements nested deeper than " + std::to_string(opt_.max_depth) + " levels", loc(n)};
    return false;
  }
  static const std::unordered_set<std::string> kSkippedContent = {"text", "image", "foreignObject",
                                                                  "textPath", "video", "audio", "iframe"};
  static const std::unordered_set<std::string> kShapes = {"path", "line", "polyline", "polygon",
                                                          "rect", "circle", "ellipse"};
  Ctx ctx;
  ctx.depth = parent.depth + 1;
  ctx.vp = parent.vp;
  ctx.id_prefix = parent.id_prefix;
  ctx.path = parent.path + "/" + std::string(n.name()) + "[" + std::to_string(sibling_index) + "]";
  if (name == "style") return true;  // read before the traversal (read_style_sheets)
  if (!conditions_pass(n)) return true;
  if (name == "font") {
    warn("skipped-element", "font", "SVG fonts (<font>/<glyph>) are not drawn", loc(n));
    return true;
  }
  if (not_rendered(name)) return true;
  if (kSkippedContent.count(name)) {
    warn("skipped-element", name, "<" + name + "> elements are not converted to curves and were skipped", loc(n));
    return true;
  }
  ctx.ctm = parent.ctm;
  if (const std::string_view t = attr(n, "transform"); !t.empty()) {
    const auto m = parse_transform(t);
    if (!m) {
      warn("invalid-attribute", "transform", "invalid transform=\"" + std::string(t) + "\"; ignored", loc(n));
    } else {
      ctx.ctm = parent.ctm * *m;
      if (!ctx.ctm.is_finite()) {
        error_ = Error{ErrorKind::InvalidInput, "transform overflows to a non-finite value", loc(n)};
        return false;
      }
    }
  }
  if (!resolve_style(n, parent, ctx)) return true;  // display: none
  for (const char* a : {"clip-path", "mask", "filter"})
    if (!attr(n, a).empty() && attr(n, a) != "none")
      warn("ignored-attribute", a, std::string(a) + " is not applied; the unclipped geometry is used", loc(n));
  for (const char* a : {"marker-start", "marker-mid", "marker-end"})
    if (!attr(n, a).empty() && attr(n, a) != "none")
      warn("ignored-attribute", "marker", "markers are not drawn", loc(n));
  if (kShapes.count(name)) return shape(n, ctx, name);
  if (name == "g" || name == "a") {
    visit_children(n, ctx);
    return !error_;
  }
  if (name == "switch") {  // the first child whose conditions hold
    for (pugi::xml_node c = n.first_child(); c; c = c.next_sibling()) {
      if (c.type() != pugi::node_element) continue;
      bool is_svg = false;
      const std::string cn = local_name(c, is_svg);
      if (is_svg && conditions_pass(c)) return visit(c, ctx, 1, cn);
    }
    return true;
  }
  if (name == "use") return use(n, ctx);
  if (name == "svg") {  // nested viewport
    const double x = length_attr(n, "x", 0, parent.vp, 0, ctx.path), y = length_attr(n, "y", 1, parent.vp, 0, ctx.path);
    const double w = length_attr(n, "width", 0, parent.vp, parent.vp.w, ctx.path);
    const double h = length_attr(n, "height", 1, parent.vp, parent.vp.h, ctx.path);
    bool has_vb = false;
    Viewport vp;
    const Affine vbm = viewbox_transform(n, w, h, has_vb, vp);
    // The viewport in mm: a parallelogram under the transforms above it.
    const std::array<Point, 4> corner = {ctx.ctm.apply(Point{x, y}), ctx.ctm.apply(Point{x + w, y}),
                                         ctx.ctm.apply(Point{x + w, y + h}), ctx.ctm.apply(Point{x, y + h})};
    ctx.ctm = ctx.ctm * Affine::translate(x, y) * vbm;
    vp.em = ctx.vp.em;
    ctx.vp = vp;
    const std::size_t first = art_.curves.size();
    visit_children(n, ctx);
    // SVG clips a nested viewport's content to it (overflow hidden, the default); kerf does not
    // clip, and says so where some control point of the content lies outside the viewport.
    bool clips = !(attr(n, "overflow") == "visible" || attr(n, "overflow") == "auto");
    for (const detail::CssDeclaration& d : detail::css_parse_declarations(attr(n, "style")))
      if (d.property == "overflow") clips = !(d.value == "visible" || d.value == "auto");
    const double scale = std::max({std::abs(corner[2].x - corner[0].x), std::abs(corner[2].y - corner[0].y),
                                   std::abs(corner[1].x - corner[3].x), std::abs(corner[1].y - corner[3].y)});
    auto inside = [&](Point p) {
      double sign = 0;
      for (int k = 0; k < 4; ++k) {
        const Point a = corner[static_cast<std::size_t>(k)], b = corner[static_cast<std::size_t>((k + 1) % 4)];
        const double c = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
        if (std::abs(c) <= 1e-9 * scale * scale) continue;  // on this side's line (within rounding)
        if (sign == 0) sign = c;
        else if ((c > 0) != (sign > 0)) return false;
      }
      return true;
    };
    bool outside = false;
    for (std::size_t k = first; k < art_.curves.size() && clips && !outside; ++k)
      for (const Segment& sg : art_.curves[k].segments)
        for (int i = 0; i <= sg.degree() && !outside; ++i) outside = !inside(sg.p[static_cast<std::size_t>(i)]);
    if (outside)
      warn("ignored-attribute", "nested-svg-clip",
           "a nested <svg> viewport's content reaches beyond it and is not clipped here", loc(n));
    return !error_;
  }
  warn("skipped-element", name, "unknown element <" + name + "> skipped with its content", loc(n));
  return true;
}

Expected<Art> Reader::run() {
  if (text_.size() > opt_.max_bytes)
    return Error{ErrorKind::LimitExceeded,
                 "document of " + std::to_string(text_.size()) + " bytes exceeds the limit of " +
                     std::to_string(opt_.max_bytes),
                 {}};
  if (!(opt_.arc_tolerance_mm > 0) || !std::isfinite(opt_.arc_tolerance_mm))
    return Error{ErrorKind::InvalidArgument, "arc tolerance must be a positive finite number of mm", {}};
  line_starts_.push_back(0);
  for (std::size_t i = 0; i < text_.size(); ++i)
    if (text_[i] == '\n') line_starts_.push_back(i + 1);
  // pugixml does no DTD processing and here resolves no references either: resolve_references
  // does, expanding only entities of plain text (no "billion laughs").
  const pugi::xml_parse_result r = doc_.load_buffer(text_.data(), text_.size(),
                                                    (pugi::parse_default & ~pugi::parse_escapes) | pugi::parse_doctype,
                                                    pugi::encoding_auto);
  if (!r) {
    Location l;
    line_col(std::min(static_cast<std::size_t>(std::max<std::ptrdiff_t>(r.offset, 0)), text_.size()), l.line, l.column);
    return Error{ErrorKind::Parse, std::string("XML is not well-formed: ") + r.description(), l};
  }
  if (auto e = resolve_references()) return *e;
  // Count elements and index ids, iteratively (documents can be deeply nested).
  // <style> elements are gathered on the way, in document order.
  std::size_t elements = 0;
  std::vector<pugi::xml_node> stack{doc_.document_element()}, styles;
  while (!stack.empty()) {
    const pugi::xml_node n = stack.back();
    stack.pop_back();
    if (!n) continue;
    if (++elements > opt_.max_elements)
      return Error{ErrorKind::LimitExceeded,
                   "the document has more than " + std::to_string(opt_.max_elements) + " elements", loc(n)};
    if (CssAccess::name(n) == "style") styles.push_back(n);
    if (const char* id = n.attribute("id").value(); *id) {
      if (!ids_.emplace(id, n).second && duplicate_ids_.insert(id).second)
        warn("duplicate-id", id, std::string("id \"") + id + "\" is used more than once; the first is referenced, "
             "and curves of the others are named by document path", loc(n));
    }
    for (pugi::xml_node c = n.last_child(); c; c = c.previous_sibling())
      if (c.type() == pugi::node_element) stack.push_back(c);
  }
  css_budget_ = kCssMatchBudget + kCssMatchPerElement * elements;
  const pugi::xml_node root = doc_.document_element();
  bool is_svg = false;
  if (!root || local_name(root, is_svg) != "svg" || !is_svg)
    return Error{ErrorKind::InvalidInput, "the document's root element is not <svg>", root ? loc(root) : Location{}};

  read_style_sheets(styles);
  // Document size: width/height with units give the physical size; user units map via viewBox.
  auto abs_length_mm = [&](const char* a, bool& physical, bool& present) -> double {
    const std::string_view v = trim(attr(root, a));
    present = !v.empty() && v.back() != '%';
    if (!present) return 0;
    std::size_t i = 0;
    const auto num = detail::parse_number(v, i);
    const std::string_view unit = num ? trim(v.substr(i)) : std::string_view{};
    // mm per unit, computed directly so that "100mm" is exactly 100.
    double f = 0;
    physical = true;
    if (unit == "mm") f = 1;
    else if (unit == "cm") f = 10;
    else if (unit == "in") f = 25.4;
    else if (unit == "pt") f = 25.4 / 72;
    else if (unit == "pc") f = 25.4 / 6;
    else if (unit == "Q") f = 0.25;
    else {
      physical = false;
      if (unit.empty() || unit == "px") f = 25.4 / 96;
      else if (unit == "em") f = 16 * 25.4 / 96;
      else if (unit == "ex") f = 8 * 25.4 / 96;
    }
    if (!num || f == 0 || !(*num > 0)) {
      present = false;
      warn("invalid-attribute", a,
           std::string(!num || f == 0 ? "invalid " : "non-positive ") + a + " on the root <svg>; ignored", loc(root));
      return 0;
    }
    return *num * f;
  };
  bool pw = false, ph = false, hw = false, hh = false;
  double wmm = abs_length_mm("width", pw, hw), hmm = abs_length_mm("height", ph, hh);
  // viewBox size in user units (px when no other size is known).
  double vbw = 0, vbh = 0;
  if (const auto vbox = viewbox(root, false)) vbw = (*vbox)[2], vbh = (*vbox)[3];  // reported below
  if (!hw && !hh && vbw > 0) {
    wmm = vbw / kPxPerMm, hmm = vbh / kPxPerMm;
  } else if (!hw && hh && vbh > 0) {
    wmm = hmm * vbw / vbh;
  } else if (hw && !hh && vbw > 0) {
    hmm = wmm * vbh / vbw;
  } else if (!hw || !hh) {
    wmm = hw ? wmm : 100 / kPxPerMm;
    hmm = hh ? hmm : 100 / kPxPerMm;
  }
  if (!(pw && ph))
    warn("no-physical-size", "root",
         "the document has no physical size (width/height in mm, cm, in, pt or pc); user units are taken as px at 96 px/in",
         loc(root));
  Ctx ctx;
  bool has_vb = false;
  Viewport vp;
  const Affine vbm = viewbox_transform(root, wmm, hmm, has_vb, vp);
  ctx.ctm = has_vb ? vbm : Affine::scale(1 / kPxPerMm, 1 / kPxPerMm);
  ctx.vp = has_vb ? vp : Viewport{wmm * kPxPerMm, hmm * kPxPerMm};
  ctx.style.stroke_scale = ctx.ctm.max_scale();
  ctx.path = "svg";
  art_.width_mm = wmm;
  art_.height_mm = hmm;
  if (!resolve_style(root, Ctx{ctx}, ctx)) return art_;  // display:none on the root
  {
    // Refuse what expands far beyond the element limit at once (visit() would stop at the
    // limit too, after building that many shapes); 4 x leaves room for the estimate's excess.
    std::unordered_map<const void*, std::uint64_t> memo;
    std::vector<const void*> open;
    if (expansion(root, 0, memo, open) > 4 * static_cast<std::uint64_t>(opt_.max_elements)) {
      // Name the first <use> (in document order) that alone expands beyond the limit.
      Location where = loc(root);
      std::vector<pugi::xml_node> todo{root};
      while (!todo.empty()) {
        const pugi::xml_node n = todo.back();
        todo.pop_back();
        if (auto it = memo.find(n.internal_object()); it != memo.end() && it->second > 4 * static_cast<std::uint64_t>(opt_.max_elements)) {
          bool svg_ns = false;
          if (local_name(n, svg_ns) == "use") {
            where = loc(n);
            break;
          }
        }
        for (pugi::xml_node c = n.last_child(); c; c = c.previous_sibling())
          if (c.type() == pugi::node_element) todo.push_back(c);
      }
      return Error{ErrorKind::LimitExceeded,
                   "the document expands to more than " + std::to_string(opt_.max_elements) + " elements (counting <use> instances)",
                   where};
    }
  }
  visit_children(root, ctx);
  if (error_) return *error_;
  if (art_.curves.empty()) {
    bool defs = false;
    for (const pugi::xml_node c : root.children()) {
      bool svg_ns = false;
      defs = defs || (local_name(c, svg_ns) == "defs" && svg_ns && c.first_child());
    }
    warn("empty-drawing", "root",
         std::string("the document draws no curves") +
             (defs ? " (what its <defs> hold is drawn only where a <use> refers to it)" : ""),
         loc(root));
  }
  if (dropped_dots_ > 0)
    warn("dropped-dots", "dots",
         std::to_string(dropped_dots_) + " subpath(s) of zero length (dots) have no geometry to cut and were dropped", {});
  for (auto& [key, a] : warnings_) {
    Warning w{key.code, a.message, a.first};
    if (a.count > 1) w.message += " (" + std::to_string(a.count) + " times)";
    art_.warnings.push_back(std::move(w));
  }
  std::stable_sort(art_.warnings.begin(), art_.warnings.end(), [](const Warning& x, const Warning& y) {
    return std::tie(x.where.line, x.where.column) < std::tie(y.where.line, y.where.column);
  });
  return std::move(art_);
}

}  // namespace

Expected<Art> read_svg(std::string_view text, const SvgOptions& options) {
  return Reader(text, options).run();
}

Expected<Art> read_svg_file(const std::string& path, const SvgOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{ErrorKind::Io, "cannot open " + path + " for reading", {}};
  in.seekg(0, std::ios::end);
  const auto size = in.tellg();
  if (size < 0) return Error{ErrorKind::Io, "cannot read " + path, {}};
  if (static_cast<std::size_t>(size) > options.max_bytes)
    return Error{ErrorKind::LimitExceeded,
                 path + " has " + std::to_string(static_cast<long long>(size)) + " bytes, over the limit of " +
                     std::to_string(options.max_bytes),
                 {}};
  in.seekg(0);
  std::string text(static_cast<std::size_t>(size), '\0');
  if (!in.read(text.data(), size)) return Error{ErrorKind::Io, "cannot read " + path, {}};
  return read_svg(text, options);
}

}  // namespace kerf
