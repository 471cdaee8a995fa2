// sin x and cos x in one call, for hot loops (the rigid interpolation's frames): x less k pi/2, k the
// nearest integer to 2x/pi, with pi/2 in two parts after fdlibm (the first one's product with k exact
// for |k| < 2^20), then the Taylor polynomials to degree 17 and 16 on [-pi/4, pi/4], then the quadrant.
// Within 2 ulp of libm's for |x| < 1e6 (tests/test_core_sin_cos.cpp; libm's own beyond), about a third
// of glibc's sincos in instructions, and the same bits on every x86-64 (no libm variant chosen by CPU).
#pragma once
#include <cmath>
#include <cstdint>

namespace mm {

namespace detail {

// sin and cos of the reduced r in [-pi/4, pi/4].
inline void sin_cos_poly(double r, double& ps, double& pc) {
  const double r2 = r * r;
  ps =
      r + r * r2 *
              (-1.0 / 6 +
               r2 * (1.0 / 120 +
                     r2 * (-1.0 / 5040 +
                           r2 * (1.0 / 362880 +
                                 r2 * (-1.0 / 39916800 +
                                       r2 * (1.0 / 6227020800 + r2 * (-1.0 / 1307674368000 + r2 / 355687428096000)))))));
  pc =
      1.0 + r2 * (-0.5 +
                  r2 * (1.0 / 24 +
                        r2 * (-1.0 / 720 +
                              r2 * (1.0 / 40320 +
                                    r2 * (-1.0 / 3628800 +
                                          r2 * (1.0 / 479001600 + r2 * (-1.0 / 87178291200 + r2 / 20922789888000)))))));
}

inline double quadrant(double x) { return std::nearbyint(x * 0.63661977236758134308); }  // 2 / pi

inline double reduce(double x, double k) {
  return (x - k * 1.57079632673412561417e+00) - k * 6.07710050650619224932e-11;
}

}  // namespace detail

inline void sin_cos(double x, double& s, double& c) {
  if (!(std::abs(x) < 1e6)) {  // beyond the reduction's range (and NaN): libm's
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  const double k = detail::quadrant(x);
  double ps, pc;
  detail::sin_cos_poly(detail::reduce(x, k), ps, pc);
  switch (static_cast<int64_t>(k) & 3) {
    case 0: s = ps, c = pc; return;
    case 1: s = pc, c = -ps; return;
    case 2: s = -ps, c = -pc; return;
    default: s = -pc, c = ps; return;
  }
}

// sin_cos of each x[i], i < N, bitwise: the quadrant chosen by selects instead of a switch, so that the
// loop over the N elements vectorizes.
template <int N>
inline void sin_cos(const double* __restrict x, double* __restrict s, double* __restrict c) {
  for (int i = 0; i < N; ++i) {
    const double k = detail::quadrant(x[i]);
    double ps, pc;
    detail::sin_cos_poly(detail::reduce(x[i], k), ps, pc);
    // k mod 4 and mod 2 (as the switch's k & 3), by exact arithmetic on the integer k: compares and
    // selects that vectorize where floor() and || do not.
    const double q = k - 4.0 * std::nearbyint((k - 1.5) * 0.25), odd = q - 2.0 * std::nearbyint((q - 0.5) * 0.5);
    const double sv = odd == 1.0 ? pc : ps, cv = odd == 1.0 ? ps : pc;
    s[i] = q >= 2.0 ? -sv : sv;
    c[i] = (q - 1.5) * (q - 1.5) < 1.0 ? -cv : cv;  // q = 1 or 2
  }
  for (int i = 0; i < N; ++i)
    if (!(std::abs(x[i]) < 1e6)) sin_cos(x[i], s[i], c[i]);
}

}  // namespace mm
