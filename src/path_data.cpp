// SPDX-License-Identifier: GPL-3.0-or-later
// SVG path-data grammar (SVG 2, "Path data" BNF) and elliptical arcs to cubics.

#include <kerf/path_data.h>

#include "number.h"

#include <cmath>

namespace kerf {

void append_arc(Point from, double rx, double ry, double x_axis_rotation_deg, bool large_arc,
                bool sweep, Point to, double tolerance, std::vector<Segment>& out) {
  if (from == to) return;  // SVG: an arc with identical end points is omitted
  rx = std::abs(rx);
  ry = std::abs(ry);
  if (rx == 0 || ry == 0) {
    out.push_back(Segment::line(from, to));
    return;
  }
  // Endpoint to centre parametrisation (SVG 2, implementation notes B.2.4), with the radius
  // correction of B.2.5.
  const double phi = x_axis_rotation_deg * (3.14159265358979323846 / 180.0);
  const double cphi = std::cos(phi), sphi = std::sin(phi);
  const double hx = 0.5 * (from.x - to.x), hy = 0.5 * (from.y - to.y);
  const double x1p = cphi * hx + sphi * hy;
  const double y1p = -sphi * hx + cphi * hy;
  const double lambda = (x1p * x1p) / (rx * rx) + (y1p * y1p) / (ry * ry);
  if (lambda > 1) {
    const double s = std::sqrt(lambda);
    rx *= s;
    ry *= s;
  }
  const double rx2 = rx * rx, ry2 = ry * ry;
  const double num = rx2 * ry2 - rx2 * y1p * y1p - ry2 * x1p * x1p;
  const double den = rx2 * y1p * y1p + ry2 * x1p * x1p;
  double coef = den > 0 ? std::sqrt(std::max(0.0, num / den)) : 0;
  if (large_arc == sweep) coef = -coef;
  const double cxp = coef * rx * y1p / ry;
  const double cyp = -coef * ry * x1p / rx;
  const double cx = cphi * cxp - sphi * cyp + 0.5 * (from.x + to.x);
  const double cy = sphi * cxp + cphi * cyp + 0.5 * (from.y + to.y);
  auto angle = [](double ux, double uy, double vx, double vy) {
    return std::atan2(ux * vy - uy * vx, ux * vx + uy * vy);
  };
  const double ux = (x1p - cxp) / rx, uy = (y1p - cyp) / ry;
  const double vx = (-x1p - cxp) / rx, vy = (-y1p - cyp) / ry;
  const double theta1 = angle(1, 0, ux, uy);
  double dtheta = angle(ux, uy, vx, vy);
  constexpr double kTwoPi = 2 * 3.14159265358979323846;
  if (!sweep && dtheta > 0) dtheta -= kTwoPi;
  if (sweep && dtheta < 0) dtheta += kTwoPi;

  if (!(std::isfinite(cx) && std::isfinite(cy) && std::isfinite(rx) && std::isfinite(ry) &&
        std::isfinite(theta1) && std::isfinite(dtheta))) {
    // Only for coordinates near the double range (overflow above); such a document is rejected
    // later as out of range, so a line keeps the data well-defined without inventing a shape.
    out.push_back(Segment::line(from, to));
    return;
  }
  // Pieces: the radial error of one cubic over angle θ on a unit circle is
  // (2/27) sin^6(θ/4) / cos^2(θ/4); scaled by the larger radius it bounds the distance to the
  // ellipse (the ellipse is an affine image of the circle that stretches no length by more).
  const double rmax = std::max(rx, ry);
  auto piece_error = [&](double theta) {
    const double s = std::sin(theta / 4), c = std::cos(theta / 4);
    return rmax * (2.0 / 27.0) * s * s * s * s * s * s / (c * c);
  };
  int n = static_cast<int>(std::ceil(std::abs(dtheta) / (kTwoPi / 4) - 1e-12));
  n = std::max(n, 1);
  while (n < 4096 && piece_error(std::abs(dtheta) / n) > tolerance) n *= 2;
  const double step = dtheta / n;
  const double k = (4.0 / 3.0) * std::tan(step / 4);
  auto map = [&](double x, double y) {  // unit circle -> ellipse
    return Point{cx + rx * cphi * x - ry * sphi * y, cy + rx * sphi * x + ry * cphi * y};
  };
  Point start = from;
  for (int i = 0; i < n; ++i) {
    const double a0 = theta1 + step * i, a1 = a0 + step;
    const double c0 = std::cos(a0), s0 = std::sin(a0), c1 = std::cos(a1), s1 = std::sin(a1);
    const Point p1 = map(c0 - k * s0, s0 + k * c0);
    const Point p2 = map(c1 + k * s1, s1 - k * c1);
    const Point end = i + 1 == n ? to : map(c1, s1);  // land exactly on the given end point
    out.push_back(Segment::cubic(start, p1, p2, end));
    start = end;
  }
}

namespace {

bool is_command(char c) {
  switch (c) {
    case 'M': case 'm': case 'L': case 'l': case 'H': case 'h': case 'V': case 'v':
    case 'C': case 'c': case 'S': case 's': case 'Q': case 'q': case 'T': case 't':
    case 'A': case 'a': case 'Z': case 'z':
      return true;
    default:
      return false;
  }
}

class Parser {
 public:
  Parser(std::string_view d, const PathDataOptions& o) : s_(d), opt_(o) {}

  PathData run() {
    skip_ws();
    if (at_end()) return std::move(out_);
    if (s_[i_] != 'M' && s_[i_] != 'm') {
      fail("path data must start with a moveto (M or m)");
      return std::move(out_);
    }
    char cmd = 0;
    while (true) {
      skip_ws();
      if (at_end()) break;
      if (s_[i_] == ',' && cmd != 0 && cmd != 'Z' && cmd != 'z') {
        // A comma may separate repetitions of a command's coordinates ("c1,2,3,4,5,6,7,8,...").
        ++i_;
        skip_ws();
        if (at_end() || !starts_number(s_[i_])) {
          fail("expected a number after ','");
          return std::move(out_);
        }
      }
      const char c = s_[i_];
      if (is_command(c)) {
        cmd = c;
        ++i_;
      } else if (cmd == 0 || cmd == 'Z' || cmd == 'z' || !starts_number(c)) {
        fail(std::string("unexpected character '") + c + "'");
        return std::move(out_);
      } else if (cmd == 'M') {
        cmd = 'L';  // implicit lineto after moveto
      } else if (cmd == 'm') {
        cmd = 'l';
      }
      if (!command(cmd) || out_.error) return std::move(out_);
    }
    finish_subpath();
    return std::move(out_);
  }

 private:
  bool at_end() const { return i_ >= s_.size(); }
  void skip_ws() {
    while (!at_end() && detail::is_svg_space(s_[i_])) ++i_;
  }
  void skip_comma_ws() {
    skip_ws();
    if (!at_end() && s_[i_] == ',') {
      ++i_;
      skip_ws();
    }
  }
  static bool starts_number(char c) {
    return (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+';
  }

  // Records the first error; the caller stops parsing and returns what was built so far.
  void fail(std::string msg) {
    if (out_.error) return;
    finish_subpath();
    out_.error = PathDataError{i_, std::move(msg)};
  }

  bool number(double& v) {
    skip_comma_ws();
    const auto r = detail::parse_number(s_, i_);
    if (!r) {
      fail(at_end() ? "expected a number, found the end of the data" : "expected a number");
      return false;
    }
    v = *r;
    return true;
  }
  bool flag(bool& f) {
    skip_comma_ws();
    if (at_end() || (s_[i_] != '0' && s_[i_] != '1')) {
      fail("expected an arc flag (0 or 1)");
      return false;
    }
    f = s_[i_++] == '1';
    return true;
  }
  bool coords(double* v, int n) {
    for (int k = 0; k < n; ++k)
      if (!number(v[k])) return false;
    return true;
  }

  void finish_subpath() {
    if (open_) {
      out_.subpaths.push_back(std::move(cur_));
      cur_ = Subpath{};
      open_ = false;
    }
  }
  void ensure_open() {
    if (!open_) {
      cur_ = Subpath{};
      cur_.start = pen_;
      open_ = true;
    }
  }
  bool push(const Segment& s) {
    ensure_open();
    if (!s.is_point()) {
      if (++count_ > opt_.max_segments) {
        fail("more than " + std::to_string(opt_.max_segments) + " segments");
        return false;
      }
      cur_.segments.push_back(s);
    }
    return true;
  }

  // Parses one command's arguments (one repetition) and appends its segments.
  bool command(char cmd) {
    const bool rel = cmd >= 'a';
    const Point base = pen_;
    auto pt = [&](double x, double y) { return rel ? Point{base.x + x, base.y + y} : Point{x, y}; };
    double v[7];
    bool fa = false, fs = false;
    const char up = static_cast<char>(rel ? cmd - 32 : cmd);
    Point next_ctrl = pen_;  // control point to reflect for a following S/T
    char kind = 0;           // 'C' or 'Q' when next_ctrl is meaningful
    switch (up) {
      case 'M': {
        if (!coords(v, 2)) return false;
        finish_subpath();
        // A leading relative moveto is relative to the origin (pen_ starts at 0,0).
        pen_ = pt(v[0], v[1]);
        ensure_open();
        cur_.start = pen_;
        break;
      }
      case 'Z': {
        ensure_open();
        if (!(pen_ == cur_.start)) push(Segment::line(pen_, cur_.start));
        cur_.closed = true;
        pen_ = cur_.start;
        finish_subpath();
        break;
      }
      case 'L': {
        if (!coords(v, 2)) return false;
        const Point p = pt(v[0], v[1]);
        if (!push(Segment::line(pen_, p))) return false;
        pen_ = p;
        break;
      }
      case 'H': {
        if (!coords(v, 1)) return false;
        const Point p{rel ? pen_.x + v[0] : v[0], pen_.y};
        if (!push(Segment::line(pen_, p))) return false;
        pen_ = p;
        break;
      }
      case 'V': {
        if (!coords(v, 1)) return false;
        const Point p{pen_.x, rel ? pen_.y + v[0] : v[0]};
        if (!push(Segment::line(pen_, p))) return false;
        pen_ = p;
        break;
      }
      case 'C': {
        if (!coords(v, 6)) return false;
        const Point c1 = pt(v[0], v[1]), c2 = pt(v[2], v[3]), p = pt(v[4], v[5]);
        if (!push(Segment::cubic(pen_, c1, c2, p))) return false;
        next_ctrl = c2, kind = 'C';
        pen_ = p;
        break;
      }
      case 'S': {
        if (!coords(v, 4)) return false;
        const Point c1 = last_kind_ == 'C' ? pen_ + (pen_ - last_ctrl_) : pen_;
        const Point c2 = pt(v[0], v[1]), p = pt(v[2], v[3]);
        if (!push(Segment::cubic(pen_, c1, c2, p))) return false;
        next_ctrl = c2, kind = 'C';
        pen_ = p;
        break;
      }
      case 'Q': {
        if (!coords(v, 4)) return false;
        const Point c = pt(v[0], v[1]), p = pt(v[2], v[3]);
        if (!push(Segment::quad(pen_, c, p))) return false;
        next_ctrl = c, kind = 'Q';
        pen_ = p;
        break;
      }
      case 'T': {
        if (!coords(v, 2)) return false;
        const Point c = last_kind_ == 'Q' ? pen_ + (pen_ - last_ctrl_) : pen_;
        const Point p = pt(v[0], v[1]);
        if (!push(Segment::quad(pen_, c, p))) return false;
        next_ctrl = c, kind = 'Q';
        pen_ = p;
        break;
      }
      case 'A': {
        if (!coords(v, 3) || !flag(fa) || !flag(fs) || !coords(v + 3, 2)) return false;
        const Point p = pt(v[3], v[4]);
        std::vector<Segment> arc;
        append_arc(pen_, v[0], v[1], v[2], fa, fs, p, opt_.arc_tolerance, arc);
        for (const auto& s : arc)
          if (!push(s)) return false;
        ensure_open();
        pen_ = p;
        break;
      }
      default:
        break;
    }
    last_kind_ = kind;
    last_ctrl_ = next_ctrl;
    return true;
  }

  std::string_view s_;
  const PathDataOptions& opt_;
  std::size_t i_ = 0;
  PathData out_;
  Subpath cur_;
  bool open_ = false;
  Point pen_{0, 0};
  Point last_ctrl_{0, 0};
  char last_kind_ = 0;
  std::size_t count_ = 0;
};

}  // namespace

PathData parse_path_data(std::string_view d, const PathDataOptions& options) {
  return Parser(d, options).run();
}

}  // namespace kerf
