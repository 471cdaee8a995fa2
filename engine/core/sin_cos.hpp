// sin x and cos x in one call, for hot loops (the rigid interpolation's frames): x less k pi/2, k the
// nearest integer to 2x/pi, with pi/2 in two parts after fdlibm (the first one's product with k exact
// for |k| < 2^20), then the Taylor polynomials to degree 17 and 16 on [-pi/4, pi/4], then the quadrant.
// Within 2 ulp of libm's for |x| < 1e6 (tests/test_core_sin_cos.cpp; libm's own beyond), about a third
// of glibc's sincos in instructions, and the same bits on every x86-64 (no libm variant chosen by CPU).
#pragma once
#include <cmath>
#include <cstdint>

namespace mm {

inline void sin_cos(double x, double& s, double& c) {
  if (!(std::abs(x) < 1e6)) {  // beyond the reduction's range (and NaN): libm's
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  const double k = std::nearbyint(x * 0.63661977236758134308);  // 2 / pi
  const double r = (x - k * 1.57079632673412561417e+00) - k * 6.07710050650619224932e-11;
  const double r2 = r * r;
  const double ps =
      r + r * r2 *
              (-1.0 / 6 +
               r2 * (1.0 / 120 +
                     r2 * (-1.0 / 5040 +
                           r2 * (1.0 / 362880 +
                                 r2 * (-1.0 / 39916800 +
                                       r2 * (1.0 / 6227020800 + r2 * (-1.0 / 1307674368000 + r2 / 355687428096000)))))));
  const double pc =
      1.0 + r2 * (-0.5 +
                  r2 * (1.0 / 24 +
                        r2 * (-1.0 / 720 +
                              r2 * (1.0 / 40320 +
                                    r2 * (-1.0 / 3628800 +
                                          r2 * (1.0 / 479001600 + r2 * (-1.0 / 87178291200 + r2 / 20922789888000)))))));
  switch (static_cast<int64_t>(k) & 3) {
    case 0: s = ps, c = pc; return;
    case 1: s = pc, c = -ps; return;
    case 2: s = -ps, c = -pc; return;
    default: s = -pc, c = ps; return;
  }
}

}  // namespace mm
