// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

/// \file detail/poly.h
/// Root finding for the low-degree polynomials that Bézier queries reduce to. Internal.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace kerf::detail {

/// Real roots of a t^2 + b t + c = 0 that lie in [0, 1], appended to out (at most 2).
/// Uses the cancellation-free form of the quadratic formula; degenerates gracefully to linear.
inline int quadratic_roots_01(double a, double b, double c, double out[2]) {
  int n = 0;
  auto keep = [&](double t) {
    if (t >= 0 && t <= 1) out[n++] = t;
  };
  const double scale = std::max({std::abs(a), std::abs(b), std::abs(c)});
  if (scale == 0) return 0;
  if (std::abs(a) <= 1e-14 * scale) {  // effectively linear
    if (b != 0) keep(-c / b);
    return n;
  }
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return 0;
  const double s = std::sqrt(disc);
  const double q = -0.5 * (b + std::copysign(s, b));
  const double r1 = q / a;
  keep(r1);
  if (q != 0) {
    const double r2 = c / q;
    if (r2 != r1) keep(r2);
  }
  return n;
}

/// A polynomial of degree < kMax in Bernstein form on a parameter interval.
template <std::size_t kMax>
struct Bernstein {
  std::array<double, kMax> c{};
  int degree = 0;

  /// de Casteljau evaluation at local parameter u in [0, 1].
  double eval(double u) const {
    std::array<double, kMax> w = c;
    for (int k = degree; k > 0; --k)
      for (int i = 0; i < k; ++i) w[i] = w[i] + u * (w[i + 1] - w[i]);
    return w[0];
  }
  /// Halves at u = 1/2.
  void split(Bernstein& left, Bernstein& right) const {
    std::array<double, kMax> w = c;
    left.degree = right.degree = degree;
    left.c[0] = w[0];
    right.c[degree] = w[degree];
    for (int k = degree; k > 0; --k) {
      for (int i = 0; i < k; ++i) w[i] = 0.5 * (w[i] + w[i + 1]);
      left.c[degree - k + 1] = w[0];
      right.c[k - 1] = w[k - 1];
    }
  }
  int sign_changes() const {
    int changes = 0;
    int last = 0;
    for (int i = 0; i <= degree; ++i) {
      const int s = (c[i] > 0) - (c[i] < 0);
      if (s == 0) continue;
      if (last != 0 && s != last) ++changes;
      last = s;
    }
    return changes;
  }
};

/// Converts power-basis coefficients a[0] + a[1] t + ... (degree n) to Bernstein form on [0,1].
template <std::size_t kMax>
Bernstein<kMax> to_bernstein(const double* a, int n) {
  // b_i = sum_{j<=i} C(i,j)/C(n,j) a_j
  auto binom = [](int n_, int k_) {
    double r = 1;
    for (int i = 1; i <= k_; ++i) r = r * (n_ - k_ + i) / i;
    return r;
  };
  Bernstein<kMax> b;
  b.degree = n;
  for (int i = 0; i <= n; ++i) {
    double s = 0;
    for (int j = 0; j <= i; ++j) s += binom(i, j) / binom(n, j) * a[j];
    b.c[i] = s;
  }
  return b;
}

/// Isolates and refines the roots in (lo, hi) of a Bernstein polynomial given on [lo, hi]
/// by subdivision (Descartes' rule of signs for the Bernstein basis: no sign change means no
/// root, one sign change means exactly one simple root, which is then bisected).
/// Roots at the interval ends are not reported; callers test the ends themselves.
template <std::size_t kMax, class Out>
void bernstein_roots(const Bernstein<kMax>& p, double lo, double hi, Out&& out, int depth = 0) {
  const int changes = p.sign_changes();
  if (changes == 0) return;
  if (changes == 1 || depth >= 48) {
    // Bisection on the value; exactly one crossing inside (or a tiny cluster at depth limit).
    double a = 0, b = 1;
    double fa = 0;  // sign just right of 0: that of the first non-zero coefficient
    for (int i = 0; i <= p.degree && fa == 0; ++i) fa = p.c[i];
    for (int it = 0; it < 60 && (b - a) * (hi - lo) > 1e-15; ++it) {
      const double m = 0.5 * (a + b);
      const double fm = p.eval(m);
      if (fm == 0) {
        a = b = m;
        break;
      }
      if ((fm > 0) == (fa > 0)) {
        a = m;
        fa = fm;
      } else {
        b = m;
      }
    }
    out(lo + 0.5 * (a + b) * (hi - lo));
    return;
  }
  Bernstein<kMax> l, r;
  p.split(l, r);
  const double mid = 0.5 * (lo + hi);
  bernstein_roots(l, lo, mid, out, depth + 1);
  if (r.c[0] == 0) out(mid);
  bernstein_roots(r, mid, hi, out, depth + 1);
}

}  // namespace kerf::detail
